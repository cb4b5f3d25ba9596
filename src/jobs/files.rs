//! The files a job writes, checked before any work and written whole or not at all, each error
//! naming the file.

use std::io::Write;
use std::path::Path;

use super::error::JobError;
use crate::output;

/// Writes `path` whole or not at all (a temporary file and a rename), naming it in any error.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), JobError> {
    output::write_atomic(path, write).map_err(|e| JobError::io(path, "write", e))
}

/// Fails before any work if `path` cannot be written: a device or pipe is opened, a regular
/// file's folder gets a probe file.
pub fn check_writable(path: &Path) -> Result<(), JobError> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let opened = std::fs::OpenOptions::new().write(true).open(path);
        return opened.map(drop).map_err(|e| JobError::io(path, "write", e));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(JobError::NoFolder {
            path: path.to_path_buf(),
            folder: dir.to_path_buf(),
        });
    }
    let probe = output::TempFile::create(&dir.join(".pivot-probe"));
    probe.map(drop).map_err(|e| JobError::io(path, "write", e))
}
