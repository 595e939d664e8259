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

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use reqwest::Client;
use serde_json::{Value, json};
use tokio::sync::Mutex;

#[path = "support/server.rs"]
mod server;

use server::{pct, start_with};

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Reads a stream, noting when each version's `change` event had arrived (the version from the
/// data: on a ward stream the SSE `id` is the log's sequence number).
async fn subscriber(mut res: reqwest::Response, seen: Arc<Mutex<HashMap<i64, Vec<Instant>>>>) {
    let mut buf = String::new();
    while let Ok(Some(chunk)) = res.chunk().await {
        let now = Instant::now();
        buf.push_str(&String::from_utf8_lossy(&chunk));
        while let Some(end) = buf.find("\n\n") {
            let block: String = buf.drain(..end + 2).collect();
            // The version by a search rather than a JSON parse: with 1,000 streams in this
            // process, parsing every event would take the cores the server is measured on.
            let version = block
                .lines()
                .find_map(|l| l.strip_prefix("data:"))
                .and_then(|d| d.split("\"version\":").nth(1))
                .and_then(|rest| {
                    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
                    digits.parse::<i64>().ok()
                });
            if let Some(version) = version {
                seen.lock().await.entry(version).or_default().push(now);
            }
        }
    }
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
    for which in [Kind::Session, Kind::Ward, Kind::Interaction] {
        if kind.is_empty() || kind == which.name() {
            for &subscribers in &counts {
                run(&http, &server.base, which, subscribers, changes).await;
            }
        }
    }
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

async fn run(http: &Client, base: &str, kind: Kind, subscribers: usize, changes: i64) {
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
    let seen = Arc::new(Mutex::new(HashMap::<i64, Vec<Instant>>::new()));
    let mut tasks = Vec::new();
    for _ in 0..subscribers {
        let res = http.get(&url).send().await.expect("stream");
        assert!(res.status().is_success(), "{}", res.status());
        tasks.push(tokio::spawn(subscriber(res, seen.clone())));
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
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
    let seen = seen.lock().await;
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
    for t in tasks {
        t.abort();
    }
    // Let the server see the streams close before the next run.
    tokio::time::sleep(Duration::from_millis(500)).await;
}
