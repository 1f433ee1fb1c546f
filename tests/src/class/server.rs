//! The class over the network: the WebSocket at `/class/ws` that clients
//! join rooms through, one task per room owning its [`Room`] and its clock,
//! one task per connection reading and writing its frames, and the room
//! codes' QR codes at `/class/CODE/qr.svg`. The page's files are served
//! beside, by the same server.
//!
//! A connection's first message creates a room or joins one. After that
//! every frame is checked — its size against its role's bound, its rate
//! against a token bucket, its text as a [`Up`] — and any breach closes
//! that connection with the reason, while the room goes on: a room task
//! never waits on a client (a client whose queue of outgoing messages is
//! full is closed, not waited for).

use std::collections::{BTreeMap, HashMap};
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use hyper::body::Incoming;
use hyper::header::{self, HeaderValue};
use hyper::{Request, Response, StatusCode};
use hyper_util::rt::TokioIo;
use tokio::sync::{mpsc, oneshot};
use tokio_tungstenite::tungstenite::protocol::{Role as WsRole, WebSocketConfig};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::WebSocketStream;

use super::protocol::{Down, Role, Up};
use super::room::{Refused, Room, Verdict};
use super::store::{self, RoomFiles, TickRecord};
use super::{tokens, Bounds};
use crate::serve::{Body, Handler, StaticFiles};

/// The path of the class's WebSocket.
pub const SOCKET_PATH: &str = "/class/ws";

/// Time between the room clock's ticks: about 33 a second. An input waits
/// for the next tick, so this is the floor of a class's latency (15 ms on
/// average, 30 at most); shorter ticks would cost every client more
/// messages for little.
const TICK: Duration = Duration::from_millis(30);

/// Steps a tick: at the thesis' `dt` of 0.01 s, 3 steps each 30 ms is
/// real time.
const STEPS_PER_TICK: u64 = 3;

/// Seconds between a room's snapshots ([`Room::rebase`]): each replaces
/// what the room remembers of its inputs, and on disk the log of ticks
/// before it, so a room's memory and the log a restart replays are at most
/// this long whatever the class's length, and making one (a share link,
/// kilobytes for a class's world) costs the clock little.
const SNAPSHOT_EVERY_S: u32 = 10;

/// Time a new connection has to say which room it is for.
const FIRST_MESSAGE: Duration = Duration::from_secs(10);

/// Time between the server's WebSocket pings, which time each client's
/// round trip for the teacher.
const PING_EVERY: Duration = Duration::from_secs(2);

/// What a connection task is told to send.
#[derive(Debug)]
enum Out {
    /// A message, already written as JSON (one text for every client).
    Text(Arc<str>),
    /// The connection is closed by the room: why, and whether the client
    /// should come back by itself.
    Close(String, bool),
}

/// What a room task is asked.
enum Command {
    /// A client joins.
    Join {
        role: Role,
        token: Option<String>,
        name: Option<String>,
        out: mpsc::Sender<Out>,
        /// Refused: why, and whether it was a guess (a wrong token).
        reply: oneshot::Sender<Result<Joined, (String, bool)>>,
    },
    /// A joined client's message.
    Message { client: u64, up: Up },
    /// A client's round trip, measured.
    Latency { client: u64, ms: f64 },
    /// A client went away.
    Gone { client: u64 },
}

/// Who a client joined as.
#[derive(Clone, Copy, Debug)]
struct Joined {
    client: u64,
    role: Role,
}

/// A room task's address.
#[derive(Clone)]
struct RoomHandle {
    commands: mpsc::Sender<Command>,
}

/// Joins counted for one address, in the current minute.
#[derive(Clone, Copy)]
struct Joins {
    since: Instant,
    count: u32,
}

/// The class server: its rooms, bounds and folder, and the page's files.
pub struct Class {
    files: StaticFiles,
    bounds: Bounds,
    dir: Option<PathBuf>,
    rooms: Mutex<HashMap<String, RoomHandle>>,
    joins: Mutex<HashMap<IpAddr, Joins>>,
    sockets: Arc<tokio::sync::Semaphore>,
}

/// Why a message was refused before any room saw it.
fn bye(why: impl Into<String>) -> Message {
    farewell_message(why.into(), false)
}

/// The goodbye that says why, and whether to come back.
fn farewell_message(why: String, retry: bool) -> Message {
    let down = Down::Bye { why, retry };
    Message::text(serde_json::to_string(&down).unwrap_or_default())
}

fn json(down: &Down) -> Arc<str> {
    serde_json::to_string(down).unwrap_or_default().into()
}

impl Class {
    /// A class server over `files`, keeping its rooms in `dir` (and
    /// bringing back those already there) or, without one, in memory only.
    ///
    /// # Errors
    /// The rooms of `dir` that could not be brought back, in words (the
    /// others are).
    #[must_use]
    pub fn new(
        files: StaticFiles,
        bounds: Bounds,
        dir: Option<PathBuf>,
    ) -> (Arc<Self>, Vec<String>) {
        let class = Arc::new(Self {
            files,
            bounds,
            dir,
            rooms: Mutex::new(HashMap::new()),
            joins: Mutex::new(HashMap::new()),
            sockets: Arc::new(tokio::sync::Semaphore::new(bounds.max_sockets.max(1))),
        });
        let mut problems = Vec::new();
        if let Some(dir) = &class.dir {
            let (saved, errors) = store::load_all(dir);
            problems.extend(errors);
            for (saved, files) in saved {
                match Room::restore(&saved) {
                    Ok(room) => class.open(room, Some(files)),
                    Err(e) => problems.push(format!("room {}: {e}", saved.meta.code)),
                }
            }
        }
        (class, problems)
    }

    /// Rooms open now.
    #[must_use]
    pub fn rooms(&self) -> usize {
        self.rooms.lock().map_or(0, |r| r.len())
    }

    /// Starts `room`'s task and lists it.
    fn open(self: &Arc<Self>, room: Room, files: Option<RoomFiles>) {
        let (commands, rx) = mpsc::channel(1024);
        let code = room.code().to_owned();
        if let Ok(mut rooms) = self.rooms.lock() {
            rooms.insert(code, RoomHandle { commands });
        }
        // A room that ends (closed by its teacher, or expired) leaves the list.
        let class = Arc::downgrade(self);
        let ended = move |code: &str| {
            if let Some(class) = class.upgrade() {
                if let Ok(mut rooms) = class.rooms.lock() {
                    rooms.remove(code);
                }
            }
        };
        tokio::spawn(run_room(room, files, rx, self.bounds, ended));
    }

    /// Whether `address` may try to join: it has failed fewer than
    /// [`Bounds::joins_per_minute`] joins this minute (a wrong code, a
    /// wrong token). Joins that succeed are not counted: a class behind
    /// one address (a school's network, a load test) joins freely.
    fn may_join(&self, address: IpAddr) -> bool {
        let Ok(joins) = self.joins.lock() else {
            return false;
        };
        let now = Instant::now();
        joins.get(&address).is_none_or(|j| {
            now.duration_since(j.since) >= Duration::from_secs(60)
                || j.count < self.bounds.joins_per_minute
        })
    }

    /// Counts a failed join of `address`.
    fn failed_join(&self, address: IpAddr) {
        let Ok(mut joins) = self.joins.lock() else {
            return;
        };
        let now = Instant::now();
        // Forget addresses quiet for a minute, so the map stays small.
        if joins.len() > 4096 {
            joins.retain(|_, j| now.duration_since(j.since) < Duration::from_secs(60));
        }
        let j = joins.entry(address).or_insert(Joins {
            since: now,
            count: 0,
        });
        if now.duration_since(j.since) >= Duration::from_secs(60) {
            *j = Joins {
                since: now,
                count: 0,
            };
        }
        j.count += 1;
    }

    /// A new room on `link`'s scenario: its code and its teacher token.
    fn create(self: &Arc<Self>, link: &str) -> Result<(String, String), String> {
        if self.rooms() >= self.bounds.max_rooms {
            return Err(format!(
                "this server holds {} rooms, its most: close one first",
                self.bounds.max_rooms
            ));
        }
        let start = formica_core::share::decode(link).map_err(|e| e.to_string())?;
        let teacher = tokens::token().map_err(|e| e.to_string())?;
        let code = loop {
            let code = tokens::room_code().map_err(|e| e.to_string())?;
            if self.rooms.lock().map_or(true, |r| !r.contains_key(&code)) {
                break code;
            }
        };
        let room = Room::new(code.clone(), teacher.clone(), start, STEPS_PER_TICK)
            .map_err(|Refused(why)| why)?;
        let files = match &self.dir {
            Some(dir) => Some(
                RoomFiles::create(dir, &room.meta(), &room.start_link())
                    .map_err(|e| format!("cannot save the room: {e}"))?,
            ),
            None => None,
        };
        self.open(room, files);
        Ok((code, teacher))
    }

    /// The room `code` names, typed as a person may type it.
    fn room(&self, code: &str) -> Option<RoomHandle> {
        let code = tokens::normalise_code(code)?;
        self.rooms.lock().ok()?.get(&code).cloned()
    }

    /// The WebSocket's handshake answer, and its connection's task.
    fn upgrade(
        self: &Arc<Self>,
        mut request: Request<Incoming>,
        address: IpAddr,
    ) -> Response<Body> {
        let key = request
            .headers()
            .get(header::SEC_WEBSOCKET_KEY)
            .map(|k| tokio_tungstenite::tungstenite::handshake::derive_accept_key(k.as_bytes()));
        let is_upgrade = request
            .headers()
            .get(header::UPGRADE)
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.eq_ignore_ascii_case("websocket"));
        let Some(accept) = key.filter(|_| is_upgrade) else {
            return plain(StatusCode::BAD_REQUEST, "a WebSocket is asked for here\n");
        };
        // Held by the socket's task for as long as the socket is open.
        let Ok(permit) = Arc::clone(&self.sockets).try_acquire_owned() else {
            return plain(
                StatusCode::SERVICE_UNAVAILABLE,
                "too many class connections\n",
            );
        };
        let upgrade = hyper::upgrade::on(&mut request);
        let class = Arc::clone(self);
        tokio::spawn(async move {
            let _permit = permit;
            let Ok(upgraded) = upgrade.await else { return };
            let config = WebSocketConfig::default()
                .max_message_size(Some(class.bounds.max_teacher_bytes))
                .max_frame_size(Some(class.bounds.max_teacher_bytes));
            let ws = WebSocketStream::from_raw_socket(
                TokioIo::new(upgraded),
                WsRole::Server,
                Some(config),
            )
            .await;
            class.connection(ws, address).await;
        });
        let mut response = Response::new(Body::empty());
        *response.status_mut() = StatusCode::SWITCHING_PROTOCOLS;
        let headers = response.headers_mut();
        headers.insert(header::UPGRADE, HeaderValue::from_static("websocket"));
        headers.insert(header::CONNECTION, HeaderValue::from_static("Upgrade"));
        if let Ok(v) = HeaderValue::from_str(&accept) {
            headers.insert(header::SEC_WEBSOCKET_ACCEPT, v);
        }
        response
    }

    /// A connection's first message: `None` when the client left or said
    /// nothing in time, the reason when it is no message.
    async fn first_message<S>(&self, ws: &mut WebSocketStream<S>) -> Result<Option<Up>, String>
    where
        S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
    {
        let first = match tokio::time::timeout(FIRST_MESSAGE, ws.next()).await {
            Ok(Some(Ok(Message::Text(text)))) => text,
            Ok(Some(Ok(_))) => return Err("the first message must be a create or a join".into()),
            _ => return Ok(None),
        };
        if first.len() > self.bounds.max_teacher_bytes {
            return Err("message too large".into());
        }
        serde_json::from_str(&first)
            .map(Some)
            .map_err(|e| format!("not a message: {e}"))
    }

    /// One client, from its first message to its last.
    async fn connection<S>(self: Arc<Self>, mut ws: WebSocketStream<S>, address: IpAddr)
    where
        S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
    {
        let up = match self.first_message(&mut ws).await {
            Ok(Some(up)) => up,
            Ok(None) => return,
            Err(why) => {
                let _ = ws.send(bye(why)).await;
                farewell(ws).await;
                return;
            }
        };
        if !self.may_join(address) {
            let _ = ws
                .send(bye(
                    "too many failed joins from this address: wait a minute",
                ))
                .await;
            farewell(ws).await;
            return;
        }
        let (room_code, role, token, name) = match up {
            Up::Create { link } => match self.create(&link) {
                Ok((code, teacher)) => (code, Role::Teacher, Some(teacher), None),
                Err(why) => {
                    let _ = ws.send(bye(why)).await;
                    farewell(ws).await;
                    return;
                }
            },
            Up::Join {
                room,
                role,
                token,
                name,
            } => (room, role, token, name),
            _ => {
                let _ = ws
                    .send(bye("the first message must be a create or a join"))
                    .await;
                farewell(ws).await;
                return;
            }
        };
        let Some(room) = self.room(&room_code) else {
            self.failed_join(address);
            let _ = ws
                .send(bye(format!("no room {room_code} on this server")))
                .await;
            farewell(ws).await;
            return;
        };
        let (out, mut outgoing) = mpsc::channel(self.bounds.send_queue);
        let (reply, joined) = oneshot::channel();
        let join = Command::Join {
            role,
            token,
            name,
            out,
            reply,
        };
        if room.commands.send(join).await.is_err() {
            return;
        }
        let joined = match joined.await {
            Ok(Ok(joined)) => joined,
            Ok(Err((why, guess))) => {
                if guess {
                    self.failed_join(address);
                }
                let _ = ws.send(bye(why)).await;
                farewell(ws).await;
                return;
            }
            Err(_) => return,
        };
        let why = self.follow(&mut ws, &room, joined, &mut outgoing).await;
        let _ = room
            .commands
            .send(Command::Gone {
                client: joined.client,
            })
            .await;
        if let Some((why, retry)) = why {
            let _ = ws.send(farewell_message(why, retry)).await;
        }
        farewell(ws).await;
    }

    /// A joined client's frames both ways, until one side ends it: the
    /// reason to give the client, if it is the server that ends it, and
    /// whether the client should come back by itself.
    async fn follow<S>(
        &self,
        ws: &mut WebSocketStream<S>,
        room: &RoomHandle,
        joined: Joined,
        outgoing: &mut mpsc::Receiver<Out>,
    ) -> Option<(String, bool)>
    where
        S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
    {
        let limit = if joined.role == Role::Teacher {
            self.bounds.max_teacher_bytes
        } else {
            self.bounds.max_student_bytes
        };
        let mut bucket = Bucket::new(self.bounds.messages_per_second, self.bounds.message_burst);
        let mut pings = tokio::time::interval(PING_EVERY);
        let mut pinged: Option<Instant> = None;
        let mut heard = Instant::now();
        loop {
            let idle = tokio::time::sleep_until((heard + self.bounds.idle).into());
            tokio::select! {
                frame = ws.next() => {
                    heard = Instant::now();
                    let text = match frame {
                        Some(Ok(Message::Text(text))) => text,
                        Some(Ok(Message::Pong(_))) => {
                            if let Some(at) = pinged.take() {
                                let ms = at.elapsed().as_secs_f64() * 1000.0;
                                let _ = room.commands.try_send(Command::Latency { client: joined.client, ms });
                            }
                            continue;
                        }
                        Some(Ok(Message::Ping(_) | Message::Frame(_))) => continue,
                        Some(Ok(Message::Binary(_))) => return Some(("text frames only".into(), false)),
                        Some(Err(tokio_tungstenite::tungstenite::Error::Capacity(_))) => {
                            return Some(("message too large".into(), false));
                        }
                        Some(Ok(Message::Close(_)) | Err(_)) | None => return None,
                    };
                    if text.len() > limit {
                        return Some((format!("message too large: {} bytes, at most {limit}", text.len()), false));
                    }
                    if !bucket.take() {
                        return Some(("too many messages: slow down".into(), false));
                    }
                    let up: Up = match serde_json::from_str(&text) {
                        Ok(up) => up,
                        Err(e) => return Some((format!("not a message: {e}"), false)),
                    };
                    if let Up::Ping { id } = up {
                        let pong = serde_json::to_string(&Down::Pong { id }).unwrap_or_default();
                        if ws.send(Message::text(pong)).await.is_err() {
                            return None;
                        }
                        continue;
                    }
                    // The room's queue full means the room is behind: this
                    // client's input is the one that waits, never the room.
                    if room.commands.send(Command::Message { client: joined.client, up }).await.is_err() {
                        return Some(("the room closed".into(), false));
                    }
                }
                out = outgoing.recv() => match out {
                    Some(Out::Text(text)) => {
                        if ws.send(Message::text(text.as_ref())).await.is_err() {
                            return None;
                        }
                    }
                    Some(Out::Close(why, retry)) => return Some((why, retry)),
                    // Not the client's fault: it comes back, with its seat.
                    None => return Some(("the connection could not keep up with the room".into(), true)),
                },
                _ = pings.tick() => {
                    pinged = Some(Instant::now());
                    if ws.send(Message::Ping(Vec::new().into())).await.is_err() {
                        return None;
                    }
                }
                () = idle => return Some(("nothing heard for too long".into(), true)),
            }
        }
    }

    /// The QR code of room `code`'s join address on `host`, as SVG.
    fn qr(&self, code: &str, host: &str) -> Response<Body> {
        let Some(code) = tokens::normalise_code(code).filter(|c| self.room(c).is_some()) else {
            return plain(StatusCode::NOT_FOUND, "no such room\n");
        };
        // The Host header is the client's: only a host[:port] goes in the code.
        let host_ok = !host.is_empty()
            && host.len() <= 255
            && host
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b".-:[]".contains(&b));
        let host = if host_ok { host } else { "localhost" };
        let url = format!("http://{host}/?class={code}");
        let Ok(qr) = qrcode::QrCode::new(url.as_bytes()) else {
            return plain(StatusCode::INTERNAL_SERVER_ERROR, "cannot draw the code\n");
        };
        let svg = qr
            .render::<qrcode::render::svg::Color<'_>>()
            .min_dimensions(240, 240)
            .build();
        let mut response = Response::new(Body::bytes(svg));
        crate::serve::secure(response.headers_mut());
        response.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("image/svg+xml"),
        );
        response
            .headers_mut()
            .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
        response
    }
}

/// Closes `ws` as the protocol asks — a close frame, then the client's
/// answer read — so the last message reaches it: a socket dropped with the
/// client's bytes unread is reset, and a reset throws away what the client
/// had not read yet. A client that does not answer in a second is dropped.
async fn farewell<S>(mut ws: WebSocketStream<S>)
where
    S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
{
    let _ = ws.close(None).await;
    let _ = tokio::time::timeout(Duration::from_secs(1), async {
        while let Some(Ok(_)) = ws.next().await {}
    })
    .await;
}

/// A short answer in words, with the security headers every answer of the
/// server carries.
fn plain(status: StatusCode, text: &'static str) -> Response<Body> {
    let mut response = Response::new(Body::bytes(text));
    *response.status_mut() = status;
    crate::serve::secure(response.headers_mut());
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; charset=utf-8"),
    );
    response
}

impl Handler for Arc<Class> {
    async fn handle(&self, request: Request<Incoming>) -> Response<Body> {
        let path = request.uri().path().to_owned();
        if path == SOCKET_PATH {
            let address = request
                .extensions()
                .get::<crate::serve::server::Peer>()
                .map_or(IpAddr::from([0, 0, 0, 0]), |p| p.0.ip());
            return self.upgrade(request, address);
        }
        if let Some(code) = path
            .strip_prefix("/class/")
            .and_then(|rest| rest.strip_suffix("/qr.svg"))
        {
            let host = request
                .headers()
                .get(header::HOST)
                .and_then(|h| h.to_str().ok())
                .unwrap_or_default()
                .to_owned();
            return self.qr(code, &host);
        }
        self.files.handle(request).await
    }
}

/// A token bucket: `rate` a second on average, `burst` at once.
struct Bucket {
    rate: f64,
    burst: f64,
    tokens: f64,
    at: Instant,
}

impl Bucket {
    fn new(rate: u32, burst: u32) -> Self {
        Self {
            rate: f64::from(rate),
            burst: f64::from(burst.max(1)),
            tokens: f64::from(burst.max(1)),
            at: Instant::now(),
        }
    }

    /// Whether one more message may pass now.
    fn take(&mut self) -> bool {
        let now = Instant::now();
        let refill = now.duration_since(self.at).as_secs_f64() * self.rate;
        self.tokens = (self.tokens + refill).min(self.burst);
        self.at = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// One client as its room knows it.
struct Client {
    /// Its queue of messages; `None` once it fell behind: dropping the
    /// sender ends its connection, whose task then says it is gone, and
    /// the room lets its seat go as for any client that leaves.
    out: Option<mpsc::Sender<Out>>,
    role: Role,
    seat: Option<u32>,
}

impl Client {
    /// Queues `out`; a client whose queue is full is cut off.
    fn send(&mut self, out: Out) {
        if let Some(queue) = &self.out {
            if queue.try_send(out).is_err() {
                self.out = None;
            }
        }
    }
}

/// A room's task: its clock, its clients, its disk, until its teacher
/// closes it or nobody has been in it for [`Bounds::room_expiry`]; then
/// every client is closed with the reason, its files are removed and
/// `ended` takes it off the server's list. A server that stops keeps it.
async fn run_room(
    room: Room,
    mut files: Option<RoomFiles>,
    commands: mpsc::Receiver<Command>,
    bounds: Bounds,
    ended: impl FnOnce(&str) + Send + 'static,
) {
    let code = room.code().to_owned();
    let mut clients = BTreeMap::new();
    match follow_room(room, &mut files, commands, bounds, &mut clients).await {
        Ending::Gone(why) => {
            ended(&code);
            for c in clients.values_mut() {
                c.send(Out::Close(why.into(), false));
            }
            if let Some(f) = files {
                let _ = f.remove();
            }
        }
        Ending::Stopping => {
            // The room stays on disk for the server's next start; its
            // clients come back to it then.
            for c in clients.values_mut() {
                c.send(Out::Close("the server is stopping".into(), true));
            }
        }
    }
}

/// How a room's task ended.
enum Ending {
    /// The room is gone (its teacher ended it, or it expired), and why.
    Gone(&'static str),
    /// The server is stopping: the room is kept.
    Stopping,
}

/// A room's clock, clients and disk, until it ends: why it ended.
async fn follow_room(
    mut room: Room,
    files: &mut Option<RoomFiles>,
    mut commands: mpsc::Receiver<Command>,
    bounds: Bounds,
    clients: &mut BTreeMap<u64, Client>,
) -> Ending {
    let mut next_client = 0u64;
    let mut empty_since = Instant::now();
    let mut ticks = tokio::time::interval(TICK);
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut seconds = tokio::time::interval(Duration::from_secs(1));
    let mut logged_this_second = false;
    let mut seconds_since_snapshot = 0u32;
    loop {
        tokio::select! {
            _ = ticks.tick() => {
                let Some(down) = room.tick() else { continue };
                if let (Some(f), Down::Tick { upto, inputs }) = (&mut *files, &down) {
                    if !inputs.is_empty() {
                        let _ = f.append(&TickRecord { upto: *upto, inputs: inputs.clone() });
                        logged_this_second = true;
                    }
                }
                broadcast(clients, &json(&down), |_| true);
            }
            _ = seconds.tick() => {
                if !clients.is_empty() {
                    empty_since = Instant::now();
                } else if empty_since.elapsed() >= bounds.room_expiry {
                    return Ending::Gone("nobody has been in this room for a long time: it is closed");
                }
                seconds_since_snapshot += 1;
                let snapshot = (seconds_since_snapshot >= SNAPSHOT_EVERY_S)
                    .then(|| room.rebase())
                    .flatten();
                if snapshot.is_some() {
                    seconds_since_snapshot = 0;
                }
                if let Some(f) = files {
                    if let Some(link) = &snapshot {
                        let _ = f.save_snapshot(link);
                    } else {
                        if !logged_this_second {
                            let _ = f.append(&TickRecord { upto: room.upto(), inputs: Vec::new() });
                        }
                        let _ = f.sync();
                    }
                }
                logged_this_second = false;
                let seats = json(&room.seat_views());
                broadcast(clients, &seats, |c| c.role == Role::Teacher);
            }
            command = commands.recv() => {
                let Some(command) = command else { return Ending::Stopping };
                match command {
                    Command::Join { role, token, name, out, reply } => {
                        if clients.len() >= bounds.max_clients {
                            let full = format!("this room holds {} clients, its most", bounds.max_clients);
                            let _ = reply.send(Err((full, false)));
                            continue;
                        }
                        let joined = join(&mut room, role, token.as_deref(), name);
                        let (role, seat, token) = match joined {
                            Ok(j) => j,
                            Err(refused) => { let _ = reply.send(Err(refused)); continue; }
                        };
                        if role == Role::Student {
                            if let Some(f) = files { let _ = f.save_meta(&room.meta()); }
                        }
                        let client = next_client;
                        next_client += 1;
                        let welcome = json(&room.welcome(role, seat, token));
                        if out.try_send(Out::Text(welcome)).is_err() { continue; }
                        clients.insert(client, Client { out: Some(out), role, seat });
                        let _ = reply.send(Ok(Joined { client, role }));
                    }
                    Command::Message { client, up: Up::Close } if clients.get(&client).is_some_and(|c| c.role == Role::Teacher) => {
                        return Ending::Gone("the teacher ended the class");
                    }
                    Command::Message { client, up } => {
                        message(&mut room, files, clients, client, &up);
                    }
                    Command::Latency { client, ms } => {
                        if let Some(seat) = clients.get(&client).and_then(|c| c.seat) {
                            room.measured(seat, ms);
                        }
                    }
                    Command::Gone { client } => {
                        if let Some(Client { seat: Some(seat), .. }) = clients.remove(&client) {
                            // The seat is left only if no other connection holds it.
                            if !clients.values().any(|c| c.seat == Some(seat)) {
                                room.left(seat);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// What a joining client is admitted as: its role, its seat, the token to
/// give it.
type Admitted = (Role, Option<u32>, Option<String>);

/// A client joining `room` as `role`: the role it gets, its seat and the
/// token to give it, or why not and whether that was a guess (a token given
/// that is wrong). A student who finds every seat taken watches, as a
/// projector does, rather than being turned away.
fn join(
    room: &mut Room,
    role: Role,
    token: Option<&str>,
    name: Option<String>,
) -> Result<Admitted, (String, bool)> {
    match role {
        Role::Teacher => {
            if room.is_teacher(token) {
                // The creator learns the token here; a teacher back knows it.
                Ok((role, None, token.map(str::to_owned)))
            } else {
                Err(("that is not this room's teacher token".into(), true))
            }
        }
        Role::Student if token.is_none() && room.seats().iter().all(|s| s.token.is_some()) => {
            Ok((Role::Observer, None, None))
        }
        Role::Student => room
            .join_student(token, name)
            .map(|(seat, token)| (role, Some(seat), Some(token)))
            .map_err(|Refused(why)| (why, token.is_some())),
        Role::Observer => Ok((role, None, None)),
    }
}

/// Sends `text` to every client `to` picks; a client whose queue is full
/// is closed (it reads too slowly for the room).
fn broadcast(clients: &mut BTreeMap<u64, Client>, text: &Arc<str>, to: impl Fn(&Client) -> bool) {
    for c in clients.values_mut().filter(|c| to(c)) {
        c.send(Out::Text(Arc::clone(text)));
    }
}

fn send(clients: &mut BTreeMap<u64, Client>, client: u64, down: &Down) {
    if let Some(c) = clients.get_mut(&client) {
        c.send(Out::Text(json(down)));
    }
}

/// One joined client's message to its room.
fn message(
    room: &mut Room,
    files: &mut Option<RoomFiles>,
    clients: &mut BTreeMap<u64, Client>,
    client: u64,
    up: &Up,
) {
    let Some(&Client { role, seat, .. }) = clients.get(&client) else {
        return;
    };
    if let Up::Hash { step, hash } = up {
        if room.judge(seat, *step, hash) == Verdict::Differs {
            let resync = Down::Resync {
                link: room.link(),
                upto: room.upto(),
            };
            send(clients, client, &resync);
        }
        return;
    }
    let done = match (role, seat) {
        (Role::Teacher, _) => teach(room, files, clients, up),
        (Role::Student, Some(seat)) => room.from_student(seat, up),
        _ => Err(Refused("a projector's view drives nothing".into())),
    };
    if let Err(Refused(why)) = done {
        send(clients, client, &Down::Refused { why });
    }
}

/// The teacher's message: what the room does with it.
fn teach(
    room: &mut Room,
    files: &mut Option<RoomFiles>,
    clients: &mut BTreeMap<u64, Client>,
    up: &Up,
) -> Result<(), Refused> {
    match up {
        Up::Reset => {
            room.reset()?;
            if let Some(f) = files {
                let _ = f.restart();
            }
            let resync = json(&Down::Resync {
                link: room.link(),
                upto: room.upto(),
            });
            broadcast(clients, &resync, |_| true);
            Ok(())
        }
        Up::Kick { seat } => {
            for c in clients.values_mut().filter(|c| c.seat == Some(*seat)) {
                c.send(Out::Close(
                    "the teacher took you out of the room".into(),
                    false,
                ));
            }
            room.free(*seat);
            if let Some(f) = files {
                let _ = f.save_meta(&room.meta());
            }
            Ok(())
        }
        Up::Pause { paused } => {
            room.from_teacher(up)?;
            if let Some(f) = files {
                let _ = f.save_meta(&room.meta());
            }
            broadcast(clients, &json(&Down::Paused { paused: *paused }), |_| true);
            Ok(())
        }
        Up::Free { .. } => {
            room.from_teacher(up)?;
            if let Some(f) = files {
                let _ = f.save_meta(&room.meta());
            }
            Ok(())
        }
        _ => room.from_teacher(up),
    }
}
