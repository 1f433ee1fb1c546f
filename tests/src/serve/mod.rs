//! `formica serve`: the page's static file server, made to be left running on
//! a classroom network. It serves one folder's regular files and nothing
//! else (no `..`, no symlink out, no dotfile, no test script), holds each
//! download to one chunk of memory, keeps to a connection limit and closes
//! idle, slow and stalled clients, and puts the page's security headers on
//! every answer.
//!
//! The stack is hyper 1 on tokio, used directly (with hyper-util for its
//! tokio glue) rather than through axum: one handler behind one route needs
//! no router or middleware, and the server's defences sit at hyper's own
//! level — the connection builder's header timeout and buffer size, the
//! socket wrapped to time stalls, the accept loop gated by a semaphore —
//! where a framework would only stand in between. Only HTTP/1.1, so hyper's
//! own `http1` connection builder rather than hyper-util's `auto` one (which
//! adds HTTP/2): a browser speaks HTTP/2 only over TLS, which a classroom
//! server on a LAN does not have.
//!
//! The seam for later servers (the class's WebSocket) is [`server`]: a
//! [`Server`] with its [`Limits`] runs any [`Handler`]; [`StaticFiles`] is
//! the one this command runs.
//!
//! What hyper cannot parse as HTTP at all (a request line with raw bytes
//! outside ASCII, a head past `Limits::max_head_bytes`) it answers itself,
//! with an empty 400, 414 or 431, before any handler sees the request: those
//! answers carry no security headers, and no body either, so there is
//! nothing to sniff, frame or run. Browsers percent-encode paths, and a
//! percent-encoded path that does not decode gets this server's own 400.

mod body;
mod conditional;
mod config;
mod files;
mod headers;
pub mod path;
mod range;
pub mod server;
mod watch;

use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use body::Body;
pub use config::Limits;
pub use files::{StaticFiles, CHUNK_BYTES};
pub use headers::{mime, secure, CSP, PAGE_CSP};
pub use server::{Connections, Handler, Peer, Server};

/// Threads for blocking file work (opening, reading, resolving paths): tokio
/// would start up to 512 for a thousand downloads at once; a few keep the
/// disk as busy and the memory small.
const FILE_THREADS: usize = 16;

/// Why the server cannot start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The folder cannot be served.
    #[error("{}: is not a folder to serve ({source})", .root.display())]
    NotAFolder {
        /// The folder.
        root: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// tokio's runtime cannot start.
    #[error("cannot start the server: {0}")]
    Runtime(#[source] std::io::Error),
    /// The address cannot be listened on (in use, not an address, not ours).
    #[error("{address}: cannot listen: {source}")]
    Listen {
        /// The address.
        address: String,
        /// The system's words.
        source: std::io::Error,
    },
}

/// Serves `root` on `address` until Ctrl-C, printing the address once bound
/// (the browser tests wait for that line).
///
/// # Errors
/// When `root` is not a folder or the address cannot be bound.
pub fn serve(root: &Path, address: &str, limits: Limits) -> Result<(), ServeError> {
    let files = StaticFiles::new(root).map_err(|source| ServeError::NotAFolder {
        root: root.to_path_buf(),
        source,
    })?;
    run(root, address, limits, |_| Arc::new(files))
}

/// [`serve`], and the class's rooms beside the page ([`crate::class`]),
/// kept in `rooms` if given; the rooms already there come back.
///
/// # Errors
/// When `root` is not a folder or the address cannot be bound.
pub fn serve_class(
    root: &Path,
    address: &str,
    limits: Limits,
    bounds: crate::class::Bounds,
    rooms: Option<PathBuf>,
) -> Result<(), ServeError> {
    let files = StaticFiles::new(root).map_err(|source| ServeError::NotAFolder {
        root: root.to_path_buf(),
        source,
    })?;
    run(root, address, limits, move |bound| {
        let (class, problems) = crate::class::server::Class::new(files, bounds, rooms);
        for p in problems {
            eprintln!("formica serve: {}", crate::terminal::escape(&p));
        }
        println!(
            "Classes: {} room(s) back; students join at http://{bound}/?class=CODE",
            class.rooms()
        );
        Arc::new(class)
    })
}

/// Runs the server with the handler `make` builds once the address is bound.
fn run<H: Handler>(
    root: &Path,
    address: &str,
    limits: Limits,
    make: impl FnOnce(&str) -> Arc<H>,
) -> Result<(), ServeError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .max_blocking_threads(FILE_THREADS)
        .build()
        .map_err(ServeError::Runtime)?;
    runtime.block_on(async {
        let server = Server::bind(address, limits)
            .await
            .map_err(|source| ServeError::Listen {
                address: address.to_owned(),
                source,
            })?;
        // Port 0 asks the system for a free port: say which one it gave.
        let bound = server
            .local_addr()
            .map_or_else(|_| address.to_string(), |a| a.to_string());
        println!(
            "Formica is served at http://{bound}/ (folder {}); Ctrl-C stops it",
            crate::terminal::escape(&root.display().to_string())
        );
        let handler = make(&bound);
        server.run(handler, ctrl_c()).await;
        Ok::<(), ServeError>(())
    })?;
    // A read stuck on a slow disk must not hold the exit.
    runtime.shutdown_timeout(std::time::Duration::from_secs(1));
    Ok(())
}

/// Completes on Ctrl-C; never, where the signal cannot be watched (rather
/// than stopping a server at once).
async fn ctrl_c() {
    if tokio::signal::ctrl_c().await.is_err() {
        std::future::pending::<()>().await;
    }
}
