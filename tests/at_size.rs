//! Explanations and pictures at size (issue 21) against the real binary: a request's cost is
//! estimated from its validated input before its work starts, work that cannot finish before the
//! deadline is refused at once (422 naming `request_timeout`), large frameworks are drawn focused
//! unless `?all=true` asks for everything, and every heavy kind of work, once admitted and cut
//! (its 503, or its client gone), gives its core back at once.
//!
//! CPU use is read from `/proc/<pid>/stat`, as in `bounded.rs`.

#![cfg(target_os = "linux")]

use std::time::{Duration, Instant};

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::support::server::Process;

/// CPU seconds the process has used.
fn cpu_seconds(server: &Process) -> f64 {
    server.cpu_seconds()
}

/// The CPU the process uses over half a second starting `after` from now.
async fn cpu_over_half_a_second(server: &Process, after: Duration) -> f64 {
    tokio::time::sleep(after).await;
    let before = cpu_seconds(server);
    tokio::time::sleep(Duration::from_millis(500)).await;
    cpu_seconds(server) - before
}

/// A framework of `n` arguments besides the options `fast` and `slow`, each attacking or
/// supporting an option or an earlier argument, so that paths to the options are long; two users.
fn wide(id: &str, n: usize) -> Value {
    let mut seed: u64 = 7;
    let mut next = |m: usize| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 33) as usize) % m
    };
    let mut arguments = Vec::with_capacity(n);
    let mut relations = Vec::with_capacity(2 * n);
    for i in 0..n {
        let a = format!("A{i}");
        arguments.push(json!({"id": a, "base_score": 0.1 + 0.8 * (next(9) as f64) / 8.0}));
        let kind = if next(2) == 0 { "attack" } else { "support" };
        let to = if i < 20 {
            ["fast", "slow"][i % 2].to_string()
        } else {
            format!("A{}", next(i))
        };
        relations.push(json!({"type": kind, "from": a, "to": to}));
        if i >= 20 {
            let kind = if next(2) == 0 { "attack" } else { "support" };
            let to = ["fast", "slow"][next(2)];
            relations.push(json!({"type": kind, "from": a, "to": to}));
        }
    }
    json!({
        "id": id, "name": format!("{n} arguments"),
        "options": [{"id": "fast"}, {"id": "slow"}],
        "users": [{"id": "nurse"}, {"id": "patient"}],
        "arguments": arguments,
        "relations": relations,
    })
}

/// A plain QBAF star: `n` arguments each attacking or supporting `o`, explained for `o`.
fn star(n: usize) -> Value {
    let mut arguments = vec![json!({"id": "o", "base_score": 0.5})];
    let mut relations = Vec::with_capacity(n);
    for i in 0..n {
        arguments
            .push(json!({"id": format!("s{i}"), "base_score": 0.3 + 0.4 * ((i % 5) as f64) / 4.0}));
        let kind = if i % 2 == 0 { "attack" } else { "support" };
        relations.push(json!({"type": kind, "from": format!("s{i}"), "to": "o"}));
    }
    json!({"arguments": arguments, "relations": relations, "explain": true, "topics": ["o"]})
}

/// Creates the framework and a session on it with every argument active: (session id, its
/// first decision's id).
async fn session_on(http: &Client, server: &Process, framework: &Value) -> (String, String) {
    let r = http
        .post(server.url("/v1/frameworks"))
        .json(framework)
        .send()
        .await
        .expect("the server answers");
    assert_eq!(
        r.status(),
        StatusCode::CREATED,
        "{}",
        r.text().await.unwrap_or_default()
    );
    let active: Vec<Value> = framework["arguments"]
        .as_array()
        .expect("arguments")
        .iter()
        .map(|a| a["id"].clone())
        .collect();
    let body = json!({"framework": framework["id"], "active": active,
                      "preferences": {"nurse": {"fast": "+", "slow": "-"},
                                      "patient": {"fast": "-", "slow": "+"}}});
    let r = http
        .post(server.url("/v1/sessions"))
        .json(&body)
        .send()
        .await
        .expect("the server answers");
    let decision = r
        .headers()
        .get("x-decision-id")
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default()
        .to_string();
    let status = r.status();
    let created: Value = r.json().await.expect("json");
    assert_eq!(status, StatusCode::CREATED, "{created}");
    (created["id"].as_str().expect("id").to_string(), decision)
}

/// Status, body and how long the answer took.
async fn send(http: &Client, req: reqwest::RequestBuilder) -> (StatusCode, Value, Duration) {
    let _ = http;
    let started = Instant::now();
    let r = req.send().await.expect("the server answers");
    let status = r.status();
    let text = r.text().await.unwrap_or_default();
    let body = serde_json::from_str(&text).unwrap_or(Value::String(text));
    (status, body, started.elapsed())
}

#[tokio::test]
async fn work_beyond_the_deadline_is_refused_at_once_naming_the_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let server = Process::start(
        dir.path(),
        &dir.path().join("db.sqlite"),
        &["--request-timeout", "3"],
    )
    .await;
    let http = Client::new();
    let (id, decision) = session_on(&http, &server, &wide("wide", 2_000)).await;
    let refused = [
        (
            "counterfactuals of a 2,000-argument session",
            http.get(server.url(&format!("/v1/sessions/{id}/decision?counterfactuals=true"))),
        ),
        (
            "a past decision's counterfactuals",
            http.get(server.url(&format!("/v1/decisions/{decision}?counterfactuals=true"))),
        ),
        (
            "the sampled explanation of a 5,000-argument star",
            http.post(server.url("/v1/evaluate")).json(&star(5_000)),
        ),
    ];
    for (what, req) in refused {
        let before = cpu_seconds(&server);
        let (status, problem, took) = send(&http, req).await;
        assert_eq!(
            status,
            StatusCode::UNPROCESSABLE_ENTITY,
            "{what}: {problem}"
        );
        assert!(
            problem["type"]
                .as_str()
                .unwrap_or("")
                .ends_with("/limit-exceeded"),
            "{what}: {problem}"
        );
        assert_eq!(
            problem["limit"]["name"], "request_timeout",
            "{what}: {problem}"
        );
        assert_eq!(problem["limit"]["value"], 3, "{what}: {problem}");
        let detail = problem["detail"].as_str().unwrap_or("");
        assert!(detail.contains("estimated at"), "{what}: {detail}");
        assert!(problem["field"].is_string(), "{what}: {problem}");
        // At once: the estimate is linear work, not the computation it stands for.
        assert!(
            took < Duration::from_secs(2),
            "{what}: refused after {took:?}"
        );
        let used = cpu_seconds(&server) - before;
        assert!(used < 1.5, "{what}: {used} CPU-s to refuse");
    }
    // Nothing was started: the server is idle at once.
    let idle = cpu_over_half_a_second(&server, Duration::from_millis(100)).await;
    assert!(idle <= 0.05, "{idle} CPU-s after the refusals");
    // The paper-sized explanation of a frailty session is answered.
    let r = http
        .post(server.url("/v1/sessions"))
        .json(&json!({"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3", "T2", "T3", "T4", "T5"]}))
        .send()
        .await
        .expect("answers");
    let created: Value = r.json().await.expect("json");
    let frailty = created["id"].as_str().expect("id");
    let (status, body, _) = send(
        &http,
        http.get(server.url(&format!(
            "/v1/sessions/{frailty}/decision?explain=true&counterfactuals=true"
        ))),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{body}");
    assert!(body["explanation"]["relations"].is_array(), "{body}");
    // The list's summaries fall back to the plain sentence where the explanation is refused.
    let (status, list, _) = send(&http, http.get(server.url("/v1/sessions?include=summary"))).await;
    assert_eq!(status, StatusCode::OK, "{list}");
    for item in list["items"].as_array().expect("items") {
        assert!(item["summary"].is_string(), "{item}");
    }
}

/// Counts the argument boxes of an SVG picture.
fn nodes(svg: &str) -> usize {
    svg.matches("<g class=\"node").count() - svg.matches("<g class=\"nodes\"").count()
}

#[tokio::test]
async fn large_frameworks_are_drawn_focused_unless_all_is_asked() {
    let dir = tempfile::tempdir().expect("tempdir");
    let server = Process::start(dir.path(), &dir.path().join("db.sqlite"), &[]).await;
    let http = Client::new();
    let (id, decision) = session_on(&http, &server, &wide("wide", 300)).await;
    for path in [
        format!("/v1/sessions/{id}/graph.svg"),
        format!("/v1/decisions/{decision}/graph.svg"),
    ] {
        let focused = http.get(server.url(&path)).send().await.expect("answers");
        assert_eq!(focused.status(), StatusCode::OK, "{path}");
        let focused = focused.text().await.expect("text");
        let drawn = nodes(&focused);
        assert!((3..=61).contains(&drawn), "{path}: {drawn} nodes");
        let whole = http
            .get(server.url(&format!("{path}?all=true")))
            .send()
            .await
            .expect("answers");
        assert_eq!(whole.status(), StatusCode::OK, "{path}?all=true");
        let whole = whole.text().await.expect("text");
        assert_eq!(nodes(&whole), 302, "{path}?all=true");
        assert!(whole.len() > focused.len());
        let (status, problem, _) =
            send(&http, http.get(server.url(&format!("{path}?all=maybe")))).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{problem}");
        assert_eq!(problem["field"], "all", "{problem}");
    }
    // `all` belongs to picture answers only.
    let (status, problem, _) = send(
        &http,
        http.post(server.url("/v1/evaluate?all=true"))
            .json(&json!({"arguments": [{"id": "a"}]})),
    )
    .await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{problem}");
    assert_eq!(problem["field"], "all", "{problem}");
}

/// Every heavy kind of work, admitted (a speed no machine has admits every estimate) and run past
/// a 2 s deadline, is answered 503 and stops: the process is idle 100 ms after the answer. Kinds
/// that finish in time answer 200 and are idle after it as well.
#[tokio::test]
async fn every_heavy_kind_gives_its_core_back_after_its_answer() {
    let dir = tempfile::tempdir().expect("tempdir");
    let server = Process::start(
        dir.path(),
        &dir.path().join("db.sqlite"),
        &["--request-timeout", "2", "--work-speed", "1000000000000000"],
    )
    .await;
    let http = Client::new();
    let (id, decision) = session_on(&http, &server, &wide("wide", 3_000)).await;
    let session = |path: &str| server.url(&format!("/v1/sessions/{id}{path}"));
    let kinds = [
        (
            "decision explained",
            http.get(session("/decision?explain=true")),
        ),
        (
            "decision with counterfactuals",
            http.get(session("/decision?counterfactuals=true")),
        ),
        (
            "what-if",
            http.post(session("/what-if"))
                .json(&json!({"base_scores": {"A7": 0.05}})),
        ),
        (
            "a past decision explained",
            http.get(server.url(&format!(
                "/v1/decisions/{decision}?explain=true&counterfactuals=true"
            ))),
        ),
        (
            "the creation's change explanation",
            http.get(session("/events/1/explanation")),
        ),
        (
            "the whole picture",
            http.get(session("/graph.svg?all=true")),
        ),
        (
            "the list's summaries",
            http.get(server.url("/v1/sessions?include=summary")),
        ),
        (
            "a star explained",
            http.post(server.url("/v1/evaluate")).json(&star(9_990)),
        ),
        (
            "a star's picture",
            http.post(server.url("/v1/evaluate?all=true"))
                .header("accept", "image/svg+xml")
                .json(&star(9_990)),
        ),
    ];
    let mut cut = 0;
    for (what, req) in kinds {
        let (status, body, took) = send(&http, req).await;
        assert!(
            status == StatusCode::OK || status == StatusCode::SERVICE_UNAVAILABLE,
            "{what}: {status} {body}"
        );
        if status == StatusCode::SERVICE_UNAVAILABLE {
            cut += 1;
            assert!(took < Duration::from_secs(6), "{what}: 503 after {took:?}");
        }
        let after = cpu_over_half_a_second(&server, Duration::from_millis(100)).await;
        eprintln!("{what}: {status} after {took:?}, then {after} CPU-s over 0.5 s");
        assert!(
            after <= 0.1,
            "{what}: {after} CPU-s in the half second after its answer"
        );
    }
    assert!(
        cut >= 3,
        "only {cut} kinds ran past the deadline: give them more work"
    );
    // A client that goes away stops its computation too.
    let impatient = Client::builder()
        .timeout(Duration::from_millis(500))
        .build()
        .expect("client");
    // A change not asked before (answers are memoised per version and change).
    let gone = impatient
        .post(session("/what-if"))
        .json(&json!({"base_scores": {"A9": 0.95}}))
        .send()
        .await;
    assert!(gone.is_err(), "answered within 0.5 s");
    let after = cpu_over_half_a_second(&server, Duration::from_millis(200)).await;
    assert!(after <= 0.1, "{after} CPU-s after the client went away");
}
