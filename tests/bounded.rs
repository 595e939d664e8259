//! Bounded work against the real binary (issue 10, item 1): a computation that outlives its request
//! is stopped and gives its core back; the heavy-work queue refuses with 503 and `Retry-After` once
//! full; a client that goes away stops its computation; SIGTERM ends the process within the grace
//! period even with computations running.
//!
//! CPU use is read from `/proc/<pid>/stat` (Linux), so these tests need no timing of our own code:
//! they only check that a stopped computation stops burning CPU, with generous bounds for a loaded
//! two-core CI machine.

#![cfg(target_os = "linux")]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::support::server::Process;

/// A `--work-speed` no machine has: every estimate is admitted, so the tests below see
/// computations that run until they are stopped.
const FAST: &str = "1000000000000000";

/// Starts the binary on a SQLite file in `dir` with the `extra` flags.
async fn start(dir: &Path, extra: &[&str]) -> Process {
    Process::start(dir, &dir.join("db.sqlite"), extra).await
}

/// CPU seconds the process has used.
fn cpu_seconds(server: &Process) -> f64 {
    server.cpu_seconds()
}

/// Waits until the process has used almost no CPU over half a second; returns how long that took.
async fn until_idle(server: &Process, within: Duration) -> Duration {
    let start = Instant::now();
    loop {
        let before = cpu_seconds(server);
        tokio::time::sleep(Duration::from_millis(500)).await;
        if cpu_seconds(server) - before <= 0.05 {
            return start.elapsed();
        }
        assert!(
            start.elapsed() < within,
            "the server still burns CPU {:?} after its request ended",
            start.elapsed()
        );
    }
}

/// An explanation that runs for minutes: permutation sampling on a cyclic graph, where every prefix
/// of every permutation is solved by RK4. 80 relations make it heavy work.
fn hostile() -> Value {
    let n = 40;
    let arguments: Vec<Value> = (0..n)
        .map(|i| json!({"id": format!("a{i}"), "base_score": 0.1 + 0.8 * f64::from(i % 7) / 7.0}))
        .collect();
    let relations: Vec<Value> = (0..n)
        .flat_map(|i| {
            [
                json!({"from": format!("a{i}"), "to": format!("a{}", (i + 1) % n), "type": "attack"}),
                json!({"from": format!("a{i}"), "to": format!("a{}", (i + 3) % n), "type": "support"}),
            ]
        })
        .collect();
    json!({"arguments": arguments, "relations": relations, "explain": true, "topics": ["a0"],
           "samples": 200000})
}

async fn post(http: &Client, server: &Process, body: &Value) -> reqwest::Response {
    http.post(server.url("/v1/evaluate"))
        .json(body)
        .send()
        .await
        .expect("the server answers")
}

async fn metrics(http: &Client, server: &Process) -> String {
    let res = http.get(server.url("/metrics")).send().await;
    res.expect("metrics").text().await.expect("text")
}

#[tokio::test]
async fn a_computation_past_the_request_timeout_answers_503_and_frees_its_core() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A speed no machine has admits every estimate: the computation runs until it is stopped.
    let server = start(
        dir.path(),
        &["--request-timeout", "2", "--work-speed", FAST],
    )
    .await;
    let http = Client::new();
    let started = Instant::now();
    let res = post(&http, &server, &hostile()).await;
    let took = started.elapsed();
    assert_eq!(res.status(), StatusCode::SERVICE_UNAVAILABLE);
    let problem: Value = res.json().await.expect("problem");
    assert!(
        problem["type"].as_str().unwrap_or("").ends_with("/timeout"),
        "{problem}"
    );
    assert!(took < Duration::from_secs(10), "answered after {took:?}");
    let idle = until_idle(&server, Duration::from_secs(10)).await;
    eprintln!("503 after {took:?}; CPU idle {idle:?} later");
    let metrics = metrics(&http, &server).await;
    assert!(
        metrics.contains("mupqbaf_work_stopped_total 1"),
        "{metrics}"
    );
    // The server is still fine.
    let small = json!({"arguments": [{"id": "a", "base_score": 0.5}]});
    assert_eq!(post(&http, &server, &small).await.status(), StatusCode::OK);
}

#[tokio::test]
async fn a_full_heavy_queue_refuses_with_retry_after_and_light_work_still_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let server = start(
        dir.path(),
        &[
            "--request-timeout",
            "30",
            "--work-speed",
            FAST,
            "--heavy-workers",
            "1",
            "--heavy-queue",
            "1",
        ],
    )
    .await;
    let http = Client::new();
    // One running, one waiting: the queue is full. These clients give up after 3 s.
    let impatient = Client::builder()
        .timeout(Duration::from_secs(3))
        .build()
        .expect("client");
    let mut hold = Vec::new();
    for _ in 0..2 {
        let (http, url, body) = (impatient.clone(), server.url("/v1/evaluate"), hostile());
        hold.push(tokio::spawn(async move {
            http.post(url).json(&body).send().await
        }));
    }
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let text = metrics(&http, &server).await;
        if text.contains("mupqbaf_heavy_work_admitted 2") {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the two heavy requests were not admitted:\n{text}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let res = post(&http, &server, &hostile()).await;
    assert_eq!(res.status(), StatusCode::SERVICE_UNAVAILABLE);
    let retry: u64 = res
        .headers()
        .get("retry-after")
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse().ok())
        .expect("Retry-After in seconds");
    assert!((1..=30).contains(&retry), "{retry}");
    let problem: Value = res.json().await.expect("problem");
    assert!(
        problem["type"].as_str().unwrap_or("").ends_with("/busy"),
        "{problem}"
    );
    // Light work does not queue behind heavy work.
    let small = json!({
        "arguments": [{"id": "a", "base_score": 0.5}, {"id": "b", "base_score": 0.4}],
        "relations": [{"from": "a", "to": "b", "type": "attack"}],
        "explain": true, "topics": ["b"]
    });
    let started = Instant::now();
    assert_eq!(post(&http, &server, &small).await.status(), StatusCode::OK);
    assert!(started.elapsed() < Duration::from_secs(5));
    // The impatient clients go away: their computations stop and the cores go idle.
    for h in hold {
        assert!(
            h.await.expect("task").is_err(),
            "the held requests time out client-side"
        );
    }
    let idle = until_idle(&server, Duration::from_secs(10)).await;
    eprintln!("CPU idle {idle:?} after the clients went away");
}

#[tokio::test]
async fn sigterm_ends_the_process_within_the_grace_period() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut server = start(
        dir.path(),
        &[
            "--request-timeout",
            "60",
            "--work-speed",
            FAST,
            "--shutdown-grace",
            "1",
        ],
    )
    .await;
    let http = Client::new();
    let in_flight = {
        let (http, url, body) = (http.clone(), server.url("/v1/evaluate"), hostile());
        tokio::spawn(async move { http.post(url).json(&body).send().await })
    };
    // Let it start computing.
    let deadline = Instant::now() + Duration::from_secs(20);
    while cpu_seconds(&server) < 0.3 {
        assert!(Instant::now() < deadline, "the computation did not start");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let pid = server.pid().to_string();
    let signalled = Instant::now();
    let killed = Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .expect("kill");
    assert!(killed.success());
    let status = loop {
        if let Some(status) = server.try_wait() {
            break status;
        }
        assert!(
            signalled.elapsed() < Duration::from_secs(15),
            "still running {:?} after SIGTERM:\n{}",
            signalled.elapsed(),
            server.log_text()
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let took = signalled.elapsed();
    assert!(status.success(), "{status}\n{}", server.log_text());
    assert!(
        took >= Duration::from_secs(1),
        "the grace period was not given: {took:?}"
    );
    eprintln!("exited {took:?} after SIGTERM");
    // The in-flight request was answered (503, shutting down) rather than cut off.
    let res = in_flight
        .await
        .expect("task")
        .expect("answered before the exit");
    assert_eq!(res.status(), StatusCode::SERVICE_UNAVAILABLE);
    let problem: Value = res.json().await.expect("problem");
    assert!(
        problem["type"]
            .as_str()
            .unwrap_or("")
            .ends_with("/shutting-down"),
        "{problem}"
    );
}
