//! The server itself, apart from what it serves: accepting connections up to
//! the limit, running HTTP/1.1 on each with hyper under the timeouts, and
//! stopping cleanly. What to answer is a [`Handler`]'s business — the static
//! files today; a later server (the class's WebSocket) plugs in its own.

use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use hyper::body::Incoming;
use hyper::server::conn::http1;
use hyper::service::service_fn;
use hyper::{Request, Response};
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio_util::sync::CancellationToken;

use super::body::Body;
use super::config::Limits;
use super::watch::{Activity, Watched};

/// What a server answers.
pub trait Handler: Send + Sync + 'static {
    /// The answer to one request.
    fn handle(&self, request: Request<Incoming>) -> impl Future<Output = Response<Body>> + Send;
}

/// A listening socket and the limits its connections keep to.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    limits: Limits,
    permits: Arc<Semaphore>,
    /// The permits in all: `limits.max_connections`, as the semaphore counts.
    max: usize,
    connections: Connections,
}

/// The count of a server's open connections (tests and a later status page
/// read it).
#[derive(Clone, Debug, Default)]
pub struct Connections(Arc<AtomicUsize>);

impl Connections {
    /// Connections open now.
    #[must_use]
    pub fn open(&self) -> usize {
        self.0.load(Ordering::SeqCst)
    }

    /// Counts one more connection until the guard is dropped.
    fn opened(&self) -> Open {
        self.0.fetch_add(1, Ordering::SeqCst);
        Open(Arc::clone(&self.0))
    }
}

/// One open connection, counted in [`Connections`] while it lives.
struct Open(Arc<AtomicUsize>);

impl Drop for Open {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The address a request came from, in its extensions.
#[derive(Clone, Copy, Debug)]
pub struct Peer(pub SocketAddr);

/// After an accept error that is not one connection's (out of file
/// descriptors, say), wait this long before accepting again rather than spin.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);

impl Server {
    /// Listens on `address` (`host:port`; port 0 picks a free one).
    ///
    /// # Errors
    /// When the address does not resolve or cannot be bound.
    pub async fn bind(address: &str, limits: Limits) -> io::Result<Self> {
        let listener = TcpListener::bind(address).await?;
        let max = usize::try_from(limits.max_connections.max(1))
            .unwrap_or(Semaphore::MAX_PERMITS)
            .min(Semaphore::MAX_PERMITS);
        Ok(Self {
            listener,
            limits,
            permits: Arc::new(Semaphore::new(max)),
            max,
            connections: Connections::default(),
        })
    }

    /// The address listened on.
    ///
    /// # Errors
    /// When the system cannot say.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// A count of the open connections.
    #[must_use]
    pub fn connections(&self) -> Connections {
        self.connections.clone()
    }

    /// Serves with `handler` until `shutdown` completes; then stops
    /// accepting, lets answers under way finish (for
    /// `Limits::shutdown_grace` at most) and returns.
    pub async fn run<H: Handler>(self, handler: Arc<H>, shutdown: impl Future<Output = ()>) {
        let Self {
            listener,
            limits,
            permits,
            max,
            connections,
        } = self;
        let max = u32::try_from(max).unwrap_or(u32::MAX);
        let stop = CancellationToken::new();
        tokio::pin!(shutdown);
        loop {
            // A permit first: at the limit, connections wait in the system's
            // queue instead of being accepted and left unserved.
            let permit = tokio::select! {
                biased;
                () = &mut shutdown => break,
                permit = Arc::clone(&permits).acquire_owned() => match permit {
                    Ok(permit) => permit,
                    Err(_) => break,
                },
            };
            let stream = tokio::select! {
                biased;
                () = &mut shutdown => break,
                accepted = listener.accept() => match accepted {
                    Ok(accepted) => accepted,
                    Err(e) => {
                        if !one_connections(&e) {
                            tokio::time::sleep(ACCEPT_BACKOFF).await;
                        }
                        continue;
                    }
                },
            };
            tokio::spawn(connection(
                stream,
                Arc::clone(&handler),
                limits,
                stop.child_token(),
                (permit, connections.opened()),
            ));
        }
        drop(listener);
        stop.cancel();
        // Every connection holds a permit until it ends: all of them back
        // means every connection has closed.
        let _ = tokio::time::timeout(limits.shutdown_grace, permits.acquire_many(max)).await;
    }
}

/// Whether an accept error concerns one connection only (it went away
/// before it was accepted), so the next accept can follow at once.
fn one_connections(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::ConnectionAborted
            | io::ErrorKind::ConnectionReset
            | io::ErrorKind::ConnectionRefused
            | io::ErrorKind::Interrupted
    )
}

/// One connection: HTTP/1.1 by hyper, its head under `header_timeout`, the
/// whole under `stall_timeout`, ended gracefully when `stop` fires. Its
/// permit and its place in the count are held for as long as it lives.
async fn connection<H: Handler>(
    stream: (TcpStream, SocketAddr),
    handler: Arc<H>,
    limits: Limits,
    stop: CancellationToken,
    _held: (OwnedSemaphorePermit, Open),
) {
    let (stream, peer) = stream;
    // Small answers (a 304, an error) go out at once, not after Nagle's wait.
    let _ = stream.set_nodelay(true);
    let activity = Activity::new();
    let io = TokioIo::new(Watched::new(stream, Arc::clone(&activity)));
    let service = service_fn(move |mut request: Request<Incoming>| {
        let handler = Arc::clone(&handler);
        request.extensions_mut().insert(Peer(peer));
        async move { Ok::<_, Infallible>(handler.handle(request).await) }
    });
    let conn = http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout)
        .max_buf_size(limits.max_head_bytes.max(8 * 1024))
        .serve_connection(io, service)
        // A WebSocket (the class's) takes the connection over from HTTP.
        .with_upgrades();
    tokio::pin!(conn);
    let mut stopping = false;
    loop {
        let quiet_until = activity.last() + limits.stall_timeout;
        tokio::select! {
            // Closed by either side, a timeout, or an error: done either way.
            _ = conn.as_mut() => return,
            () = tokio::time::sleep_until(quiet_until) => {
                if activity.last() + limits.stall_timeout <= tokio::time::Instant::now() {
                    return;
                }
            }
            () = stop.cancelled(), if !stopping => {
                conn.as_mut().graceful_shutdown();
                stopping = true;
            }
        }
    }
}
