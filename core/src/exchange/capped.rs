//! File reads bounded by what the file may hold (std only): a file's reported
//! size is not trusted — `/proc` files report 0 and stream without end, a
//! file can grow while it is read — so every read goes through a reader that
//! stops one byte past its limit and says which limit that was.

use std::format;
use std::fs::File;
use std::io::{self, Read};
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use crate::base::limits::Limit;

/// A reader that yields at most `limit.max()` bytes of `inner`, and an
/// error naming the limit when there is more.
#[derive(Debug)]
pub struct Capped<R> {
    inner: R,
    limit: Limit,
    /// Bytes still allowed.
    left: u64,
}

impl<R: Read> Capped<R> {
    /// `inner`, cut at `limit`.
    pub fn new(inner: R, limit: Limit) -> Self {
        Self {
            inner,
            limit,
            left: limit.max(),
        }
    }
}

impl<R: Read> Read for Capped<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        // One byte more than allowed tells an exact fit from a file too large;
        // asked for in whole pages, since some files (/proc's pagemap) refuse
        // a read that is not whole records.
        let most = usize::try_from(self.left.saturating_add(1).next_multiple_of(4096))
            .unwrap_or(usize::MAX)
            .min(buf.len());
        let n = self.inner.read(&mut buf[..most])?;
        if n as u64 > self.left {
            return Err(over(self.limit));
        }
        self.left -= n as u64;
        Ok(n)
    }
}

/// The error of a read past `limit` (how much more there is was never read).
fn over(limit: Limit) -> io::Error {
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!(
            "is too large: more than {} {} ({})",
            limit.max(),
            limit.what(),
            limit.name()
        ),
    )
}

/// Opens `path` for a capped read: it must be a regular file whose reported
/// size is within `limit` (a quick refusal; the read itself is capped too).
///
/// # Errors
/// In words, without the path: cannot open, not a file, too large.
pub fn open(path: &Path, limit: Limit) -> Result<Capped<File>, String> {
    let file = File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let meta = file.metadata().map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err("is not a file".into());
    }
    limit
        .check(meta.len())
        .map_err(|e| format!("is too large: {e}"))?;
    Ok(Capped::new(file, limit))
}

/// The whole of `path`, at most `limit.max()` bytes.
///
/// # Errors
/// See [`open`]; also a read error or more bytes than the limit, in words.
pub fn read(path: &Path, limit: Limit) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    open(path, limit)?
        .read_to_end(&mut bytes)
        .map_err(|e| describe(&e))?;
    Ok(bytes)
}

/// An I/O error of a capped read in words: the limit's own message, or
/// "cannot read: …".
#[must_use]
pub fn describe(e: &io::Error) -> String {
    if e.kind() == io::ErrorKind::FileTooLarge {
        e.to_string()
    } else {
        format!("cannot read: {e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_read_stops_one_byte_past_the_limit_and_names_it() {
        let limit = Limit::NameChars; // 200
        let exact = std::vec![7u8; 200];
        let mut out = Vec::new();
        let n = Capped::new(&exact[..], limit).read_to_end(&mut out);
        assert_eq!((n.ok(), out.len()), (Some(200), 200));
        // An endless source: the read ends with the limit's error, not memory.
        let mut out = Vec::new();
        let e = Capped::new(io::repeat(1), limit)
            .read_to_end(&mut out)
            .expect_err("more than the limit");
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert!(describe(&e).contains("MAX_NAME_CHARS"), "{e}");
        assert!(
            out.len() <= 200,
            "no more than the limit kept: {}",
            out.len()
        );
    }

    #[test]
    fn a_file_that_reports_no_size_is_still_cut_at_the_limit() {
        // /proc files say 0 bytes and read on.
        let path = Path::new("/proc/self/maps");
        if path.exists() {
            let e = read(path, Limit::NameChars).expect_err("longer than 200 bytes");
            assert!(e.contains("MAX_NAME_CHARS"), "{e}");
            assert!(read(path, Limit::ScenarioFileBytes).is_ok());
        }
        // Reads only whole 8-byte records, and reports an empty file.
        let pagemap = Path::new("/proc/self/pagemap");
        if pagemap.exists() {
            let e = read(pagemap, Limit::ScenarioFileBytes).expect_err("endless");
            assert!(e.contains("MAX_SCENARIO_FILE_BYTES"), "{e}");
        }
        let e = read(Path::new("/"), Limit::NameChars).expect_err("a folder");
        assert_eq!(e, "is not a file");
        let e = read(Path::new("/no/such/file"), Limit::NameChars).expect_err("missing");
        assert!(e.starts_with("cannot read: "), "{e}");
    }
}
