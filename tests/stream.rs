//! Live streams over SSE (issue 11, item 5) against a server on a random port with a real SQLite
//! file: two subscribers see the same events, `Last-Event-ID` resumes without a gap or a repeat,
//! the stream limit answers 503, erasure and shutdown end streams.

use std::time::Duration;

use mupqbaf::http::Config;
use reqwest::{Method, Response, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::Server;

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// A server that admits `max_streams` live streams, on a fresh database.
async fn start(max_streams: usize) -> Server {
    Server::builder()
        .config(|c| Config { max_streams, ..c })
        .start()
        .await
}

async fn session(s: &Server) -> String {
    session_with(s, json!({})).await
}

/// A frailty-repeat session in conflict, with `labels`.
async fn session_with(s: &Server, labels: Value) -> String {
    let body = json!({"framework": "frailty-repeat", "labels": labels, "preferences": {
        "caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}});
    let res = s.post("/v1/sessions", body).await;
    assert_eq!(res.status, StatusCode::CREATED);
    res.body["id"].as_str().unwrap().to_string()
}

async fn change(s: &Server, id: &str, change: Value) {
    let res = s.patch(&format!("/v1/sessions/{id}"), change).await;
    assert_eq!(res.status, StatusCode::OK, "{:?}", res.text);
}

/// `GET path`, resuming after `last_event_id` when given; the response as it streams.
async fn open(s: &Server, path: &str, last_event_id: Option<i64>) -> Response {
    let mut req = s.request(Method::GET, path);
    if let Some(v) = last_event_id {
        req = req.header("last-event-id", v.to_string());
    }
    req.send().await.unwrap()
}

async fn subscribe(s: &Server, id: &str, last_event_id: Option<i64>) -> Response {
    open(s, &format!("/v1/sessions/{id}/stream"), last_event_id).await
}

/// `GET /v1/stream?query`, resuming after `last_event_id` when given.
async fn ward_stream(s: &Server, query: &str, last_event_id: Option<i64>) -> Response {
    open(s, &format!("/v1/stream?{query}"), last_event_id).await
}

/// One parsed SSE event.
#[derive(Debug, Clone, PartialEq)]
struct SseEvent {
    id: Option<String>,
    event: String,
    data: Value,
}

/// Reads SSE events from a response, skipping comments (heartbeats).
struct Reader {
    res: Response,
    buf: String,
}

impl Reader {
    fn new(res: Response) -> Self {
        assert_eq!(res.status(), StatusCode::OK);
        assert!(
            res.headers()["content-type"]
                .to_str()
                .unwrap()
                .starts_with("text/event-stream")
        );
        Reader {
            res,
            buf: String::new(),
        }
    }

    async fn next(&mut self) -> Option<SseEvent> {
        loop {
            if let Some(end) = self.buf.find("\n\n") {
                let block: String = self.buf.drain(..end + 2).collect();
                let (mut id, mut event, mut data) = (None, "message".to_string(), String::new());
                for line in block.lines() {
                    if let Some(v) = line.strip_prefix("id:") {
                        id = Some(v.trim().to_string());
                    } else if let Some(v) = line.strip_prefix("event:") {
                        event = v.trim().to_string();
                    } else if let Some(v) = line.strip_prefix("data:") {
                        data.push_str(v.trim_start());
                    }
                }
                if data.is_empty() {
                    continue; // a comment line (heartbeat)
                }
                let data = serde_json::from_str(&data).expect("data is JSON");
                return Some(SseEvent { id, event, data });
            }
            let chunk = tokio::time::timeout(Duration::from_secs(10), self.res.chunk())
                .await
                .expect("an event within 10 s")
                .ok()??;
            self.buf.push_str(std::str::from_utf8(&chunk).unwrap());
        }
    }
}

fn observe(arg: &str) -> Value {
    json!({"activate": [arg], "actor": "robot-1"})
}

#[tokio::test]
async fn two_subscribers_see_every_change_once_in_order() {
    let s = start(8).await;
    let id = session(&s).await;
    let mut a = Reader::new(subscribe(&s, &id, None).await);
    let mut b = Reader::new(subscribe(&s, &id, None).await);
    for arg in ["T2", "T3", "T4"] {
        change(&s, &id, observe(arg)).await;
    }
    for reader in [&mut a, &mut b] {
        let mut versions = Vec::new();
        let mut previous: Option<(Value, Value)> = None;
        for _ in 0..3 {
            let e = reader.next().await.unwrap();
            // The change explanation is linked on the first change sent and on decision changes.
            let now = (
                e.data["decision"]["selected"].clone(),
                e.data["decision"]["status"].clone(),
            );
            let link = format!("/v1/sessions/{id}/events/{}/explanation", e.data["version"]);
            if previous.as_ref() != Some(&now) {
                assert_eq!(e.data["explanation"], link.as_str(), "{}", e.data);
            } else {
                assert!(e.data.get("explanation").is_none(), "{}", e.data);
            }
            previous = Some(now);
            assert_eq!(e.event, "change");
            assert_eq!(e.data["session_id"], id.as_str());
            assert_eq!(
                e.id.as_deref(),
                Some(e.data["version"].to_string().as_str())
            );
            assert!(e.data["decision"]["decision_id"].is_string(), "{}", e.data);
            assert!(
                e.data["description"].as_str().unwrap().contains("observed"),
                "{}",
                e.data
            );
            versions.push(e.data["version"].as_i64().unwrap());
        }
        assert_eq!(versions, [2, 3, 4]);
    }
    s.stop().await;
}

#[tokio::test]
async fn last_event_id_resumes_without_a_gap_or_a_repeat() {
    let s = start(8).await;
    let id = session(&s).await;
    let mut first = Reader::new(subscribe(&s, &id, None).await);
    change(&s, &id, observe("T2")).await;
    let got = first.next().await.unwrap();
    assert_eq!(got.id.as_deref(), Some("2"));
    drop(first); // the client goes away
    change(&s, &id, observe("T3")).await;
    change(&s, &id, observe("T4")).await;
    let mut again = Reader::new(subscribe(&s, &id, Some(2)).await);
    change(&s, &id, observe("T5")).await;
    let ids: Vec<String> = [
        again.next().await.unwrap(),
        again.next().await.unwrap(),
        again.next().await.unwrap(),
    ]
    .into_iter()
    .map(|e| e.id.unwrap())
    .collect();
    assert_eq!(ids, ["3", "4", "5"]);
    // From the start: the creation event too.
    let mut all = Reader::new(subscribe(&s, &id, Some(0)).await);
    let first = all.next().await.unwrap();
    assert_eq!(
        (first.id.as_deref(), first.data["kind"].as_str()),
        (Some("1"), Some("created"))
    );
    // A malformed Last-Event-ID is a 422 naming it.
    let bad = s
        .client()
        .get(s.url(&format!("/v1/sessions/{id}/stream")))
        .header("last-event-id", "yesterday")
        .send()
        .await
        .unwrap();
    assert_eq!(bad.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let p: Value = bad.json().await.unwrap();
    assert_eq!(p["field"], "Last-Event-ID");
    // An id from another history (ahead of the session, at 5) resumes from now, not from 99.
    let mut ahead = Reader::new(subscribe(&s, &id, Some(99)).await);
    change(&s, &id, observe("T6")).await;
    assert_eq!(ahead.next().await.unwrap().id.as_deref(), Some("6"));
    // Asked for in the query, a position ahead is a mistake: a 422 naming it.
    for (path, field) in [
        (
            format!("/v1/sessions/{id}/stream?after_version=7"),
            "after_version",
        ),
        (
            "/v1/stream?after_seq=9223372036854775807".to_string(),
            "after_seq",
        ),
    ] {
        let r = s.client().get(s.url(&path)).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY, "{path}");
        let p: Value = r.json().await.unwrap();
        assert_eq!(p["field"], field, "{p}");
    }
    let missing = s
        .client()
        .get(s.url("/v1/sessions/0190c0de-0000-7000-8000-000000000000/stream"))
        .send()
        .await
        .unwrap();
    assert_eq!(missing.status(), StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn streams_beyond_the_limit_are_refused_and_erasure_and_shutdown_end_them() {
    let mut s = start(2).await;
    let id = session(&s).await;
    let mut a = Reader::new(subscribe(&s, &id, None).await);
    let b = Reader::new(subscribe(&s, &id, None).await);
    let refused = subscribe(&s, &id, None).await;
    assert_eq!(refused.status(), StatusCode::SERVICE_UNAVAILABLE);
    assert!(refused.headers().contains_key("retry-after"));
    let p: Value = refused.json().await.unwrap();
    assert!(
        p["type"].as_str().unwrap().ends_with("/too-many-streams"),
        "{p}"
    );
    assert_eq!(p["limit"]["name"], "max_streams");
    // A closed stream frees its place.
    drop(b);
    let mut c = None;
    for _ in 0..50 {
        let res = subscribe(&s, &id, None).await;
        if res.status() == StatusCode::OK {
            c = Some(Reader::new(res));
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let mut c = c.expect("a place after a stream closed");
    // Ward streams count towards the same limit.
    let refused = ward_stream(&s, "", None).await;
    assert_eq!(refused.status(), StatusCode::SERVICE_UNAVAILABLE);
    // Erasing the session ends its streams with `deleted`.
    let del = s
        .client()
        .delete(s.url(&format!("/v1/sessions/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(del.status(), StatusCode::NO_CONTENT);
    // The erasure wakes them (a notice of its own), so they end now, not at the next change.
    for reader in [&mut a, &mut c] {
        let end = tokio::time::timeout(Duration::from_secs(5), reader.next())
            .await
            .expect("the stream ends within 5 s of the erasure")
            .expect("a last event");
        assert_eq!(end.event, "deleted", "{end:?}");
        assert!(
            reader.next().await.is_none(),
            "the stream ends after `deleted`"
        );
    }
    // Shutdown ends the open streams promptly, so the server stops without waiting for them.
    let other = session(&s).await;
    let mut d = Reader::new(subscribe(&s, &other, None).await);
    let mut w = Reader::new(ward_stream(&s, "", None).await);
    let started = std::time::Instant::now();
    s.begin_stop();
    for reader in [&mut d, &mut w] {
        let end = reader.next().await.expect("a last event");
        assert_eq!(end.event, "shutdown", "{end:?}");
    }
    tokio::time::timeout(Duration::from_secs(5), s.stop())
        .await
        .expect("the server stops within 5 s with streams open");
    assert!(started.elapsed() < Duration::from_secs(5));
}

/// The `(session, version)` of a ward stream's `change` event, checking its `id` is its `seq`.
fn change_of(e: &SseEvent) -> (String, i64) {
    assert_eq!(e.event, "change", "{e:?}");
    assert_eq!(
        e.id.as_deref(),
        Some(e.data["seq"].to_string().as_str()),
        "{e:?}"
    );
    assert!(e.data["decision"]["decision_id"].is_string(), "{e:?}");
    assert!(e.data["description"].is_string(), "{e:?}");
    assert_eq!(e.data["framework"], "frailty-repeat");
    (
        e.data["session_id"].as_str().unwrap().to_string(),
        e.data["version"].as_i64().unwrap(),
    )
}

#[tokio::test]
async fn the_ward_stream_sends_every_matching_change_in_log_order() {
    let s = start(8).await;
    let in_3b = session_with(&s, json!({"room": "3B"})).await;
    let in_4a = session_with(&s, json!({"room": "4A"})).await;
    let mut all = Reader::new(ward_stream(&s, "", None).await);
    let mut ward = Reader::new(ward_stream(&s, "label=room%3D3B", None).await);
    let mut ties = Reader::new(ward_stream(&s, "status=tie&framework=frailty-repeat", None).await);
    change(&s, &in_4a, observe("T2")).await;
    change(&s, &in_3b, observe("T2")).await;
    // Moving the session out of room 3B is told to the ward (its labels before the change
    // matched); its next change is not.
    change(&s, &in_3b, json!({"labels": {"room": "4A"}})).await;
    change(&s, &in_3b, observe("T3")).await;
    let in_3b_again = session_with(&s, json!({"room": "3B"})).await;

    let mut seen = Vec::new();
    let mut last_seq = 0;
    for _ in 0..5 {
        let e = all.next().await.unwrap();
        let seq = e.data["seq"].as_i64().unwrap();
        assert!(
            seq > last_seq,
            "sequence numbers increase: {seq} after {last_seq}"
        );
        last_seq = seq;
        seen.push(change_of(&e));
    }
    assert_eq!(
        seen,
        [
            (in_4a.clone(), 2),
            (in_3b.clone(), 2),
            (in_3b.clone(), 3),
            (in_3b.clone(), 4),
            (in_3b_again.clone(), 1)
        ]
    );
    let mut room = Vec::new();
    for _ in 0..3 {
        room.push(change_of(&ward.next().await.unwrap()));
    }
    assert_eq!(
        room,
        [(in_3b.clone(), 2), (in_3b.clone(), 3), (in_3b_again, 1)]
    );
    // Observing T2 in a conflict: the event's decision is what `status` matched.
    let tie = ties.next().await.unwrap();
    assert_eq!(tie.data["decision"]["status"], "tie", "{tie:?}");
    // An erasure is told to every stream of its framework (its labels are gone with it).
    let del = s
        .client()
        .delete(s.url(&format!("/v1/sessions/{in_4a}")))
        .send()
        .await
        .unwrap();
    assert_eq!(del.status(), StatusCode::NO_CONTENT);
    let erased = ward.next().await.unwrap();
    assert_eq!(erased.event, "erased", "{erased:?}");
    assert_eq!(erased.data["session_id"], in_4a.as_str());
    assert!(erased.data["seq"].as_i64().unwrap() > last_seq);
    // Filters follow the list's rules: a broken one is a 422 naming it.
    for (query, field) in [
        ("label=room", "label"),
        ("status=maybe", "status"),
        ("after_seq=-1", "after_seq"),
    ] {
        let res = ward_stream(&s, query, None).await;
        assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY, "{query}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["field"], field, "{query}");
    }
    // A change has no "updated" range to filter on: the parameter is refused, not ignored.
    let unknown = ward_stream(&s, "updated_after=2026-01-01T00:00:00Z", None).await;
    assert_eq!(unknown.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let p: Value = unknown.json().await.unwrap();
    assert!(
        p["detail"].as_str().unwrap().contains("updated_after"),
        "{p}"
    );
    s.stop().await;
}

#[tokio::test]
async fn the_ward_stream_resumes_across_a_restart_without_a_gap_or_a_repeat() {
    let s = start(8).await;
    let a = session(&s).await;
    let b = session(&s).await;
    let mut first = Reader::new(ward_stream(&s, "", Some(0)).await);
    // From 0: the whole log so far, creations included.
    let created: Vec<_> = [first.next().await.unwrap(), first.next().await.unwrap()]
        .iter()
        .map(change_of)
        .collect();
    assert_eq!(created, [(a.clone(), 1), (b.clone(), 1)]);
    change(&s, &a, observe("T2")).await;
    let got = first.next().await.unwrap();
    assert_eq!(change_of(&got), (a.clone(), 2));
    let resume_at: i64 = got.id.unwrap().parse().unwrap();
    drop(first);
    // Changes while the client is away, an erasure, and a restart of the server.
    change(&s, &b, observe("T2")).await;
    change(&s, &a, observe("T3")).await;
    let s = s.restart().await;
    change(&s, &b, observe("T3")).await;
    let c = session(&s).await;
    s.client()
        .delete(s.url(&format!("/v1/sessions/{c}")))
        .send()
        .await
        .unwrap();
    change(&s, &a, observe("T4")).await;
    let mut again = Reader::new(ward_stream(&s, "", Some(resume_at)).await);
    let mut got = Vec::new();
    let mut seqs = vec![resume_at];
    for _ in 0..5 {
        let e = again.next().await.unwrap();
        seqs.push(e.data["seq"].as_i64().unwrap());
        got.push(match e.event.as_str() {
            "erased" => (
                format!("erased {}", e.data["session_id"].as_str().unwrap()),
                0,
            ),
            _ => change_of(&e),
        });
    }
    // c's creation went with c; its erasure has its place in the log.
    assert_eq!(
        got,
        [
            (b.clone(), 2),
            (a.clone(), 3),
            (b.clone(), 3),
            (format!("erased {c}"), 0),
            (a.clone(), 4)
        ]
    );
    assert!(seqs.windows(2).all(|w| w[0] < w[1]), "{seqs:?}");
    s.stop().await;
}

#[tokio::test]
async fn session_and_ward_streams_carry_a_migration_in_words() {
    let s = start(8).await;
    let id = session_with(&s, json!({"room": "7C"})).await;
    let mut one = Reader::new(subscribe(&s, &id, None).await);
    let mut ward = Reader::new(ward_stream(&s, "label=room%3D7C", None).await);
    // Revision 2 of the built-in: another name, the same arguments.
    let mut spec = s.get("/v1/frameworks/frailty-repeat").await.body;
    for view_only in ["builtin", "created_at", "revision"] {
        spec.as_object_mut().unwrap().remove(view_only);
    }
    spec["name"] = json!("Repeat a test? (ward 7)");
    assert_eq!(s.post("/v1/frameworks", spec).await.body["revision"], 2);
    let m = s
        .post(
            &format!("/v1/sessions/{id}/migrate"),
            json!({"revision": 2}),
        )
        .await;
    assert_eq!(m.status, StatusCode::OK, "{}", m.text);
    for reader in [&mut one, &mut ward] {
        let e = reader.next().await.unwrap();
        assert_eq!(e.data["session_id"], id.as_str());
        assert_eq!(e.data["version"], 2);
        assert_eq!(e.data["kind"], "migrated", "{}", e.data);
        assert_eq!(
            e.data["migration"],
            json!({"from": 1, "to": 2, "deactivated": []})
        );
        let words = e.data["description"].as_str().unwrap();
        assert!(words.contains("framework revised r1 → r2"), "{words}");
    }
    s.stop().await;
}
