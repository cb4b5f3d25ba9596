//! The process's set-up before a command runs: a private runtime folder for Mesa, and SIGINT and
//! SIGTERM turned into a clean end.

use std::io::Write;

use crate::output;

/// Mesa's loaders print "XDG_RUNTIME_DIR is invalid or not set" on headless machines; give them
/// a private one.
pub fn private_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::DirBuilderExt;
        let dir = std::env::temp_dir().join("pivot-xdg-runtime");
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        if dir.is_dir() {
            // Sound: called first thing in main, before any other thread reads the environment.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}

/// SIGINT and SIGTERM end pivot with 130 and 143, removing its temporary files and keeping
/// every finished one (`output::abandon_and_exit`); a first signal during a Monte Carlo job
/// stops it after the runs in progress.
pub fn end_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return; // the default handling (no cleanup) is all that is left
    };
    std::thread::spawn(move || {
        for signal in signals.forever() {
            let name = if signal == SIGINT {
                "SIGINT"
            } else {
                "SIGTERM"
            };
            if output::request_stop(signal) {
                let _ = writeln!(
                    std::io::stderr(),
                    "{name}: stopping after the runs in progress (again to stop at once)"
                );
                continue;
            }
            let _ = writeln!(
                std::io::stderr(),
                "interrupted by {name}: unfinished files removed, finished ones kept"
            );
            output::abandon_and_exit(128 + signal);
        }
    });
}
