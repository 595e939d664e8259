//! Delay from an accepted change to its SSE event at the subscribers (issue 11, item 5).
//!
//! Starts `mupqbaf serve` (this profile's binary) on a free loopback port with a temporary SQLite
//! file, opens `MUPQBAF_STREAM_SUBSCRIBERS` (default 100) streams on one frailty session, then sends
//! `MUPQBAF_STREAM_CHANGES` (default 200) change sets one after another, 20 ms apart. For every change
//! and subscriber it records the time from the moment the PATCH's 200 arrived (the change is
//! acknowledged) to the moment that subscriber had read the event with that version: p50, p99, max.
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

use server::start;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Reads a stream, noting when each version's event had arrived.
async fn subscriber(mut res: reqwest::Response, seen: Arc<Mutex<HashMap<i64, Vec<Instant>>>>) {
    let mut buf = String::new();
    while let Ok(Some(chunk)) = res.chunk().await {
        let now = Instant::now();
        buf.push_str(&String::from_utf8_lossy(&chunk));
        while let Some(end) = buf.find("\n\n") {
            let block: String = buf.drain(..end + 2).collect();
            if let Some(id) = block
                .lines()
                .find_map(|l| l.strip_prefix("id:"))
                .and_then(|v| v.trim().parse::<i64>().ok())
            {
                seen.lock().await.entry(id).or_default().push(now);
            }
        }
    }
}

#[tokio::main]
async fn main() {
    let subscribers = env("MUPQBAF_STREAM_SUBSCRIBERS", 100);
    let changes = env("MUPQBAF_STREAM_CHANGES", 200) as i64;
    let server = start().await;
    let http = Client::builder()
        .pool_max_idle_per_host(1024)
        .build()
        .expect("client");
    let body = json!({"framework": "frailty-repeat", "preferences": {
        "caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}});
    let created: Value = http
        .post(format!("{}/v1/sessions", server.base))
        .json(&body)
        .send()
        .await
        .expect("create")
        .json()
        .await
        .expect("session");
    let id = created["id"].as_str().expect("id").to_string();
    let seen = Arc::new(Mutex::new(HashMap::<i64, Vec<Instant>>::new()));
    let mut tasks = Vec::new();
    for _ in 0..subscribers {
        let res = http
            .get(format!("{}/v1/sessions/{id}/stream", server.base))
            .send()
            .await
            .expect("stream");
        assert!(res.status().is_success(), "{}", res.status());
        tasks.push(tokio::spawn(subscriber(res, seen.clone())));
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let mut acked = HashMap::new();
    for n in 0..changes {
        let arg = ["T3", "T4"][(n % 2) as usize];
        let change = if (n / 2) % 2 == 0 {
            json!({"activate": [arg]})
        } else {
            json!({"deactivate": [arg]})
        };
        let res = http
            .patch(format!("{}/v1/sessions/{id}", server.base))
            .json(&change)
            .send()
            .await
            .expect("patch");
        let at = Instant::now();
        assert!(res.status().is_success(), "{}", res.status());
        let v: Value = res.json().await.expect("session");
        acked.insert(v["version"].as_i64().expect("version"), at);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let seen = seen.lock().await;
    let mut delays = Vec::new();
    let mut missing = 0usize;
    for (version, at) in &acked {
        let arrivals = seen.get(version).map_or(&[][..], Vec::as_slice);
        missing += subscribers.saturating_sub(arrivals.len());
        // An event read before the PATCH's answer arrived counts as no delay.
        delays.extend(arrivals.iter().map(|t| t.saturating_duration_since(*at)));
    }
    delays.sort();
    let pct = |p: f64| {
        delays
            .get(((delays.len() as f64 * p).ceil() as usize).saturating_sub(1))
            .copied()
            .unwrap_or_default()
    };
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    println!(
        "{subscribers} subscribers, {changes} changes: {} deliveries, {missing} missing; \
         delay after the PATCH's answer p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        delays.len(),
        ms(pct(0.50)),
        ms(pct(0.99)),
        ms(pct(1.0)),
    );
    for t in tasks {
        t.abort();
    }
}
