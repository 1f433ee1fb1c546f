//! `formica serve`: a small static file server for the web page, std only —
//! enough for a browser on this machine (GET and HEAD, correct MIME types,
//! `application/wasm` included), nothing outside the served folder.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};

/// The MIME type of a file name.
#[must_use]
pub fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "wasm" => "application/wasm",
        "json" => "application/json",
        "png" => "image/png",
        "bmp" => "image/bmp",
        "svg" => "image/svg+xml",
        "toml" | "txt" | "md" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// The file under `root` that a request path names, if it is inside `root`.
#[must_use]
pub fn resolve(root: &Path, request_path: &str) -> Option<PathBuf> {
    let path = request_path.split(['?', '#']).next().unwrap_or("/");
    let mut out = root.to_path_buf();
    for part in Path::new(path.trim_start_matches('/')).components() {
        match part {
            Component::Normal(p) => out.push(p),
            Component::CurDir => {}
            _ => return None,
        }
    }
    if out.is_dir() {
        out.push("index.html");
    }
    out.is_file().then_some(out)
}

fn respond(mut stream: TcpStream, root: &Path) -> std::io::Result<()> {
    // A request's line and headers are small: cap what one client can make us read.
    let mut reader = BufReader::new(stream.try_clone()?.take(64 * 1024));
    let mut request = String::new();
    reader.read_line(&mut request)?;
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header)? == 0 || header.trim().is_empty() {
            break;
        }
    }
    let mut parts = request.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    if method != "GET" && method != "HEAD" {
        return stream.write_all(
            b"HTTP/1.1 405 Method Not Allowed\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
        );
    }
    let Some(file) = resolve(root, target) else {
        let body = b"not found\n";
        write!(stream, "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", body.len())?;
        return stream.write_all(body);
    };
    let body = std::fs::read(&file)?;
    write!(
        stream,
        "HTTP/1.1 200 OK\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nContent-Security-Policy: {CSP}\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        mime(&file),
        body.len()
    )?;
    if method == "GET" {
        stream.write_all(&body)?;
    }
    Ok(())
}

/// The page's Content-Security-Policy, sent with every file (web/index.html
/// carries the same as a `<meta>`): a share link is untrusted input, so only
/// the site's own scripts, styles and wasm module may run. Two exact style
/// attributes are allowed by their hashes (`'unsafe-hashes'`), no other:
/// plotters measures the plots' labels (sans-serif at 10 and 13 px, in
/// wasm/src/plots.rs) with a `<span>` styled by such an attribute.
pub const CSP: &str = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; style-src 'self' 'unsafe-hashes' 'sha256-XOAiOaF2cCpgDrZD3eOk3gSFwhL2DyVSBgGYmo2k0KU=' 'sha256-SGv2RoMEiDiquni0d2hRt3svFYmL+pk2L3jsGSOUnfU='; img-src 'self' data: blob:; media-src 'self' blob:; object-src 'none'; base-uri 'none'; form-action 'none'";

/// Serves `root` on `address` until the process ends.
///
/// # Errors
/// When the address cannot be bound or `root` is not a folder.
pub fn serve(root: &Path, address: &str) -> Result<(), String> {
    if !root.is_dir() {
        return Err(format!("{}: is not a folder to serve", root.display()));
    }
    let listener =
        TcpListener::bind(address).map_err(|e| format!("{address}: cannot listen: {e}"))?;
    // Port 0 asks the system for a free port: say which one it gave.
    let bound = listener
        .local_addr()
        .map_or_else(|_| address.to_string(), |a| a.to_string());
    println!(
        "Formica is served at http://{bound}/ (folder {}); Ctrl-C stops it",
        root.display()
    );
    for stream in listener.incoming().flatten() {
        let root = root.to_path_buf();
        std::thread::spawn(move || {
            let _ = respond(stream, &root);
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_stay_inside_the_root_and_types_are_right() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        assert!(resolve(root, "/Cargo.toml").is_some());
        assert!(resolve(root, "/../Cargo.toml").is_none(), "no climbing out");
        assert!(resolve(root, "/src/../../Cargo.toml").is_none());
        assert!(resolve(root, "/missing.txt").is_none());
        assert_eq!(
            mime(Path::new("a/formica_wasm_bg.wasm")),
            "application/wasm"
        );
        assert_eq!(mime(Path::new("main.js")), "text/javascript; charset=utf-8");
    }
}
