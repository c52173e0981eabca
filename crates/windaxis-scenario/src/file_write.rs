//! Writing a whole file so that a failure never leaves a half-written one in its place, and
//! the error of a file that could not be written.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file that could not be written: its path, what was being done, and the system's reason.
#[derive(Debug, thiserror::Error)]
#[error("{}: {operation}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    /// "cannot create", "cannot write", "cannot rename it to …".
    pub operation: String,
    pub source: std::io::Error,
}

impl WriteError {
    pub fn new(path: &Path, operation: impl Into<String>, source: std::io::Error) -> Self {
        WriteError {
            path: path.to_path_buf(),
            operation: operation.into(),
            source,
        }
    }
}

/// Writes `text` to `<path>.tmp`, syncs it, then renames it to `path`; a device or FIFO `path`
/// is written in place (a rename would replace the node with a regular file).
pub fn write_atomically(path: &Path, text: &str) -> Result<(), WriteError> {
    if windaxis_log::is_special_file(path) {
        return std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| f.write_all(text.as_bytes()))
            .map_err(|e| WriteError::new(path, "cannot write", e));
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f =
        std::fs::File::create(&tmp).map_err(|e| WriteError::new(&tmp, "cannot create", e))?;
    if let Err(e) = f.write_all(text.as_bytes()).and_then(|_| f.sync_all()) {
        // A half-written copy helps no one (a full disk): leave the old file as it was.
        let _ = std::fs::remove_file(&tmp);
        return Err(WriteError::new(&tmp, "cannot write", e));
    }
    std::fs::rename(&tmp, path)
        .map_err(|e| WriteError::new(&tmp, format!("cannot rename it to {}", path.display()), e))
}
