//! `formica serve` under clients that misbehave or crowd in, over real
//! sockets: idle, slow and stalled clients are closed by the timeouts (made
//! short here; each test waits for the socket to close, with a generous
//! deadline, and times nothing), the connection limit holds the extra
//! clients back until there is room, a thousand downloads at once stay in
//! bounded memory (the real binary, its peak resident size read from /proc),
//! and the command reports a busy port and stops on Ctrl-C.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod http;

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use formica_headless::serve::Limits;
use http::{binary, closes, connect, get, limits, pattern, put, site, start, wait_for, PATIENCE};

fn with_timeouts(header: f64, stall: f64) -> Limits {
    Limits {
        header_timeout: Duration::from_secs_f64(header),
        stall_timeout: Duration::from_secs_f64(stall),
        ..limits()
    }
}

#[test]
fn a_client_that_sends_nothing_is_closed_after_the_header_timeout() {
    let (root, _) = site("idle");
    put(&root, "index.html", "home");
    let server = start(&root, with_timeouts(0.3, 600.0));
    let mut idle = connect(server.address);
    let (closed, said) = closes(&mut idle);
    assert!(closed, "the server closed the idle connection");
    assert!(
        said.is_empty(),
        "and said nothing: {:?}",
        String::from_utf8_lossy(&said)
    );
    server.wait_for_open(0);
}

#[test]
fn an_idle_keep_alive_connection_is_closed() {
    let (root, _) = site("keep-alive");
    put(&root, "index.html", "home");
    let server = start(&root, with_timeouts(0.3, 600.0));
    let mut stream = connect(server.address);
    stream
        .write_all(b"GET / HTTP/1.1\r\nHost: test\r\n\r\n")
        .expect("send");
    let (closed, said) = closes(&mut stream);
    assert!(closed, "closed once idle after its answer");
    let reply = http::parse(&said).expect("the answer came first");
    assert_eq!((reply.status, reply.text().as_str()), (200, "home"));
}

#[test]
fn a_slowloris_is_cut_before_its_headers_end() {
    let (root, _) = site("slowloris");
    put(&root, "index.html", "home");
    let server = start(&root, with_timeouts(0.5, 600.0));
    let mut stream = connect(server.address);
    stream
        .write_all(b"GET / HTTP/1.1\r\nHost: test\r\nX-Slow: ")
        .expect("send");
    stream
        .set_read_timeout(Some(Duration::from_millis(50)))
        .expect("read timeout");
    // A header byte every 50 ms, forever — each one resets any idle timer,
    // only a deadline on the whole head ends it.
    let deadline = Instant::now() + PATIENCE;
    let mut buf = [0u8; 256];
    let said = loop {
        assert!(Instant::now() < deadline, "the slowloris was never cut");
        if stream.write_all(b"a").is_err() {
            break Vec::new();
        }
        match stream.read(&mut buf) {
            Ok(n) => break buf[..n].to_vec(),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => break Vec::new(),
        }
    };
    assert!(
        said.is_empty(),
        "cut without an answer: {:?}",
        String::from_utf8_lossy(&said)
    );
    server.wait_for_open(0);
}

#[test]
fn a_client_that_stops_reading_a_download_is_cut() {
    let (root, _) = site("stall");
    // 64 MiB, sparse: more than any socket buffers hold, so the server is
    // left with bytes it cannot send.
    let big = std::fs::File::create(root.join("big.bin")).expect("create");
    big.set_len(64 << 20).expect("size");
    let server = start(&root, with_timeouts(600.0, 0.5));
    let mut stream = connect(server.address);
    stream
        .write_all(b"GET /big.bin HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n")
        .expect("send");
    server.wait_for_open(1);
    // Read nothing, until the server gives up on this connection.
    server.wait_for_open(0);
    let mut got = Vec::new();
    let _ = stream.read_to_end(&mut got);
    assert!(got.len() < 64 << 20, "cut short: {} bytes", got.len());
}

#[test]
fn idle_clients_under_the_limit_do_not_delay_a_new_one() {
    let (root, _) = site("many-idle");
    put(&root, "index.html", "home");
    let server = start(
        &root,
        Limits {
            max_connections: 300,
            ..with_timeouts(600.0, 600.0)
        },
    );
    let idle: Vec<TcpStream> = (0..250).map(|_| connect(server.address)).collect();
    server.wait_for_open(250);
    let reply = get(server.address, "/");
    assert_eq!((reply.status, reply.text().as_str()), (200, "home"));
    drop(idle);
}

#[test]
fn past_the_limit_a_client_waits_for_a_free_connection() {
    let (root, _) = site("limit");
    put(&root, "index.html", "home");
    let server = start(
        &root,
        Limits {
            max_connections: 2,
            ..with_timeouts(600.0, 600.0)
        },
    );
    let first = connect(server.address);
    let second = connect(server.address);
    server.wait_for_open(2);
    let mut third = connect(server.address);
    third
        .write_all(b"GET / HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n")
        .expect("send");
    third
        .set_read_timeout(Some(Duration::from_millis(300)))
        .expect("read timeout");
    let mut buf = [0u8; 64];
    match third.read(&mut buf) {
        Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
        other => panic!("a third client was served past a limit of 2: {other:?}"),
    }
    assert_eq!(server.connections.open(), 2);
    drop(first);
    third
        .set_read_timeout(Some(PATIENCE))
        .expect("read timeout");
    let mut said = Vec::new();
    third
        .read_to_end(&mut said)
        .expect("served once there is room");
    let reply = http::parse(&said).expect("an answer");
    assert_eq!((reply.status, reply.text().as_str()), (200, "home"));
    drop(second);
}

#[test]
fn idle_clients_at_the_limit_are_closed_to_make_room() {
    let (root, _) = site("limit-idle");
    put(&root, "index.html", "home");
    let server = start(
        &root,
        Limits {
            max_connections: 4,
            ..with_timeouts(0.5, 600.0)
        },
    );
    let mut idle: Vec<TcpStream> = (0..4).map(|_| connect(server.address)).collect();
    server.wait_for_open(4);
    let reply = get(server.address, "/");
    assert_eq!((reply.status, reply.text().as_str()), (200, "home"));
    for stream in &mut idle {
        assert!(closes(stream).0, "each idle client was closed");
    }
}

/// The server's peak resident memory in bytes (VmHWM: the kernel's high-water
/// mark, so no sample can miss the peak).
fn peak_memory(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc");
    let kib: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    kib * 1024
}

/// `clients` downloads at once of a 2.4 MB file (the page's module is that
/// size) from the real binary. Every client first reads its answer's head
/// and waits until all have theirs, so every download is under way at the
/// same moment — each with its file open and its chunk read — before any is
/// read further. Every body is checked byte for byte. Returns the server's
/// peak memory before and after, and the time the downloads took.
fn downloads_at_once(clients: usize) -> (u64, u64, Duration) {
    const SIZE: usize = 2_400_000;
    let (root, _) = site(&format!("downloads-{clients}"));
    let file = Arc::new(pattern(SIZE));
    put(&root, "pkg/formica_wasm_bg.wasm", file.as_slice());
    let server = binary(&root, &["--max-connections", &clients.to_string()]);
    let before = peak_memory(server.child.id());
    let started = Instant::now();
    let heads = Arc::new(AtomicUsize::new(0));
    let threads: Vec<_> = (0..clients)
        .map(|_| {
            let (file, heads, address) = (
                Arc::clone(&file),
                Arc::clone(&heads),
                server.address.clone(),
            );
            std::thread::Builder::new()
                .stack_size(256 * 1024)
                .spawn(move || download(&address, &file, &heads, clients))
                .expect("a client thread")
        })
        .collect();
    for thread in threads {
        thread.join().expect("a client ran to its end");
    }
    let took = started.elapsed();
    (before, peak_memory(server.child.id()), took)
}

/// One client of [`downloads_at_once`].
fn download(address: &str, file: &[u8], heads: &AtomicUsize, clients: usize) {
    let mut stream = connect(address);
    stream
        .write_all(
            b"GET /pkg/formica_wasm_bg.wasm HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n",
        )
        .expect("send");
    let mut got = Vec::new();
    let mut buf = vec![0u8; 64 * 1024];
    let end = loop {
        let n = stream.read(&mut buf).expect("the head");
        assert!(n > 0, "closed before the head");
        got.extend_from_slice(&buf[..n]);
        if let Some(end) = http::head_end(&got) {
            break end;
        }
    };
    let head = String::from_utf8_lossy(&got[..end]).into_owned();
    assert!(head.starts_with("HTTP/1.1 200"), "{head}");
    heads.fetch_add(1, Ordering::SeqCst);
    wait_for("every download under way", || {
        heads.load(Ordering::SeqCst) == clients
    });
    let mut offset = got.len() - end - 4;
    assert!(got[end + 4..] == file[..offset], "the body's first bytes");
    loop {
        let n = stream.read(&mut buf).expect("the body");
        if n == 0 {
            break;
        }
        assert!(
            buf[..n] == file[offset..offset + n],
            "the body at byte {offset}"
        );
        offset += n;
    }
    assert_eq!(offset, file.len(), "the whole body");
}

/// The measure: 1 000 downloads of the module at once, in at most
/// 100 MB (numbers in TESTING.md). The server process needs two files per
/// download (the socket, the file) and this one a socket per client.
#[test]
fn a_thousand_downloads_at_once_stay_under_100_mb() {
    let files = open_files_allowed();
    assert!(
        files >= 2_500,
        "needs `ulimit -n` of 2 500 or more, not {files}"
    );
    let (before, peak, took) = downloads_at_once(1000);
    eprintln!(
        "1000 downloads: peak {} MB (idle {} MB), {took:?}",
        peak >> 20,
        before >> 20
    );
    assert!(peak <= 100 << 20, "peak resident memory {} MB", peak >> 20);
}

/// This process's soft limit of open files, from /proc.
fn open_files_allowed() -> u64 {
    std::fs::read_to_string("/proc/self/limits")
        .expect("/proc/self/limits")
        .lines()
        .find_map(|l| l.strip_prefix("Max open files"))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(u64::MAX)
}

#[test]
fn a_busy_port_is_an_error_line_and_status_2() {
    let (root, _) = site("busy");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
    let address = taken.local_addr().expect("address").to_string();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_formica"))
        .arg("serve")
        .arg(&root)
        .args(["--address", &address])
        .output()
        .expect("formica runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ")
            && stderr.contains(&address)
            && stderr.contains("cannot listen"),
        "{stderr}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_formica"))
        .arg("serve")
        .arg(&root)
        .args(["--header-timeout", "0"])
        .output()
        .expect("formica runs");
    assert_eq!(out.status.code(), Some(2), "a zero timeout is refused");
}

#[test]
fn ctrl_c_stops_the_server_and_it_exits_0() {
    let (root, _) = site("ctrl-c");
    put(&root, "index.html", "home");
    let mut server = binary(&root, &[]);
    assert_eq!(get(&server.address, "/").status, 200);
    let idle = connect(&server.address);
    let sent = std::process::Command::new("kill")
        .args(["-INT", &server.child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let mut status = None;
    wait_for("the server to exit", || {
        status = server.child.try_wait().expect("wait");
        status.is_some()
    });
    assert_eq!(status.and_then(|s| s.code()), Some(0));
    drop(idle);
}
