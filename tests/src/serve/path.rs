//! From a request's path to a file inside the served folder. Two gates, both
//! needed: the request's own segments are decoded and checked (no `..`, no
//! dotfiles, no test folders, nothing that is not one plain name), and the
//! file they name is then resolved by the file system (symlinks followed)
//! and must still lie inside the folder, with every component of its real
//! path passing the same check. Anything refused is "not found", whether or
//! not it exists, so a client learns nothing about what lies outside.

use std::io;
use std::path::{Component, Path, PathBuf};

/// Folder and file names never served, at any depth and in any case: the
/// page's browser tests live in `web/tests/` (with `node_modules/` when
/// installed), inside the folder `formica serve` serves. The page needs
/// neither, and a classroom server should not hand out its test scripts.
pub const DENIED: [&str; 2] = ["tests", "node_modules"];

/// Why a path gets no file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refused {
    /// The path cannot be read: a bad percent escape, bytes that are not
    /// UTF-8 once decoded, or no leading `/` (400).
    BadRequest,
    /// Nothing to serve there, or nothing this server serves (404).
    NotFound,
}

/// The decoded segments of a request path (the path alone, without its
/// query). Empty segments (`//`, a trailing `/`) are skipped.
///
/// # Errors
/// [`Refused::BadRequest`] for a path that cannot be decoded,
/// [`Refused::NotFound`] for a segment that names nothing served.
pub fn segments(path: &str) -> Result<Vec<String>, Refused> {
    let rest = path.strip_prefix('/').ok_or(Refused::BadRequest)?;
    let mut out = Vec::new();
    for raw in rest.split('/').filter(|s| !s.is_empty()) {
        let bytes = percent_decode(raw).ok_or(Refused::BadRequest)?;
        let name = String::from_utf8(bytes).map_err(|_| Refused::BadRequest)?;
        // Decoding comes first, so `%2e%2e` is `..` and `%2f` a slash here,
        // and both are refused below.
        if !served_name(&name) {
            return Err(Refused::NotFound);
        }
        out.push(name);
    }
    Ok(out)
}

/// Whether one path component may be served: a single plain name that is
/// not hidden (a leading `.` covers `.`, `..`, `.git`, `.env`) and not a test
/// folder. Separators, NUL and `:` (Windows' drives and streams) never make
/// part of a name here, decoded or not.
#[must_use]
pub fn served_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0', ':'])
        && !DENIED.iter().any(|d| d.eq_ignore_ascii_case(name))
        && Path::new(name)
            .components()
            .eq([Component::Normal(name.as_ref())])
}

/// `%XX` escapes decoded to their bytes; `None` when an escape is not two hex
/// digits. (`+` stays `+`: it means a space only in form data.)
#[must_use]
pub fn percent_decode(raw: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(raw.len());
    let mut bytes = raw.bytes();
    while let Some(b) = bytes.next() {
        if b == b'%' {
            let hi = hex(bytes.next()?)?;
            let lo = hex(bytes.next()?)?;
            out.push(hi << 4 | lo);
        } else {
            out.push(b);
        }
    }
    Some(out)
}

fn hex(digit: u8) -> Option<u8> {
    char::from(digit)
        .to_digit(16)
        .and_then(|d| u8::try_from(d).ok())
}

/// The regular file that `segments` name under `root` (itself canonical): a
/// folder stands for its `index.html`. Symlinks are followed, and a link is
/// served only if what it resolves to lies inside `root` and passes
/// [`served_name`] at every step — a link inside the folder to another file
/// inside it works, a link out of it does not.
///
/// # Errors
/// [`Refused::NotFound`] for anything missing, outside, hidden, denied, or
/// not a regular file (a FIFO would block the reader forever).
pub async fn resolve(root: &Path, segments: &[String]) -> Result<PathBuf, Refused> {
    let mut path = root.to_path_buf();
    path.extend(segments);
    let mut real = confine(root, tokio::fs::canonicalize(&path).await)?;
    let mut meta = tokio::fs::metadata(&real)
        .await
        .map_err(|_| Refused::NotFound)?;
    if meta.is_dir() {
        real = confine(root, tokio::fs::canonicalize(real.join("index.html")).await)?;
        meta = tokio::fs::metadata(&real)
            .await
            .map_err(|_| Refused::NotFound)?;
    }
    if meta.is_file() {
        Ok(real)
    } else {
        Err(Refused::NotFound)
    }
}

/// `real` if it lies inside `root` with every component below `root` served.
fn confine(root: &Path, real: io::Result<PathBuf>) -> Result<PathBuf, Refused> {
    let real = real.map_err(|_| Refused::NotFound)?;
    // strip_prefix compares whole components: /srv/web2 is not in /srv/web.
    let inside = real.strip_prefix(root).map_err(|_| Refused::NotFound)?;
    let served = inside.components().all(|c| match c {
        Component::Normal(name) => name.to_str().is_some_and(served_name),
        _ => false,
    });
    if served {
        Ok(real)
    } else {
        Err(Refused::NotFound)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(path: &str) -> Result<Vec<String>, Refused> {
        segments(path)
    }

    #[test]
    fn plain_paths_split_into_their_names() {
        assert_eq!(seg("/"), Ok(vec![]));
        assert_eq!(
            seg("/pkg/formica_wasm.js"),
            Ok(vec!["pkg".into(), "formica_wasm.js".into()])
        );
        assert_eq!(seg("//pkg//a.js/"), Ok(vec!["pkg".into(), "a.js".into()]));
        assert_eq!(seg("/caf%C3%A9.png"), Ok(vec!["café.png".into()]));
        assert_eq!(seg("/a+b%20c"), Ok(vec!["a+b c".into()]));
    }

    #[test]
    fn climbing_out_is_not_found_however_it_is_spelt() {
        for path in [
            "/../Cargo.toml",
            "/src/../../Cargo.toml",
            "/%2e%2e/Cargo.toml",
            "/%2E%2E/Cargo.toml",
            "/.%2e/Cargo.toml",
            "/..%2fCargo.toml",
            "/src/..%2F..%2FCargo.toml",
            "/%2fetc%2fpasswd",
            "/..%5cCargo.toml",
            "/src/%00",
            "/C:%5cWindows",
            "/./index.html",
        ] {
            assert_eq!(seg(path), Err(Refused::NotFound), "{path}");
        }
    }

    #[test]
    fn hidden_and_test_names_are_not_found() {
        for path in [
            "/.git/config",
            "/.env",
            "/pkg/.gitignore",
            "/%2eenv",
            "/tests/e2e.mjs",
            "/Tests/e2e.mjs",
            "/tests",
            "/a/node_modules/x.js",
        ] {
            assert_eq!(seg(path), Err(Refused::NotFound), "{path}");
        }
        assert!(
            served_name("e2e.mjs"),
            "a .mjs outside tests/ is the page's own"
        );
        assert!(served_name("tests.html"));
    }

    #[test]
    fn undecodable_paths_are_bad_requests() {
        for path in [
            "/%ff", "/%zz", "/a%", "/a%4", "/%c3", "/%c3%28", "relative", "*", "",
        ] {
            assert_eq!(seg(path), Err(Refused::BadRequest), "{path:?}");
        }
    }

    #[test]
    fn decoding_takes_exactly_two_hex_digits() {
        assert_eq!(percent_decode("%41%4a%4A"), Some(b"AJJ".to_vec()));
        assert_eq!(percent_decode("%%41"), None);
        assert_eq!(percent_decode("%4"), None);
        assert_eq!(percent_decode("%g1"), None);
        assert_eq!(percent_decode("%+1"), None);
        assert_eq!(percent_decode("100%25"), Some(b"100%".to_vec()));
    }

    #[test]
    fn confinement_compares_whole_components() {
        let root = Path::new("/srv/web");
        assert!(confine(root, Ok("/srv/web/a.js".into())).is_ok());
        assert_eq!(
            confine(root, Ok("/srv/web2/a.js".into())),
            Err(Refused::NotFound)
        );
        assert_eq!(
            confine(root, Ok("/srv/web/.git/x".into())),
            Err(Refused::NotFound)
        );
        assert_eq!(
            confine(root, Ok("/srv/web/tests/x".into())),
            Err(Refused::NotFound)
        );
        assert_eq!(
            confine(root, Ok("/etc/passwd".into())),
            Err(Refused::NotFound)
        );
        let missing = io::Error::from(io::ErrorKind::NotFound);
        assert_eq!(confine(root, Err(missing)), Err(Refused::NotFound));
    }
}
