//! Shared by this crate's integration tests: where the NESC check-case data lives
//! (../shared/nesc beside the repository, or $WINDAXIS_NESC_DIR).

use std::path::{Path, PathBuf};

/// The NESC directory (canonical), or None with a loud message when it is absent; under $CI a
/// missing directory fails the test.
pub fn nesc_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("WINDAXIS_NESC_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/nesc"),
        PathBuf::from,
    );
    if dir.join("models").is_dir() {
        return Some(dir.canonicalize().unwrap());
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "NESC models not found at {} (set WINDAXIS_NESC_DIR); CI must have them",
        dir.display()
    );
    eprintln!(
        "\n*** SKIPPED: NESC models not found at {} (set WINDAXIS_NESC_DIR) ***\n",
        dir.display()
    );
    None
}
