//! What the core's source-reading checks share: the walk over a folder's
//! Rust files.

use std::fs;
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, depth first, into `out`.
pub fn sources(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            sources(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    Ok(())
}
