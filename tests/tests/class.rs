//! `formica serve --class` over real sockets: the `formica` binary serves,
//! real WebSocket clients join. What a seat token and a teacher token allow
//! and refuse, every bound a client can break (size, rate, garbage, binary
//! frames, unknown rooms), and a class of simulated students that keeps
//! equal hashes through a server killed and started again.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use formica_headless::class::load::{class_load, LoadArgs};
use formica_headless::class::protocol::{Down, Role, Up};
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A class server, the real binary, on a free port (or `port`), keeping its
/// rooms in `rooms`.
struct Server {
    child: Child,
    port: u16,
}

impl Server {
    fn start(rooms: &Path, port: u16) -> Self {
        Self::with(rooms, port, &[])
    }

    fn with(rooms: &Path, port: u16, flags: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_formica"))
            .arg("serve")
            .arg(repo().join("web"))
            .arg("--class")
            .arg("--rooms")
            .arg(rooms)
            .arg("--address")
            .arg(format!("127.0.0.1:{port}"))
            .args(flags)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("formica serve starts");
        let out = child.stdout.take().expect("its output");
        let mut lines = BufReader::new(out).lines();
        let first = lines.next().expect("a line").expect("text");
        let port = first
            .split("http://127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no address in {first:?}"));
        // Keep reading, so the server never blocks on a full pipe.
        std::thread::spawn(move || for _ in lines {});
        Self { child, port }
    }

    fn url(&self) -> String {
        format!("http://127.0.0.1:{}", self.port)
    }

    fn socket(&self) -> String {
        format!("ws://127.0.0.1:{}/class/ws", self.port)
    }

    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime")
}

async fn connect(url: &str) -> Socket {
    tokio_tungstenite::connect_async(url)
        .await
        .expect("connects")
        .0
}

async fn say(ws: &mut Socket, up: &Up) {
    ws.send(Message::text(serde_json::to_string(up).expect("json")))
        .await
        .expect("sends");
}

/// The next message `pick` keeps, within 10 s.
async fn next_where<T>(ws: &mut Socket, pick: impl Fn(Down) -> Option<T>) -> Option<T> {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    loop {
        let m = tokio::time::timeout_at(deadline, ws.next()).await.ok()??;
        let Ok(Message::Text(text)) = m else { continue };
        if let Some(t) = serde_json::from_str(&text).ok().and_then(&pick) {
            return Some(t);
        }
    }
}

/// Why the server said goodbye, within 10 s.
async fn bye(ws: &mut Socket) -> Option<String> {
    goodbye(ws).await.map(|(why, _)| why)
}

/// The server's goodbye within 10 s: why, and whether to come back.
async fn goodbye(ws: &mut Socket) -> Option<(String, bool)> {
    next_where(ws, |d| match d {
        Down::Bye { why, retry } => Some((why, retry)),
        _ => None,
    })
    .await
}

fn link() -> String {
    let shared =
        formica_core::scenario::load_shared(&repo().join("worlds/test6.toml")).expect("a scenario");
    formica_core::share::encode(&shared)
}

/// A room, as its teacher made it: (teacher's socket, code, teacher token).
async fn room(server: &Server) -> (Socket, String, String) {
    let mut teacher = connect(&server.socket()).await;
    say(&mut teacher, &Up::Create { link: link() }).await;
    let (code, token) = next_where(&mut teacher, |d| match d {
        Down::Welcome {
            room,
            token,
            role: Role::Teacher,
            ..
        } => Some((room, token?)),
        _ => None,
    })
    .await
    .expect("welcomed as the teacher");
    (teacher, code, token)
}

async fn student(server: &Server, code: &str, token: Option<String>) -> (Socket, u32, String) {
    let mut ws = connect(&server.socket()).await;
    say(
        &mut ws,
        &Up::Join {
            room: code.into(),
            role: Role::Student,
            token,
            name: None,
        },
    )
    .await;
    let (seat, token) = next_where(&mut ws, |d| match d {
        Down::Welcome { seat, token, .. } => Some((seat?, token?)),
        _ => None,
    })
    .await
    .expect("a seat");
    (ws, seat, token)
}

#[test]
fn a_seat_token_drives_its_own_seat_and_no_student_acts_as_the_teacher() {
    let rooms = tempfile::tempdir().expect("a folder");
    let server = Server::start(rooms.path(), 0);
    runtime().block_on(async {
        let (mut teacher, code, teacher_token) = room(&server).await;
        let (mut a, seat_a, token_a) = student(&server, &code, None).await;
        let (_b, seat_b, token_b) = student(&server, &code, None).await;
        assert_ne!(seat_a, seat_b);
        assert_ne!(token_a, token_b);
        // A's drive is stamped as A's seat's, whatever A claims.
        say(
            &mut a,
            &Up::Drive {
                vx: 0.5,
                vy: 0.0,
                seq: Some(7),
            },
        )
        .await;
        let by = next_where(&mut teacher, |d| match d {
            Down::Tick { inputs, .. } => inputs.iter().find(|s| s.seq == Some(7)).map(|s| s.seat),
            _ => None,
        })
        .await;
        assert_eq!(by, Some(Some(seat_a)));
        // Teacher's messages from a student are refused, the student stays.
        for up in [
            Up::Pause { paused: true },
            Up::Reset,
            Up::Kick { seat: seat_b },
        ] {
            say(&mut a, &up).await;
            let why = next_where(&mut a, |d| match d {
                Down::Refused { why } => Some(why),
                _ => None,
            })
            .await;
            assert!(why.is_some_and(|w| w.contains("teacher")), "{up:?}");
        }
        // A student's token is no teacher token, nor a made-up one.
        for token in [Some(token_a.clone()), Some("0".repeat(32)), None] {
            let mut fake = connect(&server.socket()).await;
            say(
                &mut fake,
                &Up::Join {
                    room: code.clone(),
                    role: Role::Teacher,
                    token,
                    name: None,
                },
            )
            .await;
            assert!(bye(&mut fake)
                .await
                .is_some_and(|w| w.contains("teacher token")));
        }
        // A made-up seat token drives nothing.
        let mut fake = connect(&server.socket()).await;
        say(
            &mut fake,
            &Up::Join {
                room: code.clone(),
                role: Role::Student,
                token: Some("f".repeat(32)),
                name: None,
            },
        )
        .await;
        assert!(bye(&mut fake).await.is_some());
        // The teacher kicks B: B's token is then worth nothing.
        say(&mut teacher, &Up::Kick { seat: seat_b }).await;
        tokio::time::sleep(Duration::from_millis(300)).await;
        let mut back = connect(&server.socket()).await;
        say(
            &mut back,
            &Up::Join {
                room: code.clone(),
                role: Role::Student,
                token: Some(token_b),
                name: None,
            },
        )
        .await;
        assert!(bye(&mut back)
            .await
            .is_some_and(|w| w.contains("drives no seat")));
        // A reconnecting student gets its own seat back.
        drop(a);
        let (_a, again, _) = student(&server, &code, Some(token_a)).await;
        assert_eq!(again, seat_a);
        // The teacher's own token still teaches.
        let mut t2 = connect(&server.socket()).await;
        say(
            &mut t2,
            &Up::Join {
                room: code.clone(),
                role: Role::Teacher,
                token: Some(teacher_token),
                name: None,
            },
        )
        .await;
        assert!(
            next_where(&mut t2, |d| matches!(d, Down::Welcome { .. }).then_some(()))
                .await
                .is_some()
        );
    });
}

#[test]
fn every_bound_closes_the_client_that_breaks_it_with_a_reason() {
    let rooms = tempfile::tempdir().expect("a folder");
    let server = Server::start(rooms.path(), 0);
    runtime().block_on(async {
        let (_teacher, code, _) = room(&server).await;
        // No room of that code; a first message that is no join.
        let mut ws = connect(&server.socket()).await;
        say(
            &mut ws,
            &Up::Join {
                room: "ZZZZ9999".into(),
                role: Role::Observer,
                token: None,
                name: None,
            },
        )
        .await;
        assert!(bye(&mut ws).await.is_some_and(|w| w.contains("no room")));
        let mut ws = connect(&server.socket()).await;
        say(&mut ws, &Up::Ping { id: 1 }).await;
        assert!(bye(&mut ws)
            .await
            .is_some_and(|w| w.contains("first message")));
        // Garbage, a binary frame, a student's message over its size, a flood.
        let (mut s, _, _) = student(&server, &code, None).await;
        s.send(Message::text("{not json")).await.expect("sends");
        assert!(bye(&mut s)
            .await
            .is_some_and(|w| w.contains("not a message")));
        let (mut s, _, _) = student(&server, &code, None).await;
        s.send(Message::binary(vec![1u8, 2, 3]))
            .await
            .expect("sends");
        assert!(bye(&mut s)
            .await
            .is_some_and(|w| w.contains("text frames only")));
        let (mut s, _, _) = student(&server, &code, None).await;
        let big = format!(
            "{{\"t\":\"ping\",\"id\":1,\"pad\":\"{}\"}}",
            "x".repeat(4000)
        );
        s.send(Message::text(big)).await.expect("sends");
        assert!(bye(&mut s).await.is_some_and(|w| w.contains("too large")));
        let (mut s, _, _) = student(&server, &code, None).await;
        for k in 0..400u64 {
            if s.send(Message::text(format!("{{\"t\":\"ping\",\"id\":{k}}}")))
                .await
                .is_err()
            {
                break;
            }
        }
        assert!(bye(&mut s)
            .await
            .is_some_and(|w| w.contains("too many messages")));
        // A frame of 10 MB is refused by the WebSocket layer itself.
        let mut s = connect(&server.socket()).await;
        let _ = s.send(Message::text("x".repeat(10 * 1024 * 1024))).await;
        let closed = tokio::time::timeout(Duration::from_secs(10), async {
            while let Some(Ok(m)) = s.next().await {
                if matches!(m, Message::Close(_)) {
                    return true;
                }
            }
            true
        })
        .await;
        assert_eq!(closed, Ok(true));
        // The QR code of the room is served, of no other.
        let qr = reqwest_free_get(&server, &format!("/class/{code}/qr.svg")).await;
        assert!(
            qr.starts_with("HTTP/1.1 200") && qr.contains("<svg"),
            "{}",
            &qr[..qr.len().min(200)]
        );
        let none = reqwest_free_get(&server, "/class/ZZZZ9999/qr.svg").await;
        assert!(none.starts_with("HTTP/1.1 404"));
    });
}

/// A plain HTTP/1.1 GET over a socket: the status line, headers and body.
async fn reqwest_free_get(server: &Server, path: &str) -> String {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(("127.0.0.1", server.port))
        .await
        .expect("connects");
    let ask = format!(
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nConnection: close\r\n\r\n",
        server.port
    );
    s.write_all(ask.as_bytes()).await.expect("asks");
    let mut reply = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(10), s.read_to_end(&mut reply)).await;
    String::from_utf8_lossy(&reply).into_owned()
}

/// Students join, drive, drop and come back; the server is killed and
/// started again on its folder; they all end on one trajectory.
#[test]
fn a_class_keeps_one_trajectory_through_a_server_killed_and_restarted() {
    let rooms = tempfile::tempdir().expect("a folder");
    let mut server = Server::start(rooms.path(), 0);
    let (url, port) = (server.url(), server.port);
    let args = LoadArgs {
        server: url,
        room: None,
        scenario: repo().join("worlds/test6.toml"),
        clients: 6,
        seconds: 10.0,
        reconnect_every: 3.0,
        hostile: false,
        json: None,
    };
    let load = std::thread::spawn(move || class_load(&args).expect("runs"));
    std::thread::sleep(Duration::from_secs(4));
    server.kill();
    std::thread::sleep(Duration::from_millis(500));
    let started = Instant::now();
    let _again = Server::start(rooms.path(), port);
    let report = load.join().expect("the load ends");
    assert!(started.elapsed() < Duration::from_secs(20));
    assert_eq!(report.clients, 6);
    assert_eq!(report.unresolved, 0, "{report:?}");
    assert!(
        report.common_step >= 500,
        "they went on after the restart: {report:?}"
    );
    assert!(
        report.reconnects >= 6,
        "each came back at least once: {report:?}"
    );
    assert!(report.latencies > 50, "{report:?}");
}

/// The room, client, socket and idle bounds, each set small, each refusing
/// the one past it; and the failed joins of one address.
#[test]
fn rooms_clients_sockets_idle_time_and_failed_joins_are_bounded() {
    let rooms = tempfile::tempdir().expect("a folder");
    let flags = [
        "--max-rooms",
        "2",
        "--max-room-clients",
        "3",
        "--max-sockets",
        "12",
        "--idle-timeout",
        "2",
    ];
    let server = Server::with(rooms.path(), 0, &flags);
    runtime().block_on(async {
        let (_t1, code, _) = room(&server).await;
        let (_t2, _, _) = room(&server).await;
        let mut third = connect(&server.socket()).await;
        say(&mut third, &Up::Create { link: link() }).await;
        assert!(bye(&mut third).await.is_some_and(|w| w.contains("2 rooms")));
        // The teacher and two students fill the room; a third student does not fit.
        let (a, _, _) = student(&server, &code, None).await;
        let (_b, _, _) = student(&server, &code, None).await;
        let mut c = connect(&server.socket()).await;
        say(
            &mut c,
            &Up::Join {
                room: code.clone(),
                role: Role::Student,
                token: None,
                name: None,
            },
        )
        .await;
        assert!(bye(&mut c).await.is_some_and(|w| w.contains("3 clients")));
        // A client that goes silent — not even answering the server's pings,
        // as a phone that lost its network — is closed after 2 s.
        // The server frees the dropped student's place once it has read
        // the close; a join that comes first is refused as one too many,
        // and tried again.
        drop(a);
        let mut said = String::new();
        for _ in 0..5 {
            said = silent_client(&server, &code, Duration::from_secs(4)).await;
            if !said.contains("3 clients") {
                break;
            }
        }
        assert!(said.contains("nothing heard"), "{said}");
        assert!(
            said.contains(r#""retry":true"#),
            "a quiet client comes back: {said}"
        );
        // Twelve sockets at most: the thirteenth is refused its upgrade.
        let mut open = Vec::new();
        let mut refused = false;
        for _ in 0..13 {
            match tokio_tungstenite::connect_async(server.socket()).await {
                Ok((ws, _)) => open.push(ws),
                Err(_) => refused = true,
            }
        }
        assert!(refused, "{} sockets open", open.len());
        drop(open);
        tokio::time::sleep(Duration::from_millis(300)).await;
        // Twenty failed joins a minute from one address, then none at all.
        for k in 0..20 {
            let mut ws = connect(&server.socket()).await;
            say(
                &mut ws,
                &Up::Join {
                    room: "ZZZZ9999".into(),
                    role: Role::Observer,
                    token: None,
                    name: None,
                },
            )
            .await;
            let why = bye(&mut ws).await;
            assert!(
                why.as_deref().is_some_and(|w| w.contains("no room")),
                "join {k}: {why:?}"
            );
        }
        let mut ws = connect(&server.socket()).await;
        say(
            &mut ws,
            &Up::Join {
                room: code.clone(),
                role: Role::Observer,
                token: None,
                name: None,
            },
        )
        .await;
        assert!(bye(&mut ws)
            .await
            .is_some_and(|w| w.contains("too many failed joins")));
    });
}

/// A WebSocket client by hand, that joins `code` as a projector and then
/// neither sends nor reads for `quiet` — no pong either, which a library
/// sends on its own — and returns what the server sent it meanwhile.
async fn silent_client(server: &Server, code: &str, quiet: Duration) -> String {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(("127.0.0.1", server.port))
        .await
        .expect("connects");
    let ask = "GET /class/ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    s.write_all(ask.as_bytes()).await.expect("asks");
    let join = serde_json::to_vec(&Up::Join {
        room: code.into(),
        role: Role::Observer,
        token: None,
        name: None,
    })
    .expect("json");
    // A text frame, masked with the key 0 (a client's frames must be masked).
    let mut frame = vec![
        0x81u8,
        0x80 | u8::try_from(join.len()).expect("short"),
        0,
        0,
        0,
        0,
    ];
    frame.extend_from_slice(&join);
    s.write_all(&frame).await.expect("joins");
    tokio::time::sleep(quiet).await;
    let mut got = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(5), s.read_to_end(&mut got)).await;
    String::from_utf8_lossy(&got).into_owned()
}

/// Waits up to 10 s for `gone` to hold.
async fn until(gone: impl Fn() -> bool) -> bool {
    for _ in 0..100 {
        if gone() {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    gone()
}

/// A join of room `code` that the server turns away: why.
async fn turned_away(server: &Server, code: &str) -> Option<String> {
    let mut ws = connect(&server.socket()).await;
    say(
        &mut ws,
        &Up::Join {
            room: code.into(),
            role: Role::Observer,
            token: None,
            name: None,
        },
    )
    .await;
    bye(&mut ws).await
}

/// A class ends when its teacher ends it, or when nobody has been in it for
/// `--room-expiry`: every client is told why and closed, the room's folder
/// is removed, and its code lets nobody in; a student cannot end a class.
#[test]
fn a_class_its_teacher_ends_or_nobody_is_in_closes_and_leaves_no_files() {
    let rooms = tempfile::tempdir().expect("a folder");
    let server = Server::with(rooms.path(), 0, &["--room-expiry", "2"]);
    runtime().block_on(async {
        let (mut teacher, code, _) = room(&server).await;
        let (mut ana, _, _) = student(&server, &code, None).await;
        assert!(rooms.path().join(&code).is_dir(), "the room is on disk");
        say(&mut ana, &Up::Close).await;
        let refused = next_where(&mut ana, |d| match d {
            Down::Refused { why } => Some(why),
            _ => None,
        })
        .await;
        assert_eq!(
            refused.as_deref(),
            Some("only the room's teacher may do that")
        );
        say(&mut teacher, &Up::Close).await;
        let over = Some(("the teacher ended the class".to_owned(), false));
        assert_eq!(goodbye(&mut ana).await, over, "and nobody comes back");
        assert_eq!(goodbye(&mut teacher).await, over);
        let folder = rooms.path().join(&code);
        assert!(
            until(|| !folder.exists()).await,
            "the room's folder is removed"
        );
        assert_eq!(
            turned_away(&server, &code).await,
            Some(format!("no room {code} on this server"))
        );

        // A room everyone left expires; one with somebody in it does not.
        let (teacher, quiet, _) = room(&server).await;
        let (mut kept_teacher, kept, _) = room(&server).await;
        drop(teacher);
        let folder = rooms.path().join(&quiet);
        assert!(until(|| !folder.exists()).await, "the empty room expired");
        assert_eq!(
            turned_away(&server, &quiet).await,
            Some(format!("no room {quiet} on this server"))
        );
        // The teacher of the other room is still in it, answering pings.
        say(&mut kept_teacher, &Up::Ping { id: 1 }).await;
        let pong = next_where(&mut kept_teacher, |d| match d {
            Down::Pong { id } => Some(id),
            _ => None,
        })
        .await;
        assert_eq!(pong, Some(1));
        assert!(rooms.path().join(&kept).is_dir(), "the room in use stays");
    });
}
