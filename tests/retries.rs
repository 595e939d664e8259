//! Safe retries against the real server (127.0.0.1:0, a temporary SQLite file): `Idempotency-Key`
//! on session creation and change sets (a replay answers the first outcome and writes nothing,
//! another request with the key is a 422, a key in flight a 409, an expired key applies again,
//! keys are per API key), and a change that is committing when the request timeout passes answers
//! its real outcome instead of a 503. Every response is checked against the OpenAPI document.

use std::sync::Arc;
use std::time::Duration;

use async_trait::async_trait;
use mupqbaf::app::session::Event;
use mupqbaf::app::store::{
    Append, Commit, Delete, Erasing, ErasureRecord, EventWindow, FrameworkRecord, IdempotencyKey,
    Insert, ListCursor, PastDecision, Remember, Remembered, SessionRecord, SessionStore,
    SessionSummaryRecord, StoreError,
};
use mupqbaf::http::Config;
use reqwest::{Method, StatusCode};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// A request: method, path, body, and headers (`Idempotency-Key`, `If-Match`, `Authorization`).
struct Req<'a> {
    method: Method,
    path: &'a str,
    body: Option<Value>,
    headers: Vec<(&'a str, String)>,
}

impl<'a> Req<'a> {
    fn new(method: Method, path: &'a str, body: Option<Value>) -> Self {
        Self {
            method,
            path,
            body,
            headers: Vec::new(),
        }
    }

    fn key(mut self, key: &str) -> Self {
        self.headers.push(("idempotency-key", format!("\"{key}\"")));
        self
    }

    fn header(mut self, name: &'a str, value: &str) -> Self {
        self.headers.push((name, value.to_string()));
        self
    }
}

/// Sends `r`; the reply must conform to the OpenAPI document.
async fn send(s: &Server, r: Req<'_>) -> Reply {
    let headers: Vec<(&str, &str)> = r.headers.iter().map(|(n, v)| (*n, v.as_str())).collect();
    s.send_with(r.method, r.path, r.body, &headers).await
}

/// How many events the session's log holds.
async fn events(s: &Server, id: &str) -> usize {
    let r = s.get(&format!("/v1/sessions/{id}/events")).await;
    r.body["items"].as_array().unwrap().len()
}

fn create_body() -> Value {
    json!({"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3"],
           "preferences": {"caregiver": {"r": "+", "not_r": "-"}}})
}

fn create(key: &str) -> Req<'_> {
    Req::new(Method::POST, "/v1/sessions", Some(create_body())).key(key)
}

fn patch<'a>(path: &'a str, body: Value) -> Req<'a> {
    Req::new(Method::PATCH, path, Some(body))
}

/// Status, body and the headers a replay must repeat.
fn outcome(r: &Reply) -> (StatusCode, &str, &str, &str, &str) {
    (
        r.status,
        r.header("etag"),
        r.header("x-decision-id"),
        r.header("location"),
        r.text.as_str(),
    )
}

#[tokio::test]
async fn a_retry_answers_the_first_outcome_and_writes_nothing() {
    let s = Server::start().await;
    let first = send(&s, create("create-1")).await;
    assert_eq!(first.status, StatusCode::CREATED, "{}", first.text);
    assert!(!first.replayed());
    let again = send(&s, create("create-1")).await;
    assert!(again.replayed());
    assert_eq!(outcome(&again), outcome(&first));
    assert_eq!(again.header("content-type"), "application/json");
    // One session, not two.
    let list = s.get("/v1/sessions").await;
    assert_eq!(list.body["items"].as_array().unwrap().len(), 1);

    let id = first.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    let change = json!({"activate": ["T3"], "actor": "robot-1"});
    let applied = send(
        &s,
        patch(&path, change.clone())
            .key("change-1")
            .header("if-match", "\"1\""),
    )
    .await;
    assert_eq!(applied.status, StatusCode::OK, "{}", applied.text);
    assert_eq!(applied.body["version"], 2);
    // The retry, even with its now stale If-Match, answers the first outcome (not a 412) ...
    let retried = send(
        &s,
        patch(&path, change)
            .key("change-1")
            .header("if-match", "\"1\""),
    )
    .await;
    assert!(retried.replayed());
    assert_eq!(outcome(&retried), outcome(&applied));
    assert_eq!(retried.header("etag"), "\"2\"");
    // ... and the version does not move, no event is written.
    let now = s.get(&path).await;
    assert_eq!(now.body["version"], 2);
    assert_eq!(events(&s, &id).await, 2);
    // Deleting the session forgets the answers about it: its creation's key makes a new one.
    let deleted = send(&s, Req::new(Method::DELETE, &path, None)).await;
    assert_eq!(deleted.status, StatusCode::NO_CONTENT);
    let anew = send(&s, create("create-1")).await;
    assert_eq!(anew.status, StatusCode::CREATED);
    assert!(!anew.replayed());
    assert_ne!(anew.body["id"], first.body["id"]);
    s.stop().await;
}

#[tokio::test]
async fn another_request_with_a_key_is_refused_and_failures_are_not_remembered() {
    let s = Server::start().await;
    let created = send(&s, create("k")).await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    let r = send(&s, patch(&path, json!({"activate": ["T3"]})).key("k1")).await;
    assert_eq!(r.status, StatusCode::OK);
    // The same key with another body, or another If-Match: 422 naming the header, nothing written.
    for req in [
        patch(&path, json!({"activate": ["T2"]})).key("k1"),
        patch(&path, json!({"activate": ["T3"]}))
            .key("k1")
            .header("if-match", "\"2\""),
    ] {
        let r = send(&s, req).await;
        assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
        assert!(
            r.body["type"]
                .as_str()
                .unwrap()
                .ends_with("/idempotency-key-reused")
        );
        assert_eq!(r.body["field"], "Idempotency-Key");
    }
    assert_eq!(s.get(&path).await.body["version"], 2);
    // A create's key is not a change set's: the same key string on the collection is another key.
    let other = send(&s, create("k1")).await;
    assert_eq!(other.status, StatusCode::CREATED);
    assert!(!other.replayed());
    // A refusal is not remembered: after fixing the precondition the same key applies.
    let stale = send(
        &s,
        patch(&path, json!({"activate": ["T2"]}))
            .key("k2")
            .header("if-match", "\"1\""),
    )
    .await;
    assert_eq!(stale.status, StatusCode::PRECONDITION_FAILED);
    let invalid = send(&s, patch(&path, json!({"activate": ["nope"]})).key("k3")).await;
    assert_eq!(invalid.status, StatusCode::UNPROCESSABLE_ENTITY);
    let again = send(&s, patch(&path, json!({"activate": ["nope"]})).key("k3")).await;
    assert_eq!(again.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(!again.replayed());
    assert_eq!(s.get(&path).await.body["version"], 2);
    // Malformed keys: 400 naming the header, nothing written.
    for bad in ["\"\"", "\"open", "a b", &format!("\"{}\"", "x".repeat(256))] {
        let r = send(
            &s,
            patch(&path, json!({"activate": ["T2"]})).header("idempotency-key", bad),
        )
        .await;
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{bad}: {}", r.text);
        assert!(
            r.body["type"]
                .as_str()
                .unwrap()
                .ends_with("/invalid-idempotency-key")
        );
        assert_eq!(r.body["field"], "Idempotency-Key");
    }
    // A bare token is accepted too.
    let bare = send(
        &s,
        patch(&path, json!({"activate": ["T2"]})).header("idempotency-key", "bare-1"),
    )
    .await;
    assert_eq!(bare.status, StatusCode::OK);
    assert_eq!(events(&s, &id).await, 3);
    s.stop().await;
}

#[tokio::test]
async fn an_expired_key_is_applied_again() {
    let s = Server::builder()
        .config(|c| Config {
            idempotency_ttl: Duration::from_secs(1),
            ..c
        })
        .start()
        .await;
    let created = send(&s, create("c")).await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    let change = || json!({"base_scores": {"CG1": 0.9}});
    assert_eq!(
        send(&s, patch(&path, change()).key("k")).await.body["version"],
        2
    );
    assert!(send(&s, patch(&path, change()).key("k")).await.replayed());
    tokio::time::sleep(Duration::from_millis(1100)).await;
    let later = send(&s, patch(&path, change()).key("k")).await;
    assert_eq!(later.status, StatusCode::OK);
    assert!(!later.replayed());
    assert_eq!(later.body["version"], 3);
    assert_eq!(events(&s, &id).await, 3);
    s.stop().await;
}

fn keys_file(dir: &std::path::Path) -> std::path::PathBuf {
    let list: Vec<Value> = [("robot-1", "key-one"), ("robot-2", "key-two")]
        .iter()
        .map(|(name, key)| {
            let digest: String = Sha256::digest(key.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            json!({"name": name, "role": "clinician", "key_sha256": digest})
        })
        .collect();
    let path = dir.join("keys.json");
    std::fs::write(&path, serde_json::to_string(&list).unwrap()).unwrap();
    path
}

#[tokio::test]
async fn keys_are_each_callers_own() {
    let keys_dir = tempfile::tempdir().unwrap();
    let keys = keys_file(keys_dir.path());
    let s = Server::builder()
        .config(|c| Config {
            api_keys: Some(keys),
            ..c
        })
        .start()
        .await;
    let one = send(&s, create("same").header("authorization", "Bearer key-one")).await;
    assert_eq!(one.status, StatusCode::CREATED, "{}", one.text);
    // Another caller with the same key and body gets its own session, not the first's answer.
    let two = send(&s, create("same").header("authorization", "Bearer key-two")).await;
    assert_eq!(two.status, StatusCode::CREATED);
    assert!(!two.replayed());
    assert_ne!(one.body["id"], two.body["id"]);
    let again = send(&s, create("same").header("authorization", "Bearer key-one")).await;
    assert!(again.replayed());
    assert_eq!(again.body["id"], one.body["id"]);
    let list = send(
        &s,
        Req::new(Method::GET, "/v1/sessions", None).header("authorization", "Bearer key-one"),
    )
    .await;
    assert_eq!(list.body["items"].as_array().unwrap().len(), 2);
    s.stop().await;
}

/// The SQLite store with appends that take `delay` before they are queued for the commit.
struct SlowCommit {
    inner: Arc<dyn SessionStore>,
    delay: Duration,
}

#[async_trait]
impl SessionStore for SlowCommit {
    async fn ping(&self) -> Result<(), StoreError> {
        self.inner.ping().await
    }
    async fn close(&self) {
        self.inner.close().await
    }
    fn exclusive(&self) -> bool {
        self.inner.exclusive()
    }
    async fn ensure_frameworks(&self, f: &[FrameworkRecord]) -> Result<(), StoreError> {
        self.inner.ensure_frameworks(f).await
    }
    async fn insert_framework(
        &self,
        f: &FrameworkRecord,
        r: Option<&Remember>,
    ) -> Result<Insert, StoreError> {
        self.inner.insert_framework(f, r).await
    }
    async fn framework(&self, id: &str) -> Result<Option<FrameworkRecord>, StoreError> {
        self.inner.framework(id).await
    }
    async fn framework_at(
        &self,
        id: &str,
        revision: i64,
    ) -> Result<Option<FrameworkRecord>, StoreError> {
        self.inner.framework_at(id, revision).await
    }
    async fn framework_revisions(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError> {
        self.inner.framework_revisions(id, after, limit).await
    }
    async fn frameworks(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError> {
        self.inner.frameworks(after, limit).await
    }
    async fn create(
        &self,
        s: &SessionRecord,
        e: &Event,
        r: Option<&Remember>,
    ) -> Result<Append, StoreError> {
        self.inner.create(s, e, r).await
    }
    async fn recall(
        &self,
        key: &IdempotencyKey,
        before: i64,
    ) -> Result<Option<Remembered>, StoreError> {
        self.inner.recall(key, before).await
    }
    async fn load(&self, id: &str) -> Result<Option<SessionRecord>, StoreError> {
        self.inner.load(id).await
    }
    async fn version(&self, id: &str) -> Result<Option<i64>, StoreError> {
        self.inner.version(id).await
    }
    async fn append(&self, id: &str, v: i64, c: Commit) -> Result<Append, StoreError> {
        tokio::time::sleep(self.delay).await;
        self.inner.append(id, v, c).await
    }
    async fn delete(&self, id: &str, v: Option<i64>, by: &Erasing) -> Result<Delete, StoreError> {
        self.inner.delete(id, v, by).await
    }
    async fn erasures(
        &self,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<ErasureRecord>, StoreError> {
        self.inner.erasures(before, limit).await
    }
    async fn events_in(
        &self,
        id: &str,
        w: EventWindow,
        limit: u32,
    ) -> Result<Option<Vec<Event>>, StoreError> {
        self.inner.events_in(id, w, limit).await
    }
    async fn past_decision(&self, d: &str) -> Result<Option<PastDecision>, StoreError> {
        self.inner.past_decision(d).await
    }
    async fn last_seq(&self) -> Result<i64, StoreError> {
        self.inner.last_seq().await
    }
    async fn log_after(
        &self,
        after: i64,
        f: &mupqbaf::app::store::LogFilter,
        limit: u32,
    ) -> Result<Vec<mupqbaf::app::store::LogEntry>, StoreError> {
        self.inner.log_after(after, f, limit).await
    }
    async fn create_interaction(
        &self,
        i: &mupqbaf::app::store::InteractionRecord,
        sessions: &[(SessionRecord, Event)],
        e: &mupqbaf::app::store::InteractionEvent,
        r: Option<&Remember>,
    ) -> Result<Append, StoreError> {
        self.inner.create_interaction(i, sessions, e, r).await
    }
    async fn interaction(
        &self,
        id: &str,
    ) -> Result<Option<mupqbaf::app::store::InteractionRecord>, StoreError> {
        self.inner.interaction(id).await
    }
    async fn interaction_of(
        &self,
        session_id: &str,
    ) -> Result<Option<mupqbaf::app::store::InteractionRecord>, StoreError> {
        self.inner.interaction_of(session_id).await
    }
    async fn append_interaction(
        &self,
        id: &str,
        expected: i64,
        e: &mupqbaf::app::store::InteractionEvent,
        sessions: &[mupqbaf::app::store::SessionAppend],
        r: Option<&Remember>,
    ) -> Result<mupqbaf::app::store::InteractionAppend, StoreError> {
        self.inner
            .append_interaction(id, expected, e, sessions, r)
            .await
    }
    async fn interactions(
        &self,
        labels: &[(String, String)],
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<mupqbaf::app::store::InteractionRecord>, StoreError> {
        self.inner.interactions(labels, after, limit).await
    }
    async fn interaction_events(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Option<Vec<mupqbaf::app::store::InteractionEvent>>, StoreError> {
        self.inner.interaction_events(id, after, limit).await
    }
    async fn delete_interaction(
        &self,
        id: &str,
        expected: Option<i64>,
        by: &Erasing,
    ) -> Result<Delete, StoreError> {
        self.inner.delete_interaction(id, expected, by).await
    }
    async fn list(
        &self,
        f: &mupqbaf::app::store::SessionFilter,
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<SessionSummaryRecord>, StoreError> {
        self.inner.list(f, after, limit).await
    }
    async fn events(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Option<Vec<Event>>, StoreError> {
        self.inner.events(id, after, limit).await
    }
}

fn slow(delay: Duration) -> impl FnOnce(Arc<dyn SessionStore>) -> Arc<dyn SessionStore> {
    move |inner| Arc::new(SlowCommit { inner, delay })
}

#[tokio::test]
async fn a_key_in_flight_is_a_409_and_its_retry_then_replays() {
    let s = Arc::new(
        Server::builder()
            .store(slow(Duration::from_millis(600)))
            .start()
            .await,
    );
    let created = send(&s, create("c")).await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    let first = {
        let (s, path) = (s.clone(), path.clone());
        tokio::spawn(async move {
            send(&s, patch(&path, json!({"activate": ["T3"]})).key("slow"))
                .await
                .status
        })
    };
    tokio::time::sleep(Duration::from_millis(200)).await;
    let concurrent = send(&s, patch(&path, json!({"activate": ["T3"]})).key("slow")).await;
    assert_eq!(
        concurrent.status,
        StatusCode::CONFLICT,
        "{}",
        concurrent.text
    );
    assert!(
        concurrent.body["type"]
            .as_str()
            .unwrap()
            .ends_with("/idempotency-key-in-flight")
    );
    assert_eq!(first.await.unwrap(), StatusCode::OK);
    let retry = send(&s, patch(&path, json!({"activate": ["T3"]})).key("slow")).await;
    assert!(retry.replayed());
    assert_eq!(retry.body["version"], 2);
    assert_eq!(events(&s, &id).await, 2);
}

#[tokio::test]
async fn a_change_committing_past_the_timeout_answers_its_real_outcome() {
    let s = Server::builder()
        .config(|c| Config {
            request_timeout: Duration::from_millis(300),
            ..c
        })
        .store(slow(Duration::from_millis(900)))
        .start()
        .await;
    let created = send(
        &s,
        Req::new(Method::POST, "/v1/sessions", Some(create_body())),
    )
    .await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    // The append takes 900 ms, past the 300 ms timeout: the change was handed to the commit, so
    // the answer is its outcome, not a 503 for a change that is then committed anyway.
    let r = send(&s, patch(&path, json!({"activate": ["T3"]}))).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["version"], 2);
    assert_eq!(s.get(&path).await.body["version"], 2);
    assert_eq!(events(&s, &id).await, 2);
    s.stop().await;
}

#[tokio::test]
async fn a_framework_created_with_a_key_answers_its_retry_not_409() {
    let s = Server::start().await;
    let spec = json!({"id": "tiny", "name": "Tiny", "options": [{"id": "a"}, {"id": "b"}]});
    let create = |key: &str| Req::new(Method::POST, "/v1/frameworks", Some(spec.clone())).key(key);
    let first = send(&s, create("fw-1")).await;
    assert_eq!(first.status, StatusCode::CREATED, "{}", first.text);
    assert_eq!(first.header("location"), "/v1/frameworks/tiny");
    let again = send(&s, create("fw-1")).await;
    assert!(again.replayed());
    assert_eq!(outcome(&again), outcome(&first));
    // Without the key (or with another), the same body is the latest revision already: 200,
    // nothing written.
    let other = send(&s, create("fw-2")).await;
    assert_eq!(other.status, StatusCode::OK, "{}", other.text);
    assert_eq!(other.body["revision"], 1);
    assert!(!other.replayed());
    s.stop().await;
}
