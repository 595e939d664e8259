//! The accept loop: HTTP/1.1 connections served by hyper with a cap on open connections, a
//! header-read timeout and an idle keep-alive timeout, and graceful shutdown. `axum::serve` has none
//! of these limits, so a client could hold every file descriptor with idle sockets.
//!
//! Timeouts are kept per connection by watching its phase rather than by hyper's
//! `header_read_timeout`: hyper starts that timer whenever it waits for the next request head, so it
//! would also close every idle keep-alive connection after the (short) header timeout and the idle
//! timeout could never be longer. Here:
//! - **head**: from the connection's opening, or from the first byte of a later request, until its
//!   header section is complete: at most `header_read_timeout`, then the connection is dropped;
//! - **busy**: a request is being handled or its response is being sent, to the body's last
//!   byte: no connection timeout (the request timeout applies). A live stream's connection is
//!   busy for as long as the stream is open;
//! - **idle**: from the end of a response (its body sent whole, or the last byte written) until
//!   the next request's first byte: after `idle_timeout` the connection is shut down gracefully
//!   (hyper closes it at once when no response is pending), and dropped if it has still not
//!   closed one timeout later.
//!
//! In any phase, a connection with bytes sent but not acknowledged, whose client acknowledges
//! nothing more for `write_timeout`, is dropped: the client stopped reading (a live stream on a
//! sleeping tablet: once its receive window is full the acknowledgements stop) or is gone.
//! Dropping it ends its response body and frees what the body held (a `--max-streams` slot).
//! Waiting for a blocked write would not do: the kernel's send buffer grows to megabytes first,
//! an hour of a ward's events. The unacknowledged count is the socket's `SIOCOUTQ` (Linux; elsewhere
//! only a write blocked for `write_timeout` counts).
//!
//! **Fairness.** No client can hold the server: a connection's first request must arrive within
//! `first_request_timeout` of its opening (silent sockets go quickly), one peer address may hold
//! at most `max_connections_per_client` connections, and so may one API key once the key layer
//! has seen it ([`ConnTicket::claim_key`]). When the server is full (`max_connections`), a new
//! connection is served by closing an idle one: a keep-alive connection between requests, or one
//! that has sent nothing yet, taken from the peer holding the most connections, the longest idle
//! first. Busy connections (a response in flight, a live stream among them) and those mid-request
//! are never closed for another. A peer (or key) at
//! its share closes its own idle connections first the same way. Only when nothing is idle is a new
//! connection answered with a 503 problem document (`Connection: close`) and closed: the client
//! learns why at once instead of waiting in the listen backlog, and the refusal is counted.
//!
//! **The reserve.** Besides the connections, [`FD_RESERVE`] descriptors stay free (the database
//! and its journal, logs, refused sockets being answered), and `max_connections` is lowered to fit
//! `ulimit -n` less the reserve. Should `accept` still fail with `EMFILE`, one descriptor held in
//! reserve (an open `/dev/null`) is let go to accept the waiting client, answer it the 503 and
//! close it, then taken again: a client is told, not reset.
//!
//! hyper answers a request head it cannot parse (a target of 64 KiB or more, more header fields
//! than its table) with an empty 400/414/431 of its own; [`Watched`] writes a problem document in
//! its place, as every other refusal is one.

use std::collections::HashMap;
use std::future::Future;
use std::net::IpAddr;
use std::pin::{Pin, pin};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::Router;
use axum::body::Body;
use hyper::body::Incoming;
use hyper_util::rt::TokioIo;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{Notify, Semaphore, watch};
use tokio::time::Instant;
use tower::ServiceExt;

use super::head::MAX_HEADER_FIELDS;
use super::metrics::{ConnEvent, Metrics};

/// Connection limits (the `serve` flags `--max-connections`, `--max-connections-per-client`,
/// `--first-request-timeout`, `--header-read-timeout`, `--idle-timeout`, `--write-timeout`).
#[derive(Clone, Debug)]
pub struct ConnLimits {
    /// Most connections open at once; beyond it an idle one is closed for a new one, or the new one
    /// is answered 503 and closed.
    pub max_connections: usize,
    /// Most connections one peer address, or one API key, may hold.
    pub max_connections_per_client: usize,
    /// Longest time from a connection's opening until its first request's header section is
    /// complete (at most `header_read_timeout`).
    pub first_request_timeout: Duration,
    /// Longest time from a connection's opening, or a later request's first byte, until its header
    /// section is complete.
    pub header_read_timeout: Duration,
    /// Longest time a keep-alive connection may wait between requests.
    pub idle_timeout: Duration,
    /// Longest time a client may acknowledge nothing of what was sent to it.
    pub write_timeout: Duration,
}

impl Default for ConnLimits {
    fn default() -> Self {
        Self {
            max_connections: 1024,
            max_connections_per_client: 256,
            first_request_timeout: Duration::from_secs(5),
            header_read_timeout: Duration::from_secs(10),
            idle_timeout: Duration::from_secs(60),
            write_timeout: Duration::from_secs(30),
        }
    }
}

/// File descriptors kept free beyond the connections: the database and its journal, logs, and the
/// sockets accepted only to be refused.
pub const FD_RESERVE: usize = 128;

/// hyper's read buffer: four times the documented header limit (16 KiB), so a header section that
/// is too large reaches [`super::head`] and is answered with a problem document; only one beyond
/// this gets hyper's own empty 431.
const READ_BUFFER: usize = 64 * 1024;

/// Pause after a failed `accept` (e.g. `EMFILE`), so the loop does not spin while descriptors are
/// exhausted.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(100);

/// Connection tasks at most (far above any `max_connections`; a bound the drain can wait for).
const TASK_PERMITS: usize = (u32::MAX >> 1) as usize;

/// Refused connections being answered at once; beyond it they are closed without an answer.
const REFUSING: usize = 32;

/// How long a refused connection may take to send its request before it is closed (reading it
/// first lets the 503 arrive instead of a reset).
const REFUSAL_LINGER: Duration = Duration::from_millis(200);

impl ConnLimits {
    /// The limits with `max_connections` lowered to what the process's open-file limit allows
    /// (`RLIMIT_NOFILE` minus a reserve), so refusals, not `EMFILE`, happen first.
    pub fn fitted_to_fd_limit(mut self) -> Self {
        if let Some(nofile) = open_file_limit() {
            let fit = nofile.saturating_sub(FD_RESERVE).max(1);
            if self.max_connections > fit {
                tracing::warn!(
                    max_connections = self.max_connections,
                    open_file_limit = nofile,
                    lowered_to = fit,
                    "--max-connections exceeds the open-file limit (ulimit -n) less {FD_RESERVE} \
                     reserved descriptors; lowered"
                );
                self.max_connections = fit;
            }
        }
        self
    }
}

/// The soft `RLIMIT_NOFILE` on Linux (read from /proc, so no unsafe FFI); `None` elsewhere.
fn open_file_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// At most one warning per kind in this interval; the others are counted and reported with the next.
const WARN_EVERY: Duration = Duration::from_secs(10);

/// A warn-level log line that is written at most once per [`WARN_EVERY`], with the number of
/// events it stood for since the last one.
pub(crate) struct RateLimited {
    last: Mutex<Option<Instant>>,
    suppressed: AtomicU64,
}

impl RateLimited {
    pub(crate) const fn new() -> Self {
        Self {
            last: Mutex::new(None),
            suppressed: AtomicU64::new(0),
        }
    }

    pub(crate) fn warn(&self, message: &str, detail: &dyn std::fmt::Display) {
        let now = Instant::now();
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_some_and(|t| now.duration_since(t) < WARN_EVERY) {
            self.suppressed.fetch_add(1, Ordering::Relaxed);
            return;
        }
        *last = Some(now);
        let suppressed = self.suppressed.swap(0, Ordering::Relaxed);
        tracing::warn!(%detail, suppressed, "{message}");
    }
}

static WARN_REFUSED: RateLimited = RateLimited::new();
static WARN_ACCEPT: RateLimited = RateLimited::new();
static WARN_HEADER_TIMEOUT: RateLimited = RateLimited::new();
static WARN_WRITE_TIMEOUT: RateLimited = RateLimited::new();

/// Accepts connections until `shutdown` resolves, then stops accepting, asks every open connection
/// to finish its in-flight request and close (`graceful_shutdown`), and returns once all have.
pub async fn run(
    listener: TcpListener,
    router: Router,
    limits: ConnLimits,
    metrics: Arc<Metrics>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let max = limits.max_connections.clamp(1, Semaphore::MAX_PERMITS);
    let registry = Arc::new(Registry::new(max, limits.max_connections_per_client.max(1)));
    // One permit per connection task (evicted ones may still be ending), so the drain can wait
    // for all of them.
    let open = Arc::new(Semaphore::new(TASK_PERMITS));
    let refusing = Arc::new(Semaphore::new(REFUSING));
    let mut reserve = Reserve::take();
    let (stop_tx, stop_rx) = watch::channel(false);
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .max_buf_size(READ_BUFFER)
        // Above the documented field limit, so that refusal is a problem document too.
        .max_headers(2 * MAX_HEADER_FIELDS);
    let limits = Arc::new(limits);
    let mut shutdown = pin!(shutdown);
    loop {
        let (stream, peer) = tokio::select! {
            () = &mut shutdown => break,
            accepted = listener.accept() => match accepted {
                Ok(accepted) => accepted,
                Err(e) if is_connection_error(&e) => continue,
                Err(e) => {
                    metrics.observe_connection(ConnEvent::AcceptFailed);
                    WARN_ACCEPT.warn("cannot accept connections (out of file descriptors?); answering from the reserve", &e);
                    if !reserve.answer_one(&listener, &refusing).await {
                        tokio::time::sleep(ACCEPT_BACKOFF).await;
                    }
                    continue;
                }
            },
        };
        let slot = match registry.admit(peer.ip(), &metrics) {
            Ok(slot) => slot,
            Err(why) => {
                metrics.observe_connection(match why {
                    Refusal::Full => ConnEvent::Refused,
                    Refusal::PerClient => ConnEvent::RefusedPerClient,
                });
                WARN_REFUSED.warn(
                    "connection refused: no idle connection to close for it",
                    &format_args!("{why} ({peer})"),
                );
                answer_refusal(stream, why, &refusing);
                continue;
            }
        };
        let Ok(permit) = open.clone().try_acquire_owned() else {
            continue;
        };
        metrics.observe_connection(ConnEvent::Opened);
        let _ = stream.set_nodelay(true);
        let conn = Connection {
            builder: builder.clone(),
            router: router.clone(),
            limits: limits.clone(),
            metrics: metrics.clone(),
            stop: stop_rx.clone(),
            ticket: ConnTicket {
                registry: registry.clone(),
                slot,
            },
        };
        tokio::spawn(async move {
            let stream = match conn.opens_a_stream(&stream).await.then(streams_runtime) {
                Some(Some(streams)) => match stream.into_std() {
                    Ok(stream) => {
                        streams.spawn(async move {
                            match TcpStream::from_std(stream) {
                                Ok(stream) => conn.serve(stream).await,
                                Err(_) => conn.closed(),
                            }
                            drop(permit);
                        });
                        return;
                    }
                    Err(_) => return conn.closed(),
                },
                _ => stream,
            };
            conn.serve(stream).await;
            drop(permit);
        });
    }
    drop(listener);
    let _ = stop_tx.send(true);
    drain(&open, TASK_PERMITS).await;
    Ok(())
}

/// Bytes of a connection's first request looked at to tell a stream: the request line of the
/// longest stream path (`GET /v1/interactions/<uuid>/stream?after_version=… HTTP/1.1`) fits.
const STREAM_HEAD: usize = 128;

/// Whether `head` starts a request for a live stream: `GET /v1/stream`,
/// `GET /v1/sessions/{id}/stream` or `GET /v1/interactions/{id}/stream`, the path ended (by a
/// query or the version) within `head`.
fn is_stream_request(head: &[u8]) -> bool {
    let Some(target) = head.strip_prefix(b"GET ") else {
        return false;
    };
    let Some(end) = target.iter().position(|&b| b == b' ' || b == b'?') else {
        return false;
    };
    let path = &target[..end];
    if path == b"/v1/stream" {
        return true;
    }
    [&b"/v1/sessions/"[..], b"/v1/interactions/"]
        .iter()
        .any(|room| {
            path.strip_prefix(*room)
                .and_then(|rest| rest.strip_suffix(b"/stream"))
                .is_some_and(|id| !id.is_empty() && !id.contains(&b'/'))
        })
}

/// The runtime live streams are served on: threads of their own at a lower priority (nice +10,
/// as the heavy-work pool), so a change's fan-out to every stream's socket (a task wake-up and a
/// write per stream, after each change) never queues ahead of the writes and reads served on the
/// main runtime. Its connections keep their slots, limits and shutdown; a keep-alive connection
/// that starts with an ordinary request stays where it is. `None` if it cannot be built (then
/// streams are served with the rest).
fn streams_runtime() -> Option<&'static tokio::runtime::Handle> {
    static STREAMS: std::sync::OnceLock<Option<tokio::runtime::Runtime>> =
        std::sync::OnceLock::new();
    STREAMS
        .get_or_init(|| {
            let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
            tokio::runtime::Builder::new_multi_thread()
                .worker_threads(threads)
                .thread_name("mupqbaf-streams")
                .on_thread_start(|| crate::app::work::lower_priority(crate::app::work::HEAVY_NICE))
                .enable_all()
                .build()
                .map_err(|e| tracing::warn!(error = %e, "no runtime for streams; they share the main one"))
                .ok()
        })
        .as_ref()
        .map(tokio::runtime::Runtime::handle)
}

/// Answers a refused connection with the 503 and closes it, in a task of its own; beyond
/// [`REFUSING`] at once, with what can be written without waiting.
fn answer_refusal(stream: TcpStream, why: Refusal, refusing: &Arc<Semaphore>) {
    match refusing.clone().try_acquire_owned() {
        Ok(slot) => {
            tokio::spawn(async move {
                refuse(stream, why).await;
                drop(slot);
            });
        }
        Err(_) => {
            let mut buf = [0u8; 4096];
            let _ = stream.try_read(&mut buf);
            let _ = stream.try_write(refusal(why).as_bytes());
        }
    }
}

/// One descriptor held back (`/dev/null`), let go when `accept` fails for want of descriptors so
/// the waiting client can be told 503 instead of reset.
struct Reserve(Option<std::fs::File>);

impl Reserve {
    fn take() -> Self {
        Reserve(std::fs::File::open("/dev/null").ok())
    }

    /// Frees the reserve, accepts one connection, answers it 503 and takes the reserve again;
    /// false when there was no reserve or nothing to accept.
    async fn answer_one(&mut self, listener: &TcpListener, refusing: &Arc<Semaphore>) -> bool {
        if self.0.take().is_none() {
            *self = Reserve::take();
            return false;
        }
        let accepted = tokio::time::timeout(Duration::from_millis(10), listener.accept()).await;
        let answered = match accepted {
            Ok(Ok((stream, _))) => {
                answer_refusal(stream, Refusal::Full, refusing);
                true
            }
            _ => false,
        };
        *self = Reserve::take();
        answered
    }
}

/// Why a connection was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Refusal {
    /// At `max_connections`, none idle.
    Full,
    /// Its peer address (or API key) holds `max_connections_per_client`, none idle.
    PerClient,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Refusal::Full => "--max-connections reached",
            Refusal::PerClient => "--max-connections-per-client reached",
        })
    }
}

/// One open connection as the registry sees it.
struct Slot {
    id: u64,
    peer: IpAddr,
    activity: Arc<Activity>,
    /// The API key (its name) the connection's requests carry, once the key layer saw one.
    key: Mutex<Option<Arc<str>>>,
}

/// The open connections, by peer and key, for the caps and for choosing what to close.
struct Registry {
    max: usize,
    per_client: usize,
    inner: Mutex<Open>,
}

#[derive(Default)]
struct Open {
    next: u64,
    slots: HashMap<u64, Arc<Slot>>,
    by_peer: HashMap<IpAddr, usize>,
    by_key: HashMap<Arc<str>, usize>,
}

impl Registry {
    fn new(max: usize, per_client: usize) -> Self {
        Registry {
            max,
            per_client: per_client.min(max),
            inner: Mutex::new(Open::default()),
        }
    }

    fn open(&self) -> std::sync::MutexGuard<'_, Open> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Registers a new connection from `peer`, closing an idle one when its peer or the server is
    /// at its cap; refuses it when none is idle.
    fn admit(&self, peer: IpAddr, metrics: &Metrics) -> Result<Arc<Slot>, Refusal> {
        let mut open = self.open();
        if open.by_peer.get(&peer).copied().unwrap_or(0) >= self.per_client {
            if !open.evict(|s| s.peer == peer) {
                // With one peer's share as large as the server, the server is what is full.
                return Err(if open.slots.len() >= self.max {
                    Refusal::Full
                } else {
                    Refusal::PerClient
                });
            }
            metrics.observe_connection(ConnEvent::Evicted);
        } else if open.slots.len() >= self.max {
            if !open.evict(|_| true) {
                return Err(Refusal::Full);
            }
            metrics.observe_connection(ConnEvent::Evicted);
        }
        open.next += 1;
        let slot = Arc::new(Slot {
            id: open.next,
            peer,
            activity: Arc::new(Activity::new()),
            key: Mutex::new(None),
        });
        open.slots.insert(slot.id, slot.clone());
        *open.by_peer.entry(peer).or_default() += 1;
        Ok(slot)
    }

    fn close(&self, slot: &Slot) {
        let mut open = self.open();
        if open.slots.remove(&slot.id).is_none() {
            return;
        }
        decrement(&mut open.by_peer, &slot.peer);
        if let Some(key) = slot.key.lock().unwrap_or_else(|e| e.into_inner()).take() {
            decrement(&mut open.by_key, &key);
        }
    }
}

fn decrement<K: std::hash::Hash + Eq>(counts: &mut HashMap<K, usize>, key: &K) {
    if let Some(n) = counts.get_mut(key) {
        *n -= 1;
        if *n == 0 {
            counts.remove(key);
        }
    }
}

impl Open {
    /// Closes one idle connection among those `eligible`: of the peer holding the most
    /// connections, the longest idle. False when none is idle.
    fn evict(&mut self, eligible: impl Fn(&Slot) -> bool) -> bool {
        let by_peer = &self.by_peer;
        let victim = self
            .slots
            .values()
            .filter(|s| !s.activity.evicted.load(Ordering::Relaxed) && eligible(s))
            .filter_map(|s| s.activity.idle_since().map(|t| (s, t)))
            .max_by_key(|(s, since)| {
                let held = by_peer.get(&s.peer).copied().unwrap_or(0);
                (held, std::cmp::Reverse(*since))
            })
            .map(|(s, _)| s.clone());
        match victim {
            Some(slot) => {
                slot.activity.evict();
                // It no longer counts: its task ends at once, and the new one takes its place.
                self.slots.remove(&slot.id);
                decrement(&mut self.by_peer, &slot.peer);
                if let Some(key) = slot.key.lock().unwrap_or_else(|e| e.into_inner()).take() {
                    decrement(&mut self.by_key, &key);
                }
                true
            }
            None => false,
        }
    }
}

/// A connection's place in the registry; the key layer reaches it through the request's
/// extensions to count the connection under its API key.
#[derive(Clone)]
pub struct ConnTicket {
    registry: Arc<Registry>,
    slot: Arc<Slot>,
}

impl ConnTicket {
    /// Counts this connection under API key `name` (once). When the key holds its share of
    /// connections already, one of them that is idle is closed; if none is, false: the request is
    /// refused (503) and this connection closed.
    pub fn claim_key(&self, name: &str) -> bool {
        let mut open = self.registry.open();
        let mut key = self.slot.key.lock().unwrap_or_else(|e| e.into_inner());
        if key.as_deref() == Some(name) || !open.slots.contains_key(&self.slot.id) {
            return true;
        }
        let name: Arc<str> = name.into();
        if open.by_key.get(&name).copied().unwrap_or(0) >= self.registry.per_client {
            drop(key);
            let me = self.slot.id;
            let evicted = open.evict(|s| {
                s.id != me
                    && s.key.lock().unwrap_or_else(|e| e.into_inner()).as_deref() == Some(&*name)
            });
            if !evicted {
                return false;
            }
            key = self.slot.key.lock().unwrap_or_else(|e| e.into_inner());
        }
        if let Some(old) = key.replace(name.clone()) {
            decrement(&mut open.by_key, &old);
        }
        *open.by_key.entry(name).or_default() += 1;
        true
    }
}

/// The answer to a request whose key holds its share of connections, none idle.
pub fn key_refusal() -> axum::response::Response {
    let mut res = super::error::problem_response(&crate::api::Problem::new(
        503,
        "too-many-connections",
        "Service Unavailable",
        "this API key holds its share of the server's connections \
         (--max-connections-per-client), none idle; retry shortly",
    ));
    let headers = res.headers_mut();
    headers.insert(
        axum::http::header::RETRY_AFTER,
        axum::http::HeaderValue::from_static("1"),
    );
    headers.insert(
        axum::http::header::CONNECTION,
        axum::http::HeaderValue::from_static("close"),
    );
    res
}

/// Waits until every connection has closed (each holds one permit while open). A bounded grace
/// period, when there is one, wraps this wait.
async fn drain(open: &Semaphore, max: usize) {
    let all = u32::try_from(max).unwrap_or(u32::MAX);
    let _ = open.acquire_many(all).await;
}

/// Errors of one connection that a listener sees routinely; nothing to back off from.
fn is_connection_error(e: &std::io::Error) -> bool {
    use std::io::ErrorKind;
    matches!(
        e.kind(),
        ErrorKind::ConnectionRefused | ErrorKind::ConnectionAborted | ErrorKind::ConnectionReset
    )
}

/// The answer to a connection beyond the limit: a 503 problem document, then close.
fn refusal(why: Refusal) -> String {
    let body = match why {
        Refusal::Full => {
            r#"{"type":"https://mupqbaf.org/problems/too-many-connections","title":"Service Unavailable","status":503,"detail":"the server is at its connection limit (--max-connections), every connection busy; retry shortly"}"#
        }
        Refusal::PerClient => {
            r#"{"type":"https://mupqbaf.org/problems/too-many-connections","title":"Service Unavailable","status":503,"detail":"this client holds its share of the server's connections (--max-connections-per-client), every one busy; retry shortly"}"#
        }
    };
    format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\n\
         connection: close\r\nretry-after: 1\r\ncontent-length: {}\r\n\r\n{body}",
        body.len()
    )
}

/// Reads what the client sent (briefly), answers [`refusal`] and closes: closing with unread data
/// would reset the connection and the client might never see the answer.
async fn refuse(mut stream: TcpStream, why: Refusal) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut buf = [0u8; 4096];
    let _ = tokio::time::timeout(REFUSAL_LINGER, stream.read(&mut buf)).await;
    let _ = stream.write_all(refusal(why).as_bytes()).await;
    let _ = stream.shutdown().await;
    // Whatever else arrives before the client closes, within the linger time.
    let _ = tokio::time::timeout(REFUSAL_LINGER, async {
        while matches!(stream.read(&mut buf).await, Ok(n) if n > 0) {}
    })
    .await;
}

/// Where a connection is between requests (see the module documentation).
#[derive(Clone, Copy, Debug)]
enum Phase {
    /// Reading a request head that began at this instant.
    Head(Instant),
    /// This many requests in flight.
    Busy(usize),
    /// Waiting for a request since this instant (the last response byte written).
    Idle(Instant),
}

/// A connection's phase, shared by its I/O, its service and its watcher (all on one task), and
/// read by the registry choosing an idle connection to close.
struct Activity {
    phase: Mutex<Phase>,
    /// Bytes written to the socket so far.
    written: AtomicU64,
    /// Since when a write has been blocked (the socket's send buffer full), if it is.
    blocked: Mutex<Option<Instant>>,
    changed: Notify,
    /// Requests begun on this connection.
    requests: AtomicU64,
    /// Whether the client has sent anything.
    read_any: AtomicBool,
    /// Closed to make room for another connection.
    evicted: AtomicBool,
}

impl Activity {
    fn new() -> Self {
        Activity {
            phase: Mutex::new(Phase::Head(Instant::now())),
            written: AtomicU64::new(0),
            blocked: Mutex::new(None),
            changed: Notify::new(),
            requests: AtomicU64::new(0),
            read_any: AtomicBool::new(false),
            evicted: AtomicBool::new(false),
        }
    }

    /// Since when the connection has been idle, if it may be closed for another: between
    /// requests, or open without having sent a byte.
    fn idle_since(&self) -> Option<Instant> {
        match self.get() {
            Phase::Idle(t) => Some(t),
            Phase::Head(t)
                if self.requests.load(Ordering::Relaxed) == 0
                    && !self.read_any.load(Ordering::Relaxed) =>
            {
                Some(t)
            }
            _ => None,
        }
    }

    /// Asks the connection's task to close it (see [`Registry::admit`]).
    fn evict(&self) {
        self.evicted.store(true, Ordering::Relaxed);
        self.changed.notify_one();
    }

    /// Reading a request head that has not been handed to the router.
    fn in_head(&self) -> bool {
        matches!(self.get(), Phase::Head(_))
    }

    fn set(&self, f: impl FnOnce(Phase) -> Phase) {
        let mut phase = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        let before = std::mem::discriminant(&*phase);
        *phase = f(*phase);
        if std::mem::discriminant(&*phase) != before {
            self.changed.notify_one();
        }
    }

    fn get(&self) -> Phase {
        *self.phase.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Bytes arrived: an idle connection starts reading a request head.
    fn on_read(&self) {
        self.read_any.store(true, Ordering::Relaxed);
        self.set(|p| match p {
            Phase::Idle(_) => Phase::Head(Instant::now()),
            other => other,
        });
    }

    /// A write could not proceed: the socket's send buffer is full.
    fn on_blocked(&self) {
        let mut blocked = self.blocked.lock().unwrap_or_else(|e| e.into_inner());
        if blocked.is_none() {
            *blocked = Some(Instant::now());
        }
    }

    fn blocked_since(&self) -> Option<Instant> {
        *self.blocked.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Bytes were written: an idle connection is still streaming its last response.
    fn on_write(&self, n: usize) {
        self.written.fetch_add(n as u64, Ordering::Relaxed);
        *self.blocked.lock().unwrap_or_else(|e| e.into_inner()) = None;
        self.set(|p| match p {
            Phase::Idle(_) => Phase::Idle(Instant::now()),
            other => other,
        });
    }

    /// A request head was complete and the request is handed to the router.
    fn begin(self: &Arc<Self>) -> InFlight {
        self.requests.fetch_add(1, Ordering::Relaxed);
        self.set(|p| match p {
            Phase::Busy(n) => Phase::Busy(n + 1),
            _ => Phase::Busy(1),
        });
        InFlight(self.clone())
    }
}

/// A request in flight; dropping it (its response sent, or the request abandoned) may make the
/// connection idle.
struct InFlight(Arc<Activity>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.set(|p| match p {
            Phase::Busy(n) if n > 1 => Phase::Busy(n - 1),
            _ => Phase::Idle(Instant::now()),
        });
    }
}

/// The socket, reporting reads and writes to the connection's [`Activity`], and putting a problem
/// document in place of hyper's own empty answer to a head it cannot parse.
struct Watched {
    stream: TcpStream,
    activity: Arc<Activity>,
    /// The problem document being written instead of hyper's answer, how much of it is written,
    /// and the length of hyper's answer (reported written once the document is).
    outbox: Option<(Vec<u8>, usize, usize)>,
}

impl Watched {
    /// Writes the outbox; `Ready(Ok(n))` reports hyper's `n` bytes once all of it is written.
    fn poll_outbox(&mut self, cx: &mut Context<'_>) -> Poll<std::io::Result<usize>> {
        loop {
            let Some((bytes, sent, replaces)) = &mut self.outbox else {
                return Poll::Ready(Ok(0));
            };
            match Pin::new(&mut self.stream).poll_write(cx, &bytes[*sent..]) {
                Poll::Ready(Ok(0)) => {
                    return Poll::Ready(Err(std::io::ErrorKind::WriteZero.into()));
                }
                Poll::Ready(Ok(n)) => {
                    *sent += n;
                    self.activity.on_write(n);
                    if *sent == bytes.len() {
                        let n = *replaces;
                        self.outbox = None;
                        return Poll::Ready(Ok(n));
                    }
                }
                Poll::Ready(Err(e)) => return Poll::Ready(Err(e)),
                Poll::Pending => {
                    self.activity.on_blocked();
                    return Poll::Pending;
                }
            }
        }
    }

    /// Starts replacing `data` when it is hyper's own answer to an unparsable head: written
    /// while no request was handed to the router, an error status with an empty body.
    fn intercept(&mut self, data: &[u8]) -> bool {
        if self.outbox.is_none()
            && self.activity.in_head()
            && let Some(doc) = parse_refusal(data)
        {
            self.outbox = Some((doc.into_bytes(), 0, data.len()));
        }
        self.outbox.is_some()
    }

    fn wrote(&self, res: &Poll<std::io::Result<usize>>) {
        match res {
            Poll::Ready(Ok(n)) if *n > 0 => self.activity.on_write(*n),
            Poll::Pending => self.activity.on_blocked(),
            _ => {}
        }
    }
}

impl AsyncRead for Watched {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let before = buf.filled().len();
        let res = Pin::new(&mut self.stream).poll_read(cx, buf);
        if buf.filled().len() > before {
            self.activity.on_read();
        }
        res
    }
}

impl AsyncWrite for Watched {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        data: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        if self.intercept(data) {
            return self.poll_outbox(cx);
        }
        let res = Pin::new(&mut self.stream).poll_write(cx, data);
        self.wrote(&res);
        res
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[std::io::IoSlice<'_>],
    ) -> Poll<std::io::Result<usize>> {
        // hyper's answer is a head alone, so one buffer holds all of it.
        let mut parts = bufs.iter().filter(|b| !b.is_empty());
        if let (Some(only), None) = (parts.next(), parts.next())
            && self.intercept(only)
        {
            return self.poll_outbox(cx);
        }
        let res = Pin::new(&mut self.stream).poll_write_vectored(cx, bufs);
        self.wrote(&res);
        res
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_shutdown(cx)
    }
}

/// The problem document replacing hyper's answer `data` to a head it could not parse (a 400, 414
/// or 431 head with no body), or `None` when `data` is not that.
fn parse_refusal(data: &[u8]) -> Option<String> {
    use super::head::{MAX_HEADER_BYTES, MAX_URI_BYTES};
    use crate::api::Problem;
    let text = std::str::from_utf8(data).ok()?;
    let status = text.strip_prefix("HTTP/1.1 ")?.get(..3)?;
    if !text.ends_with("\r\n\r\n")
        || !text
            .to_ascii_lowercase()
            .contains("\r\ncontent-length: 0\r\n")
    {
        return None;
    }
    let (problem, reason) = match status {
        "414" => (
            Problem::new(
                414,
                "uri-too-long",
                "URI too long",
                format!(
                    "the request target is far longer than the {MAX_URI_BYTES} bytes accepted \
                     (send large inputs in a request body)"
                ),
            )
            .with_limit("max_uri_bytes", MAX_URI_BYTES as u64),
            "URI Too Long",
        ),
        "431" => (
            Problem::new(
                431,
                "headers-too-large",
                "Request header fields too large",
                format!(
                    "the request head is larger than the server reads ({} KiB, or more than {} \
                     header fields); at most {MAX_HEADER_BYTES} bytes of header fields and \
                     {MAX_HEADER_FIELDS} fields are accepted",
                    READ_BUFFER / 1024,
                    2 * MAX_HEADER_FIELDS
                ),
            )
            .with_limit("max_header_fields", MAX_HEADER_FIELDS as u64),
            "Request Header Fields Too Large",
        ),
        "400" => (
            Problem::new(
                400,
                "malformed-request",
                "Bad request",
                "the request head is not valid HTTP/1.1",
            ),
            "Bad Request",
        ),
        _ => return None,
    };
    let body = serde_json::to_string(&problem).ok()?;
    Some(format!(
        "HTTP/1.1 {status} {reason}\r\ncontent-type: application/problem+json\r\n\
         connection: close\r\ncontent-length: {}\r\n\r\n{body}",
        body.len()
    ))
}

/// Whether a client still takes what is sent to it: the acknowledged byte count must move
/// while anything is unacknowledged.
#[derive(Default)]
struct Stall {
    acked: u64,
    since: Option<Instant>,
}

impl Stall {
    /// True when nothing was acknowledged for `limit` though bytes were waiting.
    fn check(&mut self, activity: &Activity, fd: Option<i32>, limit: Duration) -> bool {
        let Some(outq) = fd.and_then(unacknowledged) else {
            // No queue reading here: a write blocked all along is the sign.
            return activity
                .blocked_since()
                .is_some_and(|t| t.elapsed() >= limit);
        };
        let acked = activity
            .written
            .load(Ordering::Relaxed)
            .saturating_sub(outq);
        let stuck = outq > 0 && acked == self.acked;
        self.acked = acked;
        if !stuck {
            self.since = None;
            return false;
        }
        self.since.get_or_insert_with(Instant::now).elapsed() >= limit
    }
}

#[cfg(unix)]
fn raw_fd(stream: &TcpStream) -> Option<i32> {
    use std::os::fd::AsRawFd;
    Some(stream.as_raw_fd())
}

#[cfg(not(unix))]
fn raw_fd(_: &TcpStream) -> Option<i32> {
    None
}

/// Bytes in the socket's send queue not yet acknowledged by the peer (`SIOCOUTQ`).
#[cfg(target_os = "linux")]
fn unacknowledged(fd: i32) -> Option<u64> {
    let mut n: libc::c_int = 0;
    // SAFETY: `fd` is this connection's open socket (the caller holds the connection), and
    // TIOCOUTQ (= SIOCOUTQ) writes one int.
    let rc = unsafe { libc::ioctl(fd, libc::TIOCOUTQ, &mut n) };
    (rc == 0).then(|| u64::try_from(n).unwrap_or(0))
}

#[cfg(not(target_os = "linux"))]
fn unacknowledged(_: i32) -> Option<u64> {
    None
}

/// The router as a hyper service that marks the connection busy while a request is handled and
/// its response sent.
#[derive(Clone)]
struct Handler {
    router: Router,
    activity: Arc<Activity>,
    ticket: ConnTicket,
}

impl hyper::service::Service<hyper::Request<Incoming>> for Handler {
    type Response = hyper::Response<Sending>;
    type Error = std::convert::Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Self::Response, Self::Error>> + Send>>;

    fn call(&self, mut req: hyper::Request<Incoming>) -> Self::Future {
        let in_flight = self.activity.begin();
        let router = self.router.clone();
        req.extensions_mut().insert(self.ticket.clone());
        Box::pin(async move {
            let res = router.oneshot(req.map(Body::new)).await;
            // The request stays in flight until its body is sent: a stream's response has only
            // begun when the router returns it.
            res.map(|res| {
                res.map(|body| Sending {
                    body,
                    in_flight: Some(in_flight),
                })
            })
        })
    }
}

/// A response body being sent; its request counts as in flight (the connection busy) until the
/// body has ended or is dropped (sent whole, failed, or the connection gone).
struct Sending {
    body: Body,
    in_flight: Option<InFlight>,
}

impl hyper::body::Body for Sending {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<hyper::body::Frame<Self::Data>, Self::Error>>> {
        let polled = Pin::new(&mut self.body).poll_frame(cx);
        if matches!(polled, Poll::Ready(None | Some(Err(_)))) {
            self.in_flight = None;
        }
        polled
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> hyper::body::SizeHint {
        self.body.size_hint()
    }
}

/// One accepted connection and what it needs.
struct Connection {
    builder: hyper::server::conn::http1::Builder,
    router: Router,
    limits: Arc<ConnLimits>,
    metrics: Arc<Metrics>,
    stop: watch::Receiver<bool>,
    ticket: ConnTicket,
}

impl Connection {
    async fn serve(mut self, stream: TcpStream) {
        self.serve_registered(stream).await;
        self.closed();
    }

    /// Gives the connection's slot back.
    fn closed(self) {
        self.ticket.registry.close(&self.ticket.slot);
        self.metrics.observe_connection(ConnEvent::Closed);
    }

    /// Whether the connection's first request opens a live stream (see [`streams_runtime`]): a
    /// look at its first bytes without taking them, waiting no longer than the first request may
    /// take, and not past the connection's eviction or the shutdown (either: false, and the
    /// serving that follows closes it).
    async fn opens_a_stream(&self, stream: &TcpStream) -> bool {
        let activity = &self.ticket.slot.activity;
        let limit = self
            .limits
            .first_request_timeout
            .min(self.limits.header_read_timeout);
        let mut head = [0u8; STREAM_HEAD];
        let mut stop = self.stop.clone();
        // Before it is served only an eviction notifies the connection (its phase changes with
        // what the served socket reads); the serving loop looks at the flag itself.
        let evicted = async {
            let mut changed = pin!(activity.changed.notified());
            changed.as_mut().enable();
            if !activity.evicted.load(Ordering::Relaxed) {
                changed.await;
            }
        };
        tokio::select! {
            peeked = stream.peek(&mut head) => match peeked {
                Ok(n) => is_stream_request(&head[..n]),
                Err(_) => false,
            },
            () = tokio::time::sleep(limit) => false,
            () = evicted => false,
            _ = stop.wait_for(|stop| *stop) => false,
        }
    }

    async fn serve_registered(&mut self, stream: TcpStream) {
        let activity = self.ticket.slot.activity.clone();
        let fd = raw_fd(&stream);
        let mut stall = Stall::default();
        let mut stall_check = tokio::time::interval_at(
            Instant::now() + self.limits.write_timeout / 4,
            (self.limits.write_timeout / 4).max(Duration::from_millis(100)),
        );
        stall_check.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        let io = TokioIo::new(Watched {
            stream,
            activity: activity.clone(),
            outbox: None,
        });
        let handler = Handler {
            router: self.router.clone(),
            activity: activity.clone(),
            ticket: self.ticket.clone(),
        };
        let first_deadline = self
            .limits
            .first_request_timeout
            .min(self.limits.header_read_timeout);
        let mut conn = pin!(self.builder.serve_connection(io, handler));
        let mut closing = false;
        let mut idle_closing = false;
        loop {
            if activity.evicted.load(Ordering::Relaxed) {
                match activity.get() {
                    // Raced into a request: it finishes, then the connection closes.
                    Phase::Busy(_) if !closing => {
                        closing = true;
                        conn.as_mut().graceful_shutdown();
                    }
                    Phase::Busy(_) => {}
                    _ => break,
                }
            }
            let head_limit = if activity.requests.load(Ordering::Relaxed) == 0 {
                first_deadline
            } else {
                self.limits.header_read_timeout
            };
            let phase_deadline = match activity.get() {
                Phase::Head(t) => Some(t + head_limit),
                Phase::Idle(t) => Some(t + self.limits.idle_timeout),
                Phase::Busy(_) => None,
            };
            let deadline = phase_deadline;
            let far = Instant::now() + Duration::from_secs(86_400);
            tokio::select! {
                result = conn.as_mut() => {
                    if let Err(e) = result {
                        tracing::debug!(error = %e, "connection ended with an error");
                    }
                    break;
                }
                changed = self.stop.changed(), if !closing => {
                    let _ = changed;
                    closing = true;
                    conn.as_mut().graceful_shutdown();
                }
                () = activity.changed.notified() => {}
                _ = stall_check.tick() => {
                    if stall.check(&activity, fd, self.limits.write_timeout) {
                        self.metrics.observe_connection(ConnEvent::WriteTimeout);
                        WARN_WRITE_TIMEOUT.warn(
                            "connection closed: the client acknowledged nothing sent to it",
                            &format_args!("--write-timeout {:?}", self.limits.write_timeout),
                        );
                        break;
                    }
                }
                () = tokio::time::sleep_until(deadline.unwrap_or(far)), if deadline.is_some() => {
                    match activity.get() {
                        Phase::Head(t) if t.elapsed() >= head_limit => {
                            self.metrics.observe_connection(ConnEvent::HeaderTimeout);
                            WARN_HEADER_TIMEOUT.warn(
                                "connection closed: request headers not received in time",
                                &format_args!(
                                    "--first-request-timeout {:?}, --header-read-timeout {:?}",
                                    self.limits.first_request_timeout,
                                    self.limits.header_read_timeout
                                ),
                            );
                            break;
                        }
                        Phase::Idle(t) if t.elapsed() >= self.limits.idle_timeout => {
                            if idle_closing {
                                // It did not close when asked (a client that stopped reading).
                                break;
                            }
                            // A normal end of a keep-alive connection: counted, logged at debug.
                            self.metrics.observe_connection(ConnEvent::IdleTimeout);
                            tracing::debug!("closing an idle keep-alive connection");
                            idle_closing = true;
                            activity.set(|_| Phase::Idle(Instant::now()));
                            conn.as_mut().graceful_shutdown();
                        }
                        _ => {}
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::is_stream_request;

    #[test]
    fn stream_requests_are_told_by_their_request_line() {
        let id = "0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b";
        for yes in [
            "GET /v1/stream HTTP/1.1\r\n".to_string(),
            "GET /v1/stream?label=room%3D3B HTTP/1.1\r\n".to_string(),
            format!("GET /v1/sessions/{id}/stream HTTP/1.1\r\nHost: x\r\n"),
            format!("GET /v1/interactions/{id}/stream?after_version=3 HTTP/1.1\r\n"),
        ] {
            assert!(is_stream_request(yes.as_bytes()), "{yes}");
        }
        for no in [
            format!("PATCH /v1/sessions/{id} HTTP/1.1\r\n"),
            format!("GET /v1/sessions/{id} HTTP/1.1\r\n"),
            format!("POST /v1/sessions/{id}/stream HTTP/1.1\r\n"),
            "GET /v1/sessions//stream HTTP/1.1\r\n".to_string(),
            format!("GET /v1/sessions/{id}/events/stream HTTP/1.1\r\n"),
            // The path is cut off: not known to be a stream.
            format!("GET /v1/sessions/{id}/str"),
            "GET /v1/streams HTTP/1.1\r\n".to_string(),
            String::new(),
        ] {
            assert!(!is_stream_request(no.as_bytes()), "{no}");
        }
    }
}
