//! What open streams cost: the PATCH latency of the writer, and the delay from an accepted change
//! to its SSE event at the subscribers (issue 11, item 5; issue 22, item 2).
//!
//! Starts `mupqbaf serve` (this profile's binary) on a free loopback port with a temporary SQLite
//! file (`--max-streams 2100`, `--max-connections 4096`, one client allowed them all) and runs,
//! for each count in `MUPQBAF_STREAM_SUBSCRIBERS` (default `0,256,1000`):
//! - `session`: that many streams on one frailty session (`GET /v1/sessions/{id}/stream`);
//! - `ward`: as many ward streams `GET /v1/stream?label=room=3B` while a session in room 3B and
//!   one in room 4A change in turn (the ward's streams must skip the other room's changes);
//! - `interaction`: that many streams on one interaction of two features
//!   (`GET /v1/interactions/{id}/stream`), the change sets sent to the interaction.
//!
//! Each sends `MUPQBAF_STREAM_CHANGES` (default 200) change sets to the measured session one after
//! another, 20 ms apart, and records each PATCH's latency (request sent to answer read: p50, p99)
//! and, for every change and subscriber, the time from the moment the PATCH's 200 arrived (the
//! change is acknowledged) to the moment that subscriber had read the event with that version:
//! p50, p99, max. `MUPQBAF_STREAM_KIND=session|ward|interaction` runs one.
//!
//! ```sh
//! cargo bench --bench stream
//! ```

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::{Duration, Instant};

use reqwest::Client;
use serde_json::{Value, json};

#[path = "support/server.rs"]
mod server;

use server::{pct, start_with};

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// When each version's `change` event reached one subscriber.
type Arrivals = Arc<std::sync::Mutex<Vec<(i64, Instant)>>>;

/// Opens `path` on `addr` as a tablet would, with a request written by hand on a socket of its
/// own, and tells `opened` once the answer's head has come (a 200). Then reads the stream, noting
/// when each `change` event had arrived: its version is the first `"version":` after its
/// `event: change` line (on a ward stream the SSE `id` is the log's sequence number). A search
/// in the raw bytes (the chunked encoding's size lines fall between frames, never inside one)
/// rather than an HTTP client and a JSON parse: with 1,000 streams in this process, those took
/// more of the two cores than the server's own fan-out did.
async fn subscriber(
    addr: String,
    path: String,
    opened: tokio::sync::oneshot::Sender<()>,
    seen: Arrivals,
) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut socket = tokio::net::TcpStream::connect(&addr)
        .await
        .expect("connect");
    let request =
        format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nAccept: text/event-stream\r\n\r\n");
    socket.write_all(request.as_bytes()).await.expect("request");
    let mut buf = Vec::with_capacity(64 * 1024);
    let mut chunk = vec![0u8; 64 * 1024];
    let mut opened = Some(opened);
    loop {
        let Ok(n) = socket.read(&mut chunk).await else {
            return;
        };
        if n == 0 {
            return;
        }
        let now = Instant::now();
        buf.extend_from_slice(&chunk[..n]);
        if let Some(tx) = opened.take_if(|_| find(&buf, b"\r\n\r\n").is_some()) {
            assert!(
                buf.starts_with(b"HTTP/1.1 200"),
                "{}",
                String::from_utf8_lossy(&buf)
            );
            let _ = tx.send(());
        }
        let mut done = 0;
        loop {
            let Some(at) = find(&buf[done..], b"event: change").map(|i| done + i) else {
                // Keep what may be the start of the next event's line.
                done = buf.len().saturating_sub(16).max(done);
                break;
            };
            let Some(digits) = find(&buf[at..], b"\"version\":").map(|i| at + i + 10) else {
                done = at;
                break;
            };
            let len = buf[digits..]
                .iter()
                .take_while(|b| b.is_ascii_digit())
                .count();
            if digits + len == buf.len() {
                // The number may go on in the next read.
                done = at;
                break;
            }
            let version = std::str::from_utf8(&buf[digits..digits + len])
                .ok()
                .and_then(|v| v.parse::<i64>().ok());
            if let Some(version) = version {
                seen.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push((version, now));
            }
            done = digits + len;
        }
        buf.drain(..done);
    }
}

/// Where `needle` first occurs in `hay`: the C library's `memmem`, which is optimised even in
/// this unoptimised (dev-profile) build, where a scan in Rust cost the bench more CPU than the
/// server spent on the streams.
fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    // SAFETY: both pointers and lengths come from live slices, and memmem only reads them; the
    // result is null or a pointer into `hay`.
    let at = unsafe {
        libc::memmem(
            hay.as_ptr().cast(),
            hay.len(),
            needle.as_ptr().cast(),
            needle.len(),
        )
    };
    (!at.is_null()).then(|| at as usize - hay.as_ptr() as usize)
}

/// CPU time (user + system) of a process's threads so far, summed by thread name with the
/// numbering dropped (`mupqbaf-light-0` and `-1` are one group), from `/proc` (Linux; empty
/// elsewhere).
fn cpu_by_thread(pid: &str) -> BTreeMap<String, Duration> {
    let mut out = BTreeMap::new();
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for task in tasks.flatten() {
        let Ok(stat) = std::fs::read_to_string(task.path().join("stat")) else {
            continue;
        };
        // `pid (comm) state ...`: the name may hold spaces, the fields after it do not.
        let (Some(open), Some(close)) = (stat.find('('), stat.rfind(')')) else {
            continue;
        };
        let name = stat[open + 1..close].trim_end_matches(|c: char| c.is_ascii_digit() || c == '-');
        let fields: Vec<&str> = stat[close + 1..].split_whitespace().collect();
        // utime and stime are fields 14 and 15 of stat(5), 12 and 13 after the name.
        let ticks: u64 = [11, 12]
            .iter()
            .filter_map(|&i| fields.get(i).and_then(|f| f.parse::<u64>().ok()))
            .sum();
        // USER_HZ is 100 on every Linux this runs on.
        *out.entry(name.to_string()).or_default() += Duration::from_millis(ticks * 10);
    }
    out
}

/// The server's own count and total time of `PATCH` on `route` (its request-duration metric).
async fn patch_time(http: &Client, base: &str, route: &str) -> (f64, f64) {
    let text = http
        .get(format!("{base}/metrics"))
        .send()
        .await
        .expect("metrics")
        .text()
        .await
        .expect("metrics text");
    let series = format!("{{method=\"PATCH\",route=\"{route}\"}} ");
    let value = |name: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(name)?.strip_prefix(&series))
            .and_then(|v| v.trim().parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (
        value("mupqbaf_http_request_duration_seconds_count"),
        value("mupqbaf_http_request_duration_seconds_sum"),
    )
}

/// What each thread group of `after` used since `before`, as `name 1.23 s` pairs.
fn cpu_used(before: &BTreeMap<String, Duration>, after: &BTreeMap<String, Duration>) -> String {
    let used: Vec<String> = after
        .iter()
        .map(|(name, t)| {
            let since = t.saturating_sub(before.get(name).copied().unwrap_or_default());
            format!("{name} {:.2} s", since.as_secs_f64())
        })
        .collect();
    used.join(", ")
}

#[tokio::main]
async fn main() {
    let counts: Vec<usize> = std::env::var("MUPQBAF_STREAM_SUBSCRIBERS")
        .unwrap_or_else(|_| "0,256,1000".into())
        .split(',')
        .filter_map(|n| n.trim().parse().ok())
        .collect();
    let changes = env("MUPQBAF_STREAM_CHANGES", 200) as i64;
    let kind = std::env::var("MUPQBAF_STREAM_KIND").unwrap_or_default();
    let flags = [
        "--max-streams",
        "2100",
        "--max-connections",
        "4096",
        "--max-connections-per-client",
        "4096",
    ];
    let server = start_with(None, &flags).await;
    let http = Client::builder()
        .pool_max_idle_per_host(4096)
        .build()
        .expect("client");
    let tablets = tablets();
    for which in [Kind::Session, Kind::Ward, Kind::Interaction] {
        if kind.is_empty() || kind == which.name() {
            for &subscribers in &counts {
                run(&http, &tablets, &server, which, subscribers, changes).await;
            }
        }
    }
    // A runtime may not be dropped (blocking) inside another.
    tablets.shutdown_background();
}

/// The subscribers stand for tablets on other machines: they run on a runtime of their own, so
/// the writer's requests do not queue behind their reads in this process.
fn tablets() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("tablets")
        .enable_all()
        .build()
        .expect("the subscribers' runtime")
}

/// What the streams of a run follow.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Session,
    Ward,
    Interaction,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Session => "session",
            Kind::Ward => "ward",
            Kind::Interaction => "interaction",
        }
    }
}

/// An interaction of the frailty and speed features; its path.
async fn create_interaction(http: &Client, base: &str) -> String {
    let body = json!({"features": {
        "repeat": {"framework": "frailty-repeat", "preferences": {
            "caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}},
        "speed": {"framework": "robot-speed", "preferences": {
            "caregiver": {"fast": "+", "very_slow": "-"}, "care_recipient": {"fast": "-", "very_slow": "+"}}}},
        "active": ["CG4", "CG5", "CR3", "CGS1", "CGS2", "CRS2"], "labels": {"room": "3B"}});
    let id = created_id(http, &format!("{base}/v1/interactions"), &body).await;
    format!("/v1/interactions/{id}")
}

/// POSTs `body` to `url` and returns the created resource's id.
async fn created_id(http: &Client, url: &str, body: &Value) -> String {
    let created: Value = http
        .post(url)
        .json(body)
        .send()
        .await
        .expect("create")
        .json()
        .await
        .expect("created");
    created["id"].as_str().expect("id").to_string()
}

async fn create(http: &Client, base: &str, room: &str) -> String {
    let body = json!({"framework": "frailty-repeat", "labels": {"room": room}, "preferences": {
        "caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}});
    created_id(http, &format!("{base}/v1/sessions"), &body).await
}

/// The `n`-th change of the run: T3 and T4 on and off in turn.
fn nth_change(n: i64) -> Value {
    let arg = ["T3", "T4"][(n % 2) as usize];
    if (n / 2) % 2 == 0 {
        json!({"activate": [arg]})
    } else {
        json!({"deactivate": [arg]})
    }
}

async fn run(
    http: &Client,
    tablets: &tokio::runtime::Runtime,
    server: &server::Server,
    kind: Kind,
    subscribers: usize,
    changes: i64,
) {
    let base = server.base.as_str();
    let pid = server.pid().to_string();
    let ward = kind == Kind::Ward;
    let other = create(http, base, "4A").await;
    // The path the measured change sets go to, and the streams' URL.
    let (target, url) = match kind {
        Kind::Session | Kind::Ward => {
            let id = create(http, base, "3B").await;
            let url = if ward {
                format!("{base}/v1/stream?label=room=3B")
            } else {
                format!("{base}/v1/sessions/{id}/stream")
            };
            (format!("/v1/sessions/{id}"), url)
        }
        Kind::Interaction => {
            let path = create_interaction(http, base).await;
            let url = format!("{base}{path}/stream");
            (path, url)
        }
    };
    let mut arrivals: Vec<Arrivals> = Vec::new();
    let mut tasks = Vec::new();
    let (addr, path) = (
        base.trim_start_matches("http://").to_string(),
        url[base.len()..].to_string(),
    );
    for _ in 0..subscribers {
        let seen = Arrivals::default();
        arrivals.push(seen.clone());
        let (open_tx, opened) = tokio::sync::oneshot::channel();
        // Opened on the subscribers' runtime, one after another, each answered before the next.
        tasks.push(tablets.spawn(subscriber(addr.clone(), path.clone(), open_tx, seen)));
        opened.await.expect("the stream opens");
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let route = match kind {
        Kind::Interaction => "/v1/interactions/{id}",
        Kind::Session | Kind::Ward => "/v1/sessions/{id}",
    };
    let served_before = patch_time(http, base, route).await;
    let (server_before, bench_before) = (cpu_by_thread(&pid), cpu_by_thread("self"));
    let mut acked = HashMap::new();
    let mut patches = Vec::new();
    for n in 0..changes {
        if ward {
            // The other room's change, which the ward's streams read past.
            let res = http
                .patch(format!("{base}/v1/sessions/{other}"))
                .json(&nth_change(n))
                .send()
                .await
                .expect("patch");
            assert!(res.status().is_success(), "{}", res.status());
        }
        let sent = Instant::now();
        let res = http
            .patch(format!("{base}{target}"))
            .json(&nth_change(n))
            .send()
            .await
            .expect("patch");
        let at = Instant::now();
        assert!(res.status().is_success(), "{}", res.status());
        let v: Value = res.json().await.expect("session");
        patches.push(sent.elapsed());
        acked.insert(v["version"].as_i64().expect("version"), at);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let (server_after, bench_after) = (cpu_by_thread(&pid), cpu_by_thread("self"));
    let served_after = patch_time(http, base, route).await;
    let served = (served_after.1 - served_before.1) / (served_after.0 - served_before.0).max(1.0);
    let mut seen = HashMap::<i64, Vec<Instant>>::new();
    for one in &arrivals {
        for &(version, at) in one.lock().unwrap_or_else(|e| e.into_inner()).iter() {
            seen.entry(version).or_default().push(at);
        }
    }
    let mut delays = Vec::new();
    let mut missing = 0usize;
    let mut extra = 0usize;
    for (version, at) in &acked {
        let arrivals = seen.get(version).map_or(&[][..], Vec::as_slice);
        missing += subscribers.saturating_sub(arrivals.len());
        extra += arrivals.len().saturating_sub(subscribers);
        // An event read before the PATCH's answer arrived counts as no delay.
        delays.extend(arrivals.iter().map(|t| t.saturating_duration_since(*at)));
    }
    delays.sort();
    patches.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    let name = match kind {
        Kind::Ward => "ward streams (GET /v1/stream?label=room=3B, another room changing in turn)",
        Kind::Session => "session streams (GET /v1/sessions/{id}/stream)",
        Kind::Interaction => "interaction streams (GET /v1/interactions/{id}/stream)",
    };
    println!(
        "{name}: {subscribers} subscribers, {changes} changes: PATCH p50 {:.2} ms, p99 {:.2} ms; \
         {} deliveries, {missing} missing, {extra} repeated; delay after the PATCH's answer p50 \
         {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        ms(pct(&patches, 0.50)),
        ms(pct(&patches, 0.99)),
        delays.len(),
        ms(pct(&delays, 0.50)),
        ms(pct(&delays, 0.99)),
        ms(pct(&delays, 1.0)),
    );
    // The server's own view of its PATCHes (the ward case's count has the other room's too), and
    // where the CPU went from the first change to 500 ms after the last.
    println!(
        "  PATCH mean inside the server {:.2} ms; CPU: server {}; bench {}",
        served * 1000.0,
        cpu_used(&server_before, &server_after),
        cpu_used(&bench_before, &bench_after)
    );
    for t in tasks {
        t.abort();
    }
    // Let the server see the streams close before the next run.
    tokio::time::sleep(Duration::from_millis(500)).await;
}
