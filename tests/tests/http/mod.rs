//! Helpers of the `formica serve` tests: a folder to serve with a secret
//! beside it, the server run in-process on 127.0.0.1:0 or as the real
//! binary, and a raw HTTP/1.1 client over std sockets — raw so a test can
//! send what no well-behaved client would.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use formica_headless::serve::{Connections, Limits, Server, StaticFiles};

/// How long a test waits for anything that should happen at once: long
/// enough for a loaded machine, and never a measured duration.
pub const PATIENCE: Duration = Duration::from_secs(60);

/// What a secret file outside the served folder says: no answer may contain it.
pub const SECRET: &str = "the secret outside the served folder";

/// A fresh folder `<tmp>/serve/<name>` holding `root/` (to serve) and
/// `outside/secret.txt` beside it.
pub fn site(name: &str) -> (PathBuf, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("serve")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    let root = dir.join("root");
    let outside = dir.join("outside");
    std::fs::create_dir_all(&root).expect("root");
    std::fs::create_dir_all(&outside).expect("outside");
    std::fs::write(outside.join("secret.txt"), SECRET).expect("secret");
    (root, outside)
}

/// Writes `bytes` to `root/relative`, making its folders.
pub fn put(root: &Path, relative: &str, bytes: impl AsRef<[u8]>) {
    let path = root.join(relative);
    std::fs::create_dir_all(path.parent().expect("parent")).expect("folders");
    std::fs::write(path, bytes).expect("write");
}

/// `len` bytes that differ from one offset to the next (so a slice off by
/// one never matches).
pub fn pattern(len: usize) -> Vec<u8> {
    let mut x: u32 = 0x1234_5678;
    (0..len)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x.to_le_bytes()[0]
        })
        .collect()
}

/// Limits for tests: the defaults, with a short grace so a test's end does
/// not wait on connections it left open.
pub fn limits() -> Limits {
    Limits {
        shutdown_grace: Duration::from_secs(2),
        ..Limits::default()
    }
}

/// A server run in-process on its own runtime; stopped when dropped.
pub struct Running {
    pub address: SocketAddr,
    pub connections: Connections,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// Serves `root` under `limits` on 127.0.0.1, a free port.
pub fn start(root: &Path, limits: Limits) -> Running {
    let (ready, bound) = std::sync::mpsc::channel();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let root = root.to_path_buf();
    let thread = std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .expect("runtime");
        runtime.block_on(async move {
            let files = StaticFiles::new(&root).expect("a folder to serve");
            let server = Server::bind("127.0.0.1:0", limits).await.expect("bind");
            let address = server.local_addr().expect("address");
            ready
                .send((address, server.connections()))
                .expect("test waits");
            server
                .run(Arc::new(files), async {
                    let _ = stopped.await;
                })
                .await;
        });
    });
    let (address, connections) = bound.recv().expect("the server starts");
    Running {
        address,
        connections,
        stop: Some(stop),
        thread: Some(thread),
    }
}

impl Running {
    /// Waits until `open` connections are open (see [`wait_for`]).
    pub fn wait_for_open(&self, open: usize) {
        wait_for(&format!("{open} connections open"), || {
            self.connections.open() == open
        });
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Polls `condition` until it holds; panics naming `what` after [`PATIENCE`].
pub fn wait_for(what: &str, mut condition: impl FnMut() -> bool) {
    let deadline = Instant::now() + PATIENCE;
    while !condition() {
        assert!(Instant::now() < deadline, "waited {PATIENCE:?} for {what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The real `formica serve` binary, killed when dropped.
pub struct Binary {
    pub child: Child,
    pub address: String,
}

/// Starts `formica serve ROOT --address 127.0.0.1:0 EXTRA…` and reads the
/// address off its first line.
pub fn binary(root: &Path, extra: &[&str]) -> Binary {
    let mut child = Command::new(env!("CARGO_BIN_EXE_formica"))
        .arg("serve")
        .arg(root)
        .args(["--address", "127.0.0.1:0"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("formica serve starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("the banner");
    let address = line
        .split("http://")
        .nth(1)
        .and_then(|rest| rest.split('/').next())
        .unwrap_or_else(|| panic!("an address in {line:?}"))
        .to_string();
    Binary { child, address }
}

impl Drop for Binary {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One answer, read off the wire.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    /// Names lower-cased, in the order sent.
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Reply {
    /// The value of header `name` (any case), if sent.
    pub fn header(&self, name: &str) -> Option<&str> {
        let name = name.to_ascii_lowercase();
        self.headers
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_str())
    }

    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

/// A connection to `address` whose reads give up after [`PATIENCE`].
pub fn connect(address: impl std::net::ToSocketAddrs) -> TcpStream {
    let stream = TcpStream::connect(address).expect("connect");
    stream
        .set_read_timeout(Some(PATIENCE))
        .expect("read timeout");
    stream
}

/// Sends `raw` (a whole request, which should ask `Connection: close`) and
/// reads the answer to the end of the connection.
pub fn exchange(address: impl std::net::ToSocketAddrs, raw: &[u8]) -> Reply {
    let mut stream = connect(address);
    stream.write_all(raw).expect("send");
    let mut bytes = Vec::new();
    stream
        .read_to_end(&mut bytes)
        .expect("the answer, then the end");
    parse(&bytes).unwrap_or_else(|| panic!("an HTTP answer: {:?}", String::from_utf8_lossy(&bytes)))
}

/// `METHOD path` with `headers`, on a connection of its own.
pub fn ask(
    address: impl std::net::ToSocketAddrs,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
) -> Reply {
    let mut raw = format!("{method} {path} HTTP/1.1\r\nHost: test\r\nConnection: close\r\n");
    for (name, value) in headers {
        raw.extend([name, ": ", value, "\r\n"]);
    }
    raw.push_str("\r\n");
    exchange(address, raw.as_bytes())
}

/// `GET path`, on a connection of its own.
pub fn get(address: impl std::net::ToSocketAddrs, path: &str) -> Reply {
    ask(address, "GET", path, &[])
}

/// An answer's head and the bytes after it (all of them: the caller knows
/// whether a body belongs there).
pub fn parse(bytes: &[u8]) -> Option<Reply> {
    let end = head_end(bytes)?;
    let head = std::str::from_utf8(&bytes[..end]).ok()?;
    let mut lines = head.split("\r\n");
    let status = lines.next()?.split(' ').nth(1)?.parse().ok()?;
    let headers = lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            let (n, v) = l.split_once(':').unwrap_or((l, ""));
            (n.trim().to_ascii_lowercase(), v.trim().to_string())
        })
        .collect();
    Some(Reply {
        status,
        headers,
        body: bytes[end + 4..].to_vec(),
    })
}

/// Where an answer's head ends (the index of its blank line's `\r\n\r\n`).
pub fn head_end(bytes: &[u8]) -> Option<usize> {
    bytes.windows(4).position(|w| w == b"\r\n\r\n")
}

/// Reads until the peer closes; true when it did (an end of stream or a
/// reset), false when [`PATIENCE`] ran out first. What was read is returned
/// too.
pub fn closes(stream: &mut TcpStream) -> (bool, Vec<u8>) {
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        match stream.read(&mut buf) {
            Ok(0) => return (true, got),
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted
                ) =>
            {
                return (true, got)
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return (false, got)
            }
            Err(e) => panic!("reading: {e}"),
        }
    }
}
