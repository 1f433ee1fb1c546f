//! Where the command line writes. An output may not be one of the command's
//! inputs (nor another output of it), so a slip of `--out` never destroys a
//! scenario, a bitmap or a table; and every output lands whole: it is
//! written to a temporary file beside its place and renamed over it once
//! complete, so a failure leaves the old file or none, never half of one.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output is refused or cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An output that is one of the command's inputs.
    #[error("{flag} {}: is an input of this command ({}); it would be overwritten — write somewhere else", .output.display(), .input.display())]
    IsAnInput {
        /// The flag naming the output.
        flag: String,
        /// The output's path.
        output: PathBuf,
        /// The input it is.
        input: PathBuf,
    },
    /// Two outputs on one file.
    #[error("{flag} {} and {other_flag} {} are the same file", .output.display(), .other.display())]
    SameFile {
        /// The later flag.
        flag: String,
        /// Its path.
        output: PathBuf,
        /// The earlier flag.
        other_flag: String,
        /// Its path.
        other: PathBuf,
    },
    /// The file system refused the file.
    #[error("{}: cannot write: {source}", .path.display())]
    Write {
        /// The output's path.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

impl OutputError {
    /// The system's refusal to write `path`.
    #[must_use]
    pub fn write(path: &Path, source: std::io::Error) -> Self {
        Self::Write {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Refuses `outputs` (each with the flag that names it) when one is the same
/// file as one of `inputs` — by path, by a link to it or a hard link — or as
/// another output.
///
/// # Errors
/// The clash, naming the flag and both paths.
pub fn refuse_clashes(inputs: &[&Path], outputs: &[(&str, &Path)]) -> Result<(), OutputError> {
    for (k, &(flag, out)) in outputs.iter().enumerate() {
        for &input in inputs {
            if same_file(out, input) {
                return Err(OutputError::IsAnInput {
                    flag: flag.to_owned(),
                    output: out.to_path_buf(),
                    input: input.to_path_buf(),
                });
            }
        }
        for &(other, path) in &outputs[..k] {
            if same_place(out, path) {
                return Err(OutputError::SameFile {
                    flag: flag.to_owned(),
                    output: out.to_path_buf(),
                    other_flag: other.to_owned(),
                    other: path.to_path_buf(),
                });
            }
        }
    }
    Ok(())
}

/// Whether `a` and `b` are one existing file (the same device and inode,
/// whatever paths or links lead there).
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Whether two output paths name one place, existing yet or not.
fn same_place(a: &Path, b: &Path) -> bool {
    same_file(a, b) || (absolute(a).is_some() && absolute(a) == absolute(b))
}

/// `path` with its folder resolved (the file itself may not exist yet).
fn absolute(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?;
    let dir = folder(path);
    Some(std::fs::canonicalize(dir).ok()?.join(name))
}

/// The folder `path` lies in (`.` for a bare name).
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// An output being written: a temporary file beside `path`, moved over it
/// by [`Output::commit`]; dropped without a commit, it is deleted.
#[derive(Debug)]
pub struct Output {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl Output {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// The folder cannot take a new file.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        use std::os::unix::fs::PermissionsExt;
        // The mode a plain `File::create` gives (less the umask), not tempfile's private 0600.
        let tmp = tempfile::Builder::new()
            .prefix(".formica-")
            .suffix(".part")
            .permissions(std::fs::Permissions::from_mode(0o666))
            .tempfile_in(folder(path))
            .map_err(|e| OutputError::write(path, e))?;
        Ok(Self {
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// The file to write to.
    pub fn file(&mut self) -> &mut File {
        self.tmp.as_file_mut()
    }

    /// Another handle on the file, for a writer that must own one.
    ///
    /// # Errors
    /// The handle cannot be duplicated.
    pub fn handle(&self) -> Result<File, OutputError> {
        self.tmp
            .as_file()
            .try_clone()
            .map_err(|e| OutputError::write(&self.path, e))
    }

    /// The file is complete: flushed to disk and moved into its place.
    ///
    /// # Errors
    /// The data cannot be flushed or the file not moved.
    pub fn commit(self) -> Result<(), OutputError> {
        let path = self.path;
        let at = |e: std::io::Error| OutputError::write(&path, e);
        self.tmp.as_file().sync_all().map_err(at)?;
        self.tmp.persist(&path).map_err(|e| at(e.error))?;
        Ok(())
    }
}

/// Writes `bytes` to `path` whole (see [`Output`]).
///
/// # Errors
/// The file cannot be written, in words naming it.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut out = Output::create(path)?;
    out.file()
        .write_all(bytes)
        .map_err(|e| OutputError::write(path, e))?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("formica-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("a scratch folder");
        d
    }

    #[test]
    fn an_output_that_is_an_input_by_any_path_is_refused() {
        let d = dir("clash");
        let input = d.join("s.toml");
        std::fs::write(&input, "name = \"x\"\n").expect("an input");
        let hard = d.join("hard.toml");
        std::fs::hard_link(&input, &hard).expect("a hard link");
        let soft = d.join("soft.toml");
        std::os::unix::fs::symlink(&input, &soft).expect("a symlink");
        let dotted = d.join(".").join("s.toml");
        for out in [&input, &hard, &soft, &dotted] {
            let e = refuse_clashes(&[&input], &[("--out", out)])
                .expect_err("a clash")
                .to_string();
            assert!(e.starts_with("--out ") && e.contains("is an input"), "{e}");
        }
        let fresh = d.join("t.png");
        assert!(refuse_clashes(&[&input], &[("--out", &fresh)]).is_ok());
        let e = refuse_clashes(
            &[&input],
            &[("--json", &fresh), ("--csv", &d.join("./t.png"))],
        )
        .expect_err("two outputs on one file")
        .to_string();
        assert!(e.contains("are the same file"), "{e}");
        assert_eq!(
            std::fs::read_to_string(&input).ok().as_deref(),
            Some("name = \"x\"\n")
        );
    }

    #[test]
    fn an_output_lands_whole_or_not_at_all() {
        let d = dir("whole");
        let path = d.join("out.csv");
        std::fs::write(&path, "old\n").expect("an old file");
        {
            let mut out = Output::create(&path).expect("a temporary file");
            out.file().write_all(b"half").expect("written");
            // Dropped without a commit: a failure on the way.
        }
        assert_eq!(
            std::fs::read_to_string(&path).ok().as_deref(),
            Some("old\n")
        );
        write(&path, b"new\n").expect("written whole");
        assert_eq!(
            std::fs::read_to_string(&path).ok().as_deref(),
            Some("new\n")
        );
        let left: Vec<_> = std::fs::read_dir(&d)
            .expect("the folder")
            .filter_map(Result::ok)
            .map(|e| e.file_name())
            .collect();
        assert_eq!(
            left,
            [std::ffi::OsString::from("out.csv")],
            "no temporary file left"
        );
        let plain = d.join("plain");
        File::create(&plain).expect("a plain file");
        let mode = |p: &Path| std::fs::metadata(p).map(|m| m.permissions());
        assert_eq!(
            mode(&path).ok(),
            mode(&plain).ok(),
            "the mode of a plain create"
        );
        let e = write(&d.join("no/such/folder/x"), b"")
            .expect_err("no folder")
            .to_string();
        assert!(e.contains("cannot write"), "{e}");
    }
}
