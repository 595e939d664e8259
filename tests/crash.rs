//! Crash safety of the real binary (issue 10, item 8): `mupqbaf serve` on a loopback port with a
//! temporary SQLite file (and, through `on_postgres`, a fresh PostgreSQL database) takes change sets from 8 concurrent clients, is killed with SIGKILL in the
//! middle of the traffic, and is restarted on the same file. After every restart:
//!
//! - every change acknowledged with 200 (and every creation acknowledged with 201) is in the event
//!   log at the version its `ETag` named, with the decision id of its `X-Decision-Id` and exactly the
//!   change set that was sent;
//! - each session's versions are contiguous, 1..=N, and its current version and decision are the
//!   last event's;
//! - no event lacks a client that could have sent it: the events beyond the acknowledged ones are at
//!   most the requests that were in flight when the process died;
//! - the recovered snapshot equals a replay of the event log on a fresh session, and every event's
//!   recorded decision is the one its replayed step gives;
//! - retries are safe: every change set is sent with its own `Idempotency-Key`, and after the
//!   restart each client retries the request that was in flight at the kill with the same key. One
//!   that was committed before the kill answers its first outcome (`Idempotent-Replayed`), one that
//!   was not is applied now: afterwards every event in the log is acknowledged exactly once, so
//!   nothing was applied twice and nothing was lost.
//!
//! Three kill/restart cycles run in one test, each after 300-800 ms of traffic (at least
//! `MIN_ACKS_PER_CYCLE` acknowledgements, so a slow machine still kills under load). The traffic is
//! deterministic for a seed (`MUPQBAF_CRASH_SEED`, default [`DEFAULT_SEED`]); the interleaving of
//! the clients, and so the exact counts, is not. `cargo test --test integration crash:: -- --nocapture` prints
//! the counts of each cycle.
//!
//! SIGKILL ends the process, not the machine: what the kernel holds in its page cache survives it,
//! so this proves that an acknowledgement follows the commit, not that a commit survives a power
//! cut (that rests on the store's `synchronous=FULL`).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use reqwest::header::HeaderMap;
use reqwest::{Client, StatusCode};
use serde_json::{Map, Value, json};

use crate::support::database::{self, TestDb};
use crate::support::server::Process;

/// The same kill -9 cycles with the server on PostgreSQL (the database survives the kill; the
/// server's acknowledgements must still follow its commits).
#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

const CLIENTS: usize = 8;
const SESSIONS: usize = 4;
const CYCLES: usize = 3;
/// The process is not killed before this many change sets were acknowledged in a cycle.
const MIN_ACKS_PER_CYCLE: usize = 24;
/// Most arguments one client adds per cycle (keeps sessions small and within any growth limit).
const ADDS_PER_CLIENT_CYCLE: usize = 4;
const DEFAULT_SEED: u64 = 0x6d75_7071_6261_6631;

/// Generous bounds for a loaded two-core CI machine; none of them is reached in a normal run.
const REQUEST_TIMEOUT: Duration = Duration::from_secs(60);
const MIN_ACKS_TIMEOUT: Duration = Duration::from_secs(30);

/// Option strengths of a replay against the recovered (and the recorded) decision. The solver is
/// deterministic and both sides compute from bit-identical inputs (base scores and preferences are
/// compared exactly), so today the strengths are bit-identical as well; 1e-12 only allows for a
/// last-bit difference should the solver ever change its summation order (e.g. run in parallel). It
/// is far below the tie tolerance (1e-9), so it cannot hide a different decision, and
/// `decision.selected` is compared exactly.
const STRENGTH_TOLERANCE: f64 = 1e-12;

const USERS: [&str; 2] = ["caregiver", "care_recipient"];
const OPTIONS: [&str; 2] = ["r", "not_r"];
/// The template's non-option arguments except T1, which is `any_supporter`: T1 is deactivated
/// only together with all its supporters (T2-T5), which is valid in every state.
const PLAIN: [&str; 20] = [
    "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T2b", "CG1", "CG2", "CG3", "CG4", "CG5", "CR1",
    "CR2", "CR3", "CR4", "CR5", "CR6", "CR7",
];
const T1_AND_SUPPORTERS: [&str; 5] = ["T1", "T2", "T3", "T4", "T5"];
const SEMANTICS: [&str; 6] = [
    "quadratic_energy",
    "df_quad",
    "euler_based",
    "mlp_based",
    "squared_df_quad",
    "euler_based_top",
];
const TIE_POLICIES: [&str; 4] = ["report", "first", "prefer:r", "prefer:not_r"];
const SIGNS: [&str; 3] = ["+", "-", "0"];

/// A change acknowledged by the server: 201 for a creation (version 1), 200 for a PATCH.
#[derive(Clone, Debug)]
struct Ack {
    session: String,
    version: i64,
    decision_id: String,
    /// The change set sent (for a creation: the body as its event records it).
    change: Value,
}

/// A request in flight at the kill, to retry after the restart with the same key and headers.
#[derive(Clone, Debug)]
struct Pending {
    session: String,
    key: String,
    if_match: Option<String>,
    change: Value,
}

/// What one client saw in one cycle.
#[derive(Debug, Default)]
struct ClientReport {
    acks: Vec<Ack>,
    /// The request in flight at the kill.
    pending: Option<Pending>,
    sent: usize,
    /// 412: the `If-Match` version was not current any more.
    stale: usize,
    /// 409: the change kept losing the race without `If-Match`.
    contended: usize,
    /// Requests that failed once the process was being killed: in flight at the kill.
    in_flight_at_kill: usize,
    /// Transport errors before the kill (none expected).
    transport_errors: Vec<String>,
    /// Any other answer: a 422 (the generator only builds valid change sets), a 5xx, ...
    unexpected: Vec<String>,
}

fn header<'h>(headers: &'h HeaderMap, name: &str) -> &'h str {
    headers
        .get(name)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
}

/// `"7"` → 7.
fn etag_version(etag: &str) -> Option<i64> {
    etag.strip_prefix('"')?.strip_suffix('"')?.parse().ok()
}

fn pick<'a>(rng: &mut Pcg64, from: &[&'a str]) -> &'a str {
    from[rng.random_range(0..from.len())]
}

/// `n` distinct entries of `from`.
fn pick_distinct<'a>(rng: &mut Pcg64, from: &[&'a str], n: usize) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    while out.len() < n.min(from.len()) {
        let x = pick(rng, from);
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

fn base_score(rng: &mut Pcg64) -> f64 {
    match rng.random_range(0..10) {
        0 => 0.0,
        1 => 1.0,
        // Full-precision values: the stored and replayed scores must round-trip exactly.
        _ => rng.random::<f64>(),
    }
}

fn preference_rows(rng: &mut Pcg64) -> Value {
    let n = rng.random_range(1..=2);
    let users = pick_distinct(rng, &USERS, n);
    let mut rows = Map::new();
    for user in users {
        // Complete rows (the event log records completed rows), so the sent change set is exactly
        // the recorded one.
        let row: Map<String, Value> = OPTIONS
            .iter()
            .map(|o| (o.to_string(), json!(pick(rng, &SIGNS))))
            .collect();
        rows.insert(user.to_string(), Value::Object(row));
    }
    Value::Object(rows)
}

/// A change set valid in every state of a session these clients can reach (so it is never
/// refused, whatever the interleaving): `tag` makes added argument ids unique.
fn random_change(rng: &mut Pcg64, tag: &str, added: &mut usize) -> Value {
    let mut c = Map::new();
    match rng.random_range(0..10) {
        0..=2 => {}
        3 | 4 => {
            // An activate/deactivate pair on different arguments.
            let [a, b] = pick_distinct(rng, &PLAIN, 2)[..] else {
                unreachable!()
            };
            c.insert("activate".into(), json!([a]));
            c.insert("deactivate".into(), json!([b]));
        }
        5 => {
            let n = rng.random_range(1..=3);
            c.insert("activate".into(), json!(pick_distinct(rng, &PLAIN, n)));
        }
        6 => {
            c.insert("deactivate".into(), json!(T1_AND_SUPPORTERS));
        }
        7 => {
            c.insert("preferences".into(), preference_rows(rng));
        }
        8 => {
            if rng.random_bool(0.5) {
                c.insert("semantics".into(), json!(pick(rng, &SEMANTICS)));
            }
            c.insert("tie_policy".into(), json!(pick(rng, &TIE_POLICIES)));
        }
        _ if *added < ADDS_PER_CLIENT_CYCLE => {
            *added += 1;
            let id = format!("X{tag}n{added}");
            let owner = pick(rng, &["caregiver", "care_recipient", "task"]);
            // An option or a plain template argument (never T1: a supporter of T1 would make the
            // T1-and-supporters deactivation refusable).
            let mut targets: Vec<&str> = OPTIONS.to_vec();
            targets.extend_from_slice(&PLAIN);
            let to = pick(rng, &targets);
            let kind = pick(rng, &["attack", "support"]);
            c.insert(
                "add_arguments".into(),
                json!([{"id": id, "base_score": base_score(rng), "owner": owner}]),
            );
            c.insert(
                "add_relations".into(),
                json!([{"type": kind, "from": id, "to": to}]),
            );
            if rng.random_bool(0.5) {
                c.insert("activate".into(), json!([id]));
            }
        }
        _ => {}
    }
    if c.is_empty() || rng.random_bool(0.3) {
        let n = rng.random_range(1..=3);
        let mut ids: Vec<&str> = OPTIONS.to_vec();
        ids.extend_from_slice(&PLAIN);
        ids.push("T1");
        let scores: Map<String, Value> = pick_distinct(rng, &ids, n)
            .into_iter()
            .map(|id| (id.to_string(), json!(base_score(rng))))
            .collect();
        c.insert("base_scores".into(), Value::Object(scores));
    }
    if !c.contains_key("preferences") && rng.random_bool(0.15) {
        c.insert("preferences".into(), preference_rows(rng));
    }
    if rng.random_bool(0.3) {
        c.insert("actor".into(), json!(format!("robot-{tag}")));
    }
    Value::Object(c)
}

/// What the clients of one cycle share.
struct Traffic {
    base: String,
    sessions: Vec<String>,
    /// Set just before the kill: a request failing after it was in flight at the kill.
    stop: AtomicBool,
    /// Change sets acknowledged so far in this cycle.
    acked: AtomicUsize,
}

/// One client: PATCHes change sets to random sessions until `stop`, half of them with `If-Match`
/// on the version it last saw (`known`, by session).
async fn client(
    traffic: Arc<Traffic>,
    mut known: Vec<Option<String>>,
    mut rng: Pcg64,
    tag: String,
) -> ClientReport {
    let Traffic {
        base,
        sessions,
        stop,
        acked,
    } = &*traffic;
    let http = Client::builder().timeout(REQUEST_TIMEOUT).build().unwrap();
    let mut report = ClientReport::default();
    let mut added = 0;
    while !stop.load(Ordering::SeqCst) {
        let s = rng.random_range(0..sessions.len());
        let change = random_change(&mut rng, &tag, &mut added);
        let key = format!("{tag}-{}", report.sent);
        let mut req = http
            .patch(format!("{base}/v1/sessions/{}", sessions[s]))
            .header("idempotency-key", format!("\"{key}\""))
            .json(&change);
        let mut if_match = None;
        if rng.random_bool(0.5)
            && let Some(tag) = &known[s]
        {
            req = req.header("if-match", tag);
            if_match = Some(tag.clone());
        }
        report.sent += 1;
        let resp = match req.send().await {
            Ok(resp) => resp,
            Err(e) => {
                if stop.load(Ordering::SeqCst) {
                    report.in_flight_at_kill += 1;
                    report.pending = Some(Pending {
                        session: sessions[s].clone(),
                        key,
                        if_match,
                        change,
                    });
                    break;
                }
                report.transport_errors.push(e.to_string());
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let status = resp.status();
        let headers = resp.headers().clone();
        let etag = header(&headers, "etag").to_string();
        match status {
            StatusCode::OK => {
                // The status line is the acknowledgement: the body may be cut by the kill.
                let version = etag_version(&etag)
                    .unwrap_or_else(|| panic!("200 without a version ETag: {etag:?}"));
                let decision_id = header(&headers, "x-decision-id").to_string();
                assert!(!decision_id.is_empty(), "200 without X-Decision-Id");
                report.acks.push(Ack {
                    session: sessions[s].clone(),
                    version,
                    decision_id: decision_id.clone(),
                    change: change.clone(),
                });
                acked.fetch_add(1, Ordering::SeqCst);
                known[s] = Some(etag);
                if let Ok(body) = resp.json::<Value>().await {
                    assert_eq!(body["version"], version, "body and ETag disagree");
                    assert_eq!(body["decision"]["decision_id"], decision_id.as_str());
                }
            }
            StatusCode::PRECONDITION_FAILED => {
                report.stale += 1;
                known[s] = Some(etag);
            }
            StatusCode::CONFLICT => report.contended += 1,
            _ => {
                let body = resp.text().await.unwrap_or_default();
                report
                    .unexpected
                    .push(format!("{status} for {change} on {}: {body}", sessions[s]));
            }
        }
    }
    report
}

async fn get_json(http: &Client, url: &str) -> (StatusCode, HeaderMap, Value) {
    let r = http.get(url).send().await.expect("GET after restart");
    let status = r.status();
    let headers = r.headers().clone();
    let text = r.text().await.expect("a body");
    let body = serde_json::from_str(&text).unwrap_or(Value::Null);
    assert_eq!(status, StatusCode::OK, "GET {url}: {text}");
    (status, headers, body)
}

/// What the retries after a restart found.
#[derive(Debug, Default)]
struct Retried {
    acks: Vec<Ack>,
    /// Answered with the remembered outcome: committed before the kill.
    replayed: usize,
    /// 412: not committed before the kill, and its `If-Match` is stale now.
    stale: usize,
}

/// Retries each request in flight at the kill with its key, body and `If-Match`.
async fn retry(http: &Client, server: &Process, pending: &[Pending]) -> Retried {
    let mut out = Retried::default();
    for p in pending {
        let mut req = http
            .patch(server.url(&format!("/v1/sessions/{}", p.session)))
            .header("idempotency-key", format!("\"{}\"", p.key))
            .json(&p.change);
        if let Some(tag) = &p.if_match {
            req = req.header("if-match", tag);
        }
        let r = req.send().await.expect("a retry after the restart");
        let status = r.status();
        let headers = r.headers().clone();
        match status {
            StatusCode::OK => {
                if header(&headers, "idempotent-replayed") == "true" {
                    out.replayed += 1;
                }
                out.acks.push(Ack {
                    session: p.session.clone(),
                    version: etag_version(header(&headers, "etag")).expect("a version ETag"),
                    decision_id: header(&headers, "x-decision-id").to_string(),
                    change: p.change.clone(),
                });
            }
            StatusCode::PRECONDITION_FAILED => out.stale += 1,
            other => panic!(
                "retry of {} answered {other}: {}",
                p.key,
                r.text().await.unwrap_or_default()
            ),
        }
    }
    out
}

/// Every event of a session, following the cursors.
async fn all_events(http: &Client, server: &Process, id: &str) -> Vec<Value> {
    let mut events = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let mut url = server.url(&format!("/v1/sessions/{id}/events?limit=1000"));
        if let Some(c) = &cursor {
            url.push_str(&format!("&cursor={c}"));
        }
        let (_, _, page) = get_json(http, &url).await;
        events.extend(page["items"].as_array().expect("items").iter().cloned());
        match page["next"].as_str() {
            Some(next) => cursor = Some(next.to_string()),
            None => return events,
        }
    }
}

fn strengths(decision: &Value) -> BTreeMap<String, f64> {
    decision["strengths"]
        .as_object()
        .expect("strengths")
        .iter()
        .map(|(k, v)| (k.clone(), v.as_f64().expect("a strength")))
        .collect()
}

/// `decision.selected` equal, strengths within [`STRENGTH_TOLERANCE`]; returns the largest
/// difference.
fn assert_same_decision(what: &str, got: &Value, want: &Value) -> f64 {
    assert_eq!(got["selected"], want["selected"], "{what}: selected");
    let (g, w) = (strengths(got), strengths(want));
    assert_eq!(
        g.keys().collect::<Vec<_>>(),
        w.keys().collect::<Vec<_>>(),
        "{what}: strengths of other options"
    );
    let mut max = 0.0f64;
    for (k, x) in &g {
        let d = (x - w[k]).abs();
        assert!(d <= STRENGTH_TOLERANCE, "{what}: σ({k}) {x} vs {}", w[k]);
        max = max.max(d);
    }
    max
}

/// The outcome of checking the recovered database.
#[derive(Debug, Default)]
struct Check {
    found: usize,
    lost: Vec<String>,
    events: usize,
    replayed: usize,
    max_strength_diff: f64,
}

/// Checks every session of `sessions` on the restarted `server` against `acks`.
async fn check(http: &Client, server: &Process, sessions: &[String], acks: &[Ack]) -> Check {
    let mut out = Check::default();
    for id in sessions {
        let events = all_events(http, server, id).await;
        out.events += events.len();
        for (i, e) in events.iter().enumerate() {
            assert_eq!(
                e["version"].as_i64(),
                Some(i as i64 + 1),
                "session {id}: versions are not contiguous 1..=N"
            );
            assert_eq!(e["kind"], if i == 0 { "created" } else { "changed" });
            assert_eq!(
                e["actor"],
                e["change"].get("actor").cloned().unwrap_or(Value::Null)
            );
        }
        let last = events.last().expect("a session has its creation event");

        // The current state is the last event's.
        let (_, headers, view) = get_json(http, &server.url(&format!("/v1/sessions/{id}"))).await;
        assert_eq!(view["version"], last["version"], "session {id}: version");
        assert_eq!(
            etag_version(header(&headers, "etag")),
            last["version"].as_i64()
        );
        let decision_id = last["decision"]["decision_id"].as_str().unwrap();
        assert_eq!(view["decision"]["decision_id"], decision_id);
        assert_eq!(header(&headers, "x-decision-id"), decision_id);
        let (_, _, decision) =
            get_json(http, &server.url(&format!("/v1/sessions/{id}/decision"))).await;
        assert_eq!(decision["version"], last["version"]);
        assert_eq!(decision["decision"]["decision_id"], decision_id);

        // Every acknowledgement is in the log at its version, as sent.
        for ack in acks.iter().filter(|a| &a.session == id) {
            let event = usize::try_from(ack.version - 1)
                .ok()
                .and_then(|i| events.get(i));
            match event {
                Some(e)
                    if e["decision"]["decision_id"] == ack.decision_id.as_str()
                        && e["change"] == ack.change =>
                {
                    out.found += 1
                }
                Some(e) => out.lost.push(format!(
                    "session {id} v{}: acknowledged {} with decision {}, logged {} with decision {}",
                    ack.version, ack.change, ack.decision_id, e["change"], e["decision"]["decision_id"]
                )),
                None => out.lost.push(format!(
                    "session {id} v{}: acknowledged {} with decision {}, but the log ends at v{}",
                    ack.version,
                    ack.change,
                    ack.decision_id,
                    events.len()
                )),
            }
        }

        // Snapshot = replay of the events on a fresh session.
        let creation = &events[0]["change"];
        let mut body = Map::new();
        body.insert("framework".into(), view["framework"].clone());
        for (from, to) in [
            ("activate", "active"),
            ("base_scores", "base_scores"),
            ("preferences", "preferences"),
            ("semantics", "semantics"),
            ("tie_policy", "tie_policy"),
            ("actor", "actor"),
        ] {
            if let Some(v) = creation.get(from) {
                body.insert(to.into(), v.clone());
            }
        }
        let r = http
            .post(server.url("/v1/sessions"))
            .json(&body)
            .send()
            .await
            .expect("replay: create");
        assert_eq!(r.status(), StatusCode::CREATED, "replay of {id}: create");
        let mut replay: Value = r.json().await.unwrap();
        let replay_id = replay["id"].as_str().unwrap().to_string();
        out.max_strength_diff = out.max_strength_diff.max(assert_same_decision(
            &format!("session {id} v1 replayed"),
            &replay["decision"],
            &events[0]["decision"],
        ));
        for e in &events[1..] {
            let v = e["version"].as_i64().unwrap();
            let r = http
                .patch(server.url(&format!("/v1/sessions/{replay_id}")))
                .header("if-match", format!("\"{}\"", v - 1))
                .json(&e["change"])
                .send()
                .await
                .expect("replay: change");
            let status = r.status();
            let text = r.text().await.unwrap();
            assert_eq!(status, StatusCode::OK, "replay of {id} v{v}: {text}");
            replay = serde_json::from_str(&text).unwrap();
            assert_eq!(replay["version"], v);
            out.max_strength_diff = out.max_strength_diff.max(assert_same_decision(
                &format!("session {id} v{v} replayed against its recorded decision"),
                &replay["decision"],
                &e["decision"],
            ));
        }
        for field in [
            "active",
            "explicit",
            "base_scores",
            "preferences",
            "semantics",
            "tie_policy",
            "added_arguments",
            "added_relations",
        ] {
            assert_eq!(
                replay[field], view[field],
                "session {id}: recovered {field} differs from the replay of its events"
            );
        }
        out.max_strength_diff = out.max_strength_diff.max(assert_same_decision(
            &format!("session {id}: recovered decision against the replay"),
            &view["decision"],
            &replay["decision"],
        ));
        out.replayed += events.len();
        let r = http
            .delete(server.url(&format!("/v1/sessions/{replay_id}")))
            .send()
            .await
            .expect("delete the replay");
        assert_eq!(r.status(), StatusCode::NO_CONTENT);
    }
    out
}

/// The creation body of session `i`, and its change as the creation event records it.
fn create_body(rng: &mut Pcg64, i: usize) -> (Value, Value) {
    let active = pick_distinct(rng, &PLAIN, 1 + i % 3);
    let mut body = json!({
        "framework": "frailty-repeat",
        "active": active,
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}},
        "actor": "tablet"
    });
    let mut change = json!({
        "activate": active,
        "preferences": body["preferences"].clone(),
        "actor": "tablet"
    });
    if i % 2 == 1 {
        let scores = json!({"CG1": base_score(rng), "r": base_score(rng)});
        body["base_scores"] = scores.clone();
        change["base_scores"] = scores;
    }
    (body, change)
}

#[tokio::test]
async fn acknowledged_changes_survive_kill_9_under_load() {
    let started = Instant::now();
    let seed = std::env::var("MUPQBAF_CRASH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_SEED);
    let mut rng = Pcg64::seed_from_u64(seed);
    let test_db = TestDb::new();
    let (dir, db) = (test_db.dir(), test_db.path());
    let http = Client::builder().timeout(REQUEST_TIMEOUT).build().unwrap();

    let mut server = Process::start(dir, db, &[]).await;
    let mut acks: Vec<Ack> = Vec::new();
    let mut sessions = Vec::new();
    for i in 0..SESSIONS {
        let (body, change) = create_body(&mut rng, i);
        let r = http
            .post(server.url("/v1/sessions"))
            .json(&body)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::CREATED);
        assert_eq!(header(r.headers(), "etag"), "\"1\"");
        let decision_id = header(r.headers(), "x-decision-id").to_string();
        let view: Value = r.json().await.unwrap();
        let id = view["id"].as_str().unwrap().to_string();
        acks.push(Ack {
            session: id.clone(),
            version: 1,
            decision_id,
            change,
        });
        sessions.push(id);
    }
    let mut known: Vec<Option<String>> = vec![Some("\"1\"".into()); SESSIONS];
    let mut events_before = SESSIONS;

    for cycle in 1..=CYCLES {
        let cycle_started = Instant::now();
        let shared = Arc::new(Traffic {
            base: server.url(""),
            sessions: sessions.clone(),
            stop: AtomicBool::new(false),
            acked: AtomicUsize::new(0),
        });
        let clients: Vec<_> = (0..CLIENTS)
            .map(|c| {
                tokio::spawn(client(
                    shared.clone(),
                    known.clone(),
                    Pcg64::seed_from_u64(seed ^ ((cycle as u64) << 32) ^ c as u64),
                    format!("{cycle}c{c}"),
                ))
            })
            .collect();
        let traffic = Duration::from_millis(rng.random_range(300..=800));
        tokio::time::sleep(traffic).await;
        while shared.acked.load(Ordering::SeqCst) < MIN_ACKS_PER_CYCLE {
            assert!(
                cycle_started.elapsed() < MIN_ACKS_TIMEOUT,
                "only {} change sets acknowledged in {MIN_ACKS_TIMEOUT:?}",
                shared.acked.load(Ordering::SeqCst)
            );
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        let traffic = cycle_started.elapsed();
        shared.stop.store(true, Ordering::SeqCst);
        server.kill();

        let mut cycle_acks = 0;
        let (mut stale, mut contended, mut in_flight, mut sent) = (0, 0, 0, 0);
        let mut transport_errors = Vec::new();
        let mut unexpected = Vec::new();
        let mut pending = Vec::new();
        for c in clients {
            let r = c.await.expect("a client task");
            cycle_acks += r.acks.len();
            acks.extend(r.acks);
            pending.extend(r.pending);
            stale += r.stale;
            contended += r.contended;
            in_flight += r.in_flight_at_kill;
            sent += r.sent;
            transport_errors.extend(r.transport_errors);
            unexpected.extend(r.unexpected);
        }
        assert!(
            transport_errors.is_empty(),
            "transport errors before the kill: {transport_errors:?}"
        );
        assert!(
            unexpected.is_empty(),
            "unexpected answers ({} of them; a 422 means a change set assumed valid was not): {:#?}",
            unexpected.len(),
            &unexpected[..unexpected.len().min(5)]
        );

        drop(server);
        server = Process::start(dir, db, &[]).await;
        let retried = retry(&http, &server, &pending).await;
        let retried_acks = retried.acks.len();
        acks.extend(retried.acks);
        let found = check(&http, &server, &sessions, &acks).await;
        // Every event is acknowledged exactly once: the requests in flight at the kill were
        // retried with their keys, so none is committed unanswered and none applied twice.
        let unanswered = found.events as i64 - (events_before + cycle_acks + retried_acks) as i64;
        println!(
            "cycle {cycle}: {traffic:?} of traffic, {sent} change sets sent, {cycle_acks} acknowledged \
             ({stale} stale If-Match, {contended} contended), {in_flight} in flight at the kill; \
             retried with their keys after the restart: {} answered their first outcome (committed \
             before the kill), {} applied now, {} stale; {} of {} acknowledged found \
             (creations included), {} lost, {unanswered} unanswered; {} events replayed, largest \
             strength difference {:e}; cycle took {:?}",
            retried.replayed,
            retried_acks - retried.replayed,
            retried.stale,
            found.found,
            acks.len(),
            found.lost.len(),
            found.replayed,
            found.max_strength_diff,
            cycle_started.elapsed()
        );
        assert!(
            found.lost.is_empty(),
            "{} acknowledged changes lost after kill -9: {:#?}",
            found.lost.len(),
            found.lost
        );
        assert_eq!(found.found, acks.len());
        assert_eq!(
            unanswered, 0,
            "{unanswered} events nobody was answered for after retrying the {in_flight} requests in flight"
        );
        events_before = found.events;
        for (s, id) in sessions.iter().enumerate() {
            let last = acks
                .iter()
                .filter(|a| &a.session == id)
                .map(|a| a.version)
                .max();
            known[s] = last.map(|v| format!("\"{v}\""));
        }
    }
    println!(
        "crash test: {} changes acknowledged over {CYCLES} kill -9 cycles (seed {seed}), all found, 0 lost, in {:?}",
        acks.len(),
        started.elapsed()
    );
}
