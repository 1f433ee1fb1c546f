//! `formica class-load`: a class of simulated students against a class
//! server. Each is a real WebSocket client stepping its own core
//! ([`Follower`]): it joins, drives its seat at random, reports its hash,
//! drops its connection now and then and comes back with its seat token,
//! and reconnects by itself when the server goes away. Optional hostile
//! clients flood the room with random frames and one oversized frame. The
//! report counts what happened and times each input from sent to
//! confirmed.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde::Serialize;
use tokio_tungstenite::tungstenite::Message;

use super::client::Follower;
use super::protocol::{Down, Role, Up};
use super::server::SOCKET_PATH;

/// Steps a student takes before it lets the others run.
const CATCH_UP_SLICE: u64 = 200;

/// `formica class-load` options.
#[derive(Clone, Debug, clap::Args)]
pub struct LoadArgs {
    /// The class server, e.g. http://127.0.0.1:8000.
    #[arg(long)]
    pub server: String,
    /// The room to join; without it one is created, as a teacher would,
    /// on `--scenario`.
    #[arg(long)]
    pub room: Option<String>,
    /// The scenario of the room created without `--room`.
    #[arg(long, default_value = "worlds/test6.toml")]
    pub scenario: PathBuf,
    /// Simulated students.
    #[arg(long, default_value = "40", value_parser = clap::value_parser!(u32).range(1..=2000))]
    pub clients: u32,
    /// How long they stay, seconds.
    #[arg(long, default_value = "30")]
    pub seconds: f64,
    /// Each student drops its connection and comes back about this often,
    /// seconds (0: never).
    #[arg(long, default_value = "10")]
    pub reconnect_every: f64,
    /// Hostile clients too: one sends 1 000 random frames, one a 10 MB frame.
    #[arg(long)]
    pub hostile: bool,
    /// Write the report as JSON here too.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// What a load run saw.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LoadReport {
    /// Students.
    pub clients: u32,
    /// Messages the students sent and received.
    pub messages: u64,
    /// Hash mismatches the server reported (each answered by a resync).
    pub desyncs: u64,
    /// Resyncs received (after a mismatch).
    pub resyncs: u64,
    /// Students whose hash at the last step they all reported differs from
    /// the others' (desyncs left unresolved).
    pub unresolved: u64,
    /// The last step every student reported a hash of.
    pub common_step: u64,
    /// Connections made again, after a drop or a server restart.
    pub reconnects: u64,
    /// Input sent → its step confirmed, median, ms.
    pub p50_latency_ms: f64,
    /// Input sent → its step confirmed, 99th percentile, ms.
    pub p99_latency_ms: f64,
    /// The same, over the inputs sent in the 3 s after the hostile clients
    /// struck (0 without them).
    pub p99_latency_after_hostile_ms: f64,
    /// Inputs timed.
    pub latencies: usize,
    /// Messages the server refused, and connections it closed with a reason.
    pub rejected: u64,
    /// Hostile clients the server closed.
    pub hostile_dropped: u64,
}

/// Why a load run could not run.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The server address is not `http://host:port`.
    #[error("--server {0}: give the class server's address, e.g. http://127.0.0.1:8000")]
    Address(String),
    /// The room could not be made.
    #[error("cannot create a room: {0}")]
    Create(String),
    /// The scenario does not load.
    #[error(transparent)]
    Scenario(#[from] formica_core::scenario::ScenarioError),
    /// The report cannot be written.
    #[error("{0}: cannot write the report: {1}")]
    Write(PathBuf, std::io::Error),
    /// tokio's runtime cannot start.
    #[error("cannot start: {0}")]
    Runtime(std::io::Error),
}

/// The WebSocket address of the server at `http`.
fn socket_url(http: &str) -> Result<String, LoadError> {
    let rest = http
        .strip_prefix("http://")
        .ok_or_else(|| LoadError::Address(http.into()))?;
    let host = rest.trim_end_matches('/');
    if host.is_empty() || host.contains('/') {
        return Err(LoadError::Address(http.into()));
    }
    Ok(format!("ws://{host}{SOCKET_PATH}"))
}

/// What every student adds to.
#[derive(Default)]
struct Tally {
    report: LoadReport,
    latencies: Vec<(Instant, f64)>,
    /// Per student: its hash at each report step.
    hashes: Vec<BTreeMap<u64, String>>,
}

type Shared = Arc<Mutex<Tally>>;

fn add(tally: &Shared, f: impl FnOnce(&mut Tally)) {
    if let Ok(mut t) = tally.lock() {
        f(&mut t);
    }
}

/// Runs the load and reports it.
///
/// # Errors
/// A bad address or scenario, a room that cannot be made, a report that
/// cannot be written.
pub fn class_load(args: &LoadArgs) -> Result<LoadReport, LoadError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(LoadError::Runtime)?;
    let report = runtime.block_on(load(args))?;
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&report).unwrap_or_default();
        std::fs::write(path, json + "\n").map_err(|e| LoadError::Write(path.clone(), e))?;
    }
    Ok(report)
}

async fn load(args: &LoadArgs) -> Result<LoadReport, LoadError> {
    let url = socket_url(&args.server)?;
    let tally: Shared = Arc::new(Mutex::new(Tally {
        hashes: vec![BTreeMap::new(); args.clients as usize],
        ..Tally::default()
    }));
    let end = Instant::now() + Duration::from_secs_f64(args.seconds.max(0.1));
    let (room, teacher) = if let Some(room) = &args.room {
        (room.clone(), None)
    } else {
        let shared = formica_core::scenario::load_shared(&args.scenario)?;
        let link = formica_core::share::encode(&shared);
        let (room, token, ws) = create(&url, &link).await?;
        let teacher = teach(
            ws,
            Arc::clone(&tally),
            end,
            url.clone(),
            room.clone(),
            token,
        );
        (room, Some(tokio::spawn(teacher)))
    };
    let mut students = Vec::new();
    for k in 0..args.clients {
        let student = Student {
            url: url.clone(),
            room: room.clone(),
            index: k as usize,
            reconnect_every: args.reconnect_every,
            end,
        };
        students.push(tokio::spawn(student.run(Arc::clone(&tally))));
        // Not all in the same millisecond, as a class is not.
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let struck = if args.hostile {
        tokio::time::sleep(Duration::from_secs_f64(args.seconds / 3.0)).await;
        Some(hostile(&url, &room, &tally).await)
    } else {
        None
    };
    for s in students {
        let _ = s.await;
    }
    if let Some(t) = teacher {
        let _ = t.await;
    }
    let tally = Arc::try_unwrap(tally)
        .ok()
        .and_then(|m| m.into_inner().ok())
        .unwrap_or_default();
    Ok(finish(tally, args.clients, struck))
}

/// The report from what the students added up.
fn finish(mut tally: Tally, clients: u32, struck: Option<Instant>) -> LoadReport {
    let mut all: Vec<f64> = tally.latencies.iter().map(|(_, ms)| *ms).collect();
    let mut after: Vec<f64> = struck.map_or_else(Vec::new, |at| {
        tally
            .latencies
            .iter()
            .filter(|(sent, _)| *sent >= at && *sent < at + Duration::from_secs(3))
            .map(|(_, ms)| *ms)
            .collect()
    });
    let mut r = tally.report;
    r.clients = clients;
    r.latencies = all.len();
    r.p50_latency_ms = percentile(&mut all, 0.50);
    r.p99_latency_ms = percentile(&mut all, 0.99);
    r.p99_latency_after_hostile_ms = percentile(&mut after, 0.99);
    // The last step every student reported, and how many differ there.
    let common = tally
        .hashes
        .iter()
        .map(|h| h.keys().next_back().copied().unwrap_or(0))
        .min()
        .unwrap_or(0);
    r.common_step = common;
    let mut seen: BTreeMap<&str, u64> = BTreeMap::new();
    for h in &tally.hashes {
        if let Some(hash) = h.get(&common) {
            *seen.entry(hash).or_default() += 1;
        }
    }
    let most = seen.values().copied().max().unwrap_or(0);
    r.unresolved = u64::from(clients).saturating_sub(most);
    tally.hashes.clear();
    r
}

fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "an index into a short list"
    )]
    let i = ((values.len() - 1) as f64 * q).round() as usize;
    values[i.min(values.len() - 1)]
}

type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

fn text(up: &Up) -> Message {
    Message::text(serde_json::to_string(up).unwrap_or_default())
}

fn read(message: &Message) -> Option<Down> {
    match message {
        Message::Text(t) => serde_json::from_str(t).ok(),
        _ => None,
    }
}

/// A new room on `link`, as its teacher: its code, the teacher token and
/// the teacher's connection.
async fn create(url: &str, link: &str) -> Result<(String, String, Socket), LoadError> {
    let (mut ws, _) = tokio_tungstenite::connect_async(url)
        .await
        .map_err(|e| LoadError::Create(e.to_string()))?;
    ws.send(text(&Up::Create { link: link.into() }))
        .await
        .map_err(|e| LoadError::Create(e.to_string()))?;
    while let Some(Ok(m)) = ws.next().await {
        match read(&m) {
            Some(Down::Welcome { room, token, .. }) => {
                return Ok((room, token.unwrap_or_default(), ws));
            }
            Some(Down::Bye { why, .. }) => return Err(LoadError::Create(why)),
            _ => {}
        }
    }
    Err(LoadError::Create("the server closed the connection".into()))
}

/// The teacher's connection: it keeps the server's count of desyncs, and
/// comes back after a restart with the teacher token.
async fn teach(
    mut ws: Socket,
    tally: Shared,
    end: Instant,
    url: String,
    room: String,
    token: String,
) {
    loop {
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return;
        }
        match tokio::time::timeout(left, ws.next()).await {
            Ok(Some(Ok(m))) => {
                if let Some(Down::Seats { desyncs, .. }) = read(&m) {
                    add(&tally, |t| t.report.desyncs = t.report.desyncs.max(desyncs));
                }
            }
            Err(_) => return,
            Ok(_) => loop {
                // The server went away: back as the teacher once it returns.
                tokio::time::sleep(Duration::from_millis(200)).await;
                if Instant::now() >= end {
                    return;
                }
                if let Ok((mut again, _)) = tokio_tungstenite::connect_async(url.as_str()).await {
                    let join = Up::Join {
                        room: room.clone(),
                        role: Role::Teacher,
                        token: Some(token.clone()),
                        name: None,
                    };
                    if again.send(text(&join)).await.is_ok() {
                        ws = again;
                        break;
                    }
                }
            },
        }
    }
}

/// One simulated student.
struct Student {
    url: String,
    room: String,
    index: usize,
    reconnect_every: f64,
    end: Instant,
}

/// How a connection of a student ended.
enum Ended {
    /// The run is over.
    Done,
    /// The student dropped it, to come back.
    Dropped,
    /// The server went away or closed it.
    Lost,
}

impl Student {
    async fn run(self, tally: Shared) {
        let mut token: Option<String> = None;
        let mut rng = formica_core::rng::Rng::new(0x5eed_0000 + self.index as u64);
        let mut follower = Follower::new();
        let mut first = true;
        while Instant::now() < self.end {
            if !first {
                add(&tally, |t| t.report.reconnects += 1);
            }
            first = false;
            let Ok((ws, _)) = tokio_tungstenite::connect_async(self.url.as_str()).await else {
                // The server is away (a restart): try again shortly.
                tokio::time::sleep(Duration::from_millis(200)).await;
                continue;
            };
            match self
                .session(ws, &mut token, &mut follower, &mut rng, &tally)
                .await
            {
                Ended::Done => return,
                Ended::Dropped => {}
                Ended::Lost => tokio::time::sleep(Duration::from_millis(200)).await,
            }
        }
    }

    /// One connection: join, follow the ticks, drive, until it ends.
    async fn session(
        &self,
        mut ws: Socket,
        token: &mut Option<String>,
        follower: &mut Follower,
        rng: &mut formica_core::rng::Rng,
        tally: &Shared,
    ) -> Ended {
        let join = Up::Join {
            room: self.room.clone(),
            role: Role::Student,
            token: token.clone(),
            name: Some(format!("student {}", self.index + 1)),
        };
        if ws.send(text(&join)).await.is_err() {
            return Ended::Lost;
        }
        let stay = if self.reconnect_every > 0.0 {
            Duration::from_secs_f64(self.reconnect_every * rng.uniform(0.5, 1.5))
        } else {
            Duration::MAX / 4
        };
        let leave = (Instant::now() + stay).min(self.end);
        let mut drives = tokio::time::interval(Duration::from_millis(100));
        let mut sent: BTreeMap<u64, Instant> = BTreeMap::new();
        let mut seq = 0u64;
        let mut seat = None;
        loop {
            tokio::select! {
                m = ws.next() => {
                    let Some(Ok(m)) = m else { return Ended::Lost };
                    add(tally, |t| t.report.messages += 1);
                    let Some(down) = read(&m) else { continue };
                    match &down {
                        Down::Welcome { token: t, seat: s, .. } => {
                            if t.is_some() {
                                token.clone_from(t);
                            }
                            seat = *s;
                        }
                        Down::Resync { .. } => add(tally, |t| t.report.resyncs += 1),
                        Down::Refused { .. } => add(tally, |t| t.report.rejected += 1),
                        Down::Bye { .. } => {
                            add(tally, |t| t.report.rejected += 1);
                            return Ended::Lost;
                        }
                        Down::Tick { inputs, .. } => {
                            let now = Instant::now();
                            for s in inputs.iter().filter(|s| s.seat == seat && seat.is_some()) {
                                if let Some(at) = s.seq.and_then(|q| sent.remove(&q)) {
                                    let ms = now.duration_since(at).as_secs_f64() * 1000.0;
                                    add(tally, |t| t.latencies.push((at, ms)));
                                }
                            }
                            // Inputs older than a second were coalesced away.
                            sent.retain(|_, at| now.duration_since(*at) < Duration::from_secs(1));
                        }
                        _ => {}
                    }
                    if follower.receive(&down).is_err() {
                        return Ended::Lost;
                    }
                    // A welcome replays the room from its start: in slices,
                    // so the other students' tasks on this thread go on.
                    let mut reports = follower.catch_up(CATCH_UP_SLICE);
                    while follower.step() < follower.upto() {
                        tokio::task::yield_now().await;
                        reports.extend(follower.catch_up(CATCH_UP_SLICE));
                    }
                    for report in reports {
                        if let Up::Hash { step, hash } = &report {
                            let index = self.index;
                            add(tally, |t| {
                                if let Some(h) = t.hashes.get_mut(index) {
                                    h.insert(*step, hash.clone());
                                    while h.len() > 64 {
                                        h.pop_first();
                                    }
                                }
                            });
                        }
                        if ws.send(text(&report)).await.is_err() {
                            return Ended::Lost;
                        }
                        add(tally, |t| t.report.messages += 1);
                    }
                }
                _ = drives.tick() => {
                    if Instant::now() >= leave {
                        let _ = ws.close(None).await;
                        return if Instant::now() >= self.end { Ended::Done } else { Ended::Dropped };
                    }
                    if seat.is_none() {
                        continue;
                    }
                    seq += 1;
                    let drive = Up::Drive { vx: rng.uniform(-1.5, 1.5), vy: rng.uniform(-1.5, 1.5), seq: Some(seq) };
                    sent.insert(seq, Instant::now());
                    if ws.send(text(&drive)).await.is_err() {
                        return Ended::Lost;
                    }
                    add(tally, |t| t.report.messages += 1);
                }
            }
        }
    }
}

/// Two hostile clients: one floods the room with 1 000 frames of random
/// bytes, one sends a frame of 10 MB. Returns when both are closed (or
/// after 10 s), with the time they struck.
async fn hostile(url: &str, room: &str, tally: &Shared) -> Instant {
    let at = Instant::now();
    let join = Up::Join {
        room: room.into(),
        role: Role::Observer,
        token: None,
        name: None,
    };
    let flood = async {
        let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
            return false;
        };
        let _ = ws.send(text(&join)).await;
        let mut rng = formica_core::rng::Rng::new(0xbad);
        for _ in 0..1000 {
            #[expect(clippy::cast_possible_truncation, reason = "a random byte")]
            let junk: String = (0..64)
                .map(|_| char::from((rng.next_u64() % 94 + 33) as u8))
                .collect();
            if ws.send(Message::text(junk)).await.is_err() {
                break;
            }
        }
        closed(&mut ws).await
    };
    let huge = async {
        let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
            return false;
        };
        let _ = ws.send(text(&join)).await;
        let _ = ws.send(Message::text("x".repeat(10 * 1024 * 1024))).await;
        closed(&mut ws).await
    };
    let (a, b) = tokio::time::timeout(Duration::from_secs(10), async { tokio::join!(flood, huge) })
        .await
        .unwrap_or((false, false));
    add(tally, |t| {
        t.report.hostile_dropped += u64::from(a) + u64::from(b);
    });
    at
}

/// Whether the server closes `ws` (within 5 s).
async fn closed(ws: &mut Socket) -> bool {
    tokio::time::timeout(Duration::from_secs(5), async {
        while let Some(m) = ws.next().await {
            match m {
                Ok(Message::Close(_)) | Err(_) => return true,
                Ok(_) => {}
            }
        }
        true
    })
    .await
    .unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_socket_is_found_from_the_page_s_address() {
        assert_eq!(
            socket_url("http://127.0.0.1:8000").ok().as_deref(),
            Some("ws://127.0.0.1:8000/class/ws")
        );
        assert_eq!(
            socket_url("http://host:1/").ok().as_deref(),
            Some("ws://host:1/class/ws")
        );
        assert!(socket_url("ws://host:1").is_err());
        assert!(socket_url("http://host/path").is_err());
        assert!(socket_url("http://").is_err());
    }

    #[test]
    fn percentiles_are_of_the_values_sorted() {
        let mut v = vec![5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(percentile(&mut v, 0.5), 3.0);
        assert_eq!(percentile(&mut v, 0.99), 5.0);
        assert_eq!(percentile(&mut [], 0.5), 0.0);
    }
}
