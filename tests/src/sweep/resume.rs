//! `--resume`: the rows a table already holds, and the table put back in run
//! order afterwards. A resumed sweep appends its new rows to the file as they
//! finish, so whatever stops it — Ctrl-C, SIGKILL, a node lost — the file
//! holds every row finished so far; only at the end is it rewritten sorted,
//! beside itself and then moved over it.

use std::fs::OpenOptions;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::study::Study;
use super::table::{Table, TableError, TableWriter};

/// Why a table cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// The table does not read.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A table of other columns.
    #[error("{}: its columns are not this study's: choose another --out, or run without --resume", .path.display())]
    OtherColumns {
        /// The table.
        path: PathBuf,
    },
    /// A table of another study.
    #[error("{}: holds rows of study {other}, not of this one ({this}): choose another --out", .path.display())]
    OtherStudy {
        /// The table.
        path: PathBuf,
        /// The study its rows are of.
        other: String,
        /// This study.
        this: String,
    },
    /// The file cannot be read, cut or appended to.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The table.
        path: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// A file cannot be written.
    #[error("{}: cannot write: {source}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// The sorted table cannot be moved over the old.
    #[error("{}: cannot replace: {source}", .path.display())]
    Replace {
        /// The table.
        path: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
}

/// The table at `path` when there is one, checked to be this study's. A
/// last line cut short (the process killed while writing it) is cut off the
/// file first; a file with not even a whole header counts as none.
///
/// # Errors
/// A table that cannot be read, or one of another study.
pub fn existing(study: &Study, path: &Path) -> Result<Option<Table>, ResumeError> {
    if !path.exists() {
        return Ok(None);
    }
    if !cut_torn_end(path)? {
        return Ok(None);
    }
    let table = Table::read(path)?;
    if table.header != study.header() {
        return Err(ResumeError::OtherColumns {
            path: path.to_path_buf(),
        });
    }
    if let Some(other) = table.study.as_deref().filter(|s| *s != study.id()) {
        return Err(ResumeError::OtherStudy {
            path: path.to_path_buf(),
            other: other.to_owned(),
            this: study.id().to_owned(),
        });
    }
    Ok(Some(table))
}

/// Cuts a last line without its newline off the file at `path`; `false`
/// when nothing whole is left.
fn cut_torn_end(path: &Path) -> Result<bool, ResumeError> {
    let at = |source| ResumeError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(at)?;
    // Only the end is read: back from it a block at a time to the last newline.
    let len = file.metadata().map_err(at)?.len();
    let mut end = len;
    let mut block = [0u8; 8192];
    let keep = loop {
        if end == 0 {
            break 0;
        }
        let from = end.saturating_sub(block.len() as u64);
        #[expect(clippy::cast_possible_truncation, reason = "at most a block")]
        let part = &mut block[..(end - from) as usize];
        file.seek(SeekFrom::Start(from)).map_err(at)?;
        file.read_exact(part).map_err(at)?;
        if let Some(i) = part.iter().rposition(|&b| b == b'\n') {
            break from + i as u64 + 1;
        }
        end = from;
    };
    if keep < len {
        file.set_len(keep).map_err(at)?;
    }
    Ok(keep > 0)
}

/// A writer that adds rows to the end of the table at `path`.
///
/// # Errors
/// The file cannot be opened.
pub fn appending(path: &Path) -> Result<TableWriter, ResumeError> {
    let file = OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|source| ResumeError::Write {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(TableWriter::continuing(Box::new(std::io::BufWriter::new(
        file,
    ))))
}

/// Rewrites the table at `path` in run order, through a file beside it
/// that is then moved over it (a failure on the way leaves it as it was).
///
/// # Errors
/// The table cannot be read or written.
pub fn sort(path: &Path) -> Result<(), ResumeError> {
    let table = Table::read(path)?;
    let mut beside = path.as_os_str().to_owned();
    beside.push(".sorting");
    let beside = PathBuf::from(beside);
    let file = std::fs::File::create(&beside).map_err(|source| ResumeError::Write {
        path: beside.clone(),
        source,
    })?;
    let mut out = TableWriter::new(Box::new(std::io::BufWriter::new(file)), &table.header)?;
    for row in table.rows.values() {
        out.row(row)?;
    }
    drop(out);
    std::fs::rename(&beside, path).map_err(|source| ResumeError::Replace {
        path: path.to_path_buf(),
        source,
    })
}
