//! Reports on standard output: written whole or not at all under SIGINT and SIGTERM (the
//! signals wait until it is written); a closed pipe (`pivot plan x | head`) ends quietly.

use std::io::Write;

use super::error::CliError;
use crate::output;

/// Writes `text` to stdout.
pub fn emit(text: &str) -> Result<(), CliError> {
    let _whole = output::hold_interrupts();
    let mut out = std::io::stdout().lock();
    quiet_on_closed_pipe(out.write_all(text.as_bytes()).and_then(|()| out.flush()))
}

/// Streams a report to stdout through a buffer.
pub fn emit_with(
    write: impl FnOnce(&mut std::io::BufWriter<std::io::StdoutLock>) -> serde_json::Result<()>,
) -> Result<(), CliError> {
    let _whole = output::hold_interrupts();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let written = write(&mut out).map_err(std::io::Error::from);
    quiet_on_closed_pipe(written.and_then(|()| out.flush()))
}

/// A JSON value, pretty-printed, on stdout.
pub fn emit_json(v: &serde_json::Value) -> Result<(), CliError> {
    emit(&(serde_json::to_string_pretty(v).unwrap_or_default() + "\n"))
}

fn quiet_on_closed_pipe(r: std::io::Result<()>) -> Result<(), CliError> {
    match r {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Stdout(e)),
    }
}
