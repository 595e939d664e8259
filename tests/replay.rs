//! Replays of keyed session writes (issue 22, item 3): the record keeps the status, the headers
//! and the version the write produced, not the body; a retry rebuilds the body from the log and
//! must answer the first response byte for byte, whether the session has moved on since, has
//! checkpointed, or the server restarted with a cold cache. Records written by earlier releases
//! (body stored, no version) replay as stored. On both backends.

use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

async fn keyed(s: &Server, method: Method, path: &str, body: &Value, key: &str) -> Reply {
    let key = format!("\"{key}\"");
    s.send_with(
        method,
        path,
        Some(body.clone()),
        &[("idempotency-key", key.as_str())],
    )
    .await
}

/// What a replay must repeat: status, the headers the write set, and the body's bytes.
fn answer(r: &Reply) -> (StatusCode, String, String, String, String, String) {
    (
        r.status,
        r.header("etag").to_string(),
        r.header("x-decision-id").to_string(),
        r.header("location").to_string(),
        r.header("content-type").to_string(),
        r.text.clone(),
    )
}

/// `n` arguments (`{prefix}0` …) attacking CG1 and supporting each other in a chain.
fn growth(prefix: &str, n: usize) -> Value {
    let arguments: Vec<Value> = (0..n)
        .map(|i| json!({"id": format!("{prefix}{i}"), "owner": "caregiver", "base_score": 0.3}))
        .collect();
    let mut relations: Vec<Value> = (0..n)
        .map(|i| json!({"type": "attack", "from": format!("{prefix}{i}"), "to": "CG1"}))
        .collect();
    relations.extend((1..n).map(|i| {
        json!({"type": "support", "from": format!("{prefix}{i}"), "to": format!("{prefix}{}", i - 1)})
    }));
    json!({"add_arguments": arguments, "add_relations": relations, "actor": "robot-1"})
}

/// A first keyed request: how to send it again, and its answer.
type First = (Method, String, Value, &'static str, Reply);

/// Every request of `firsts` sent again answers its first answer, marked as a replay.
async fn replays_match(s: &Server, firsts: &[First]) {
    for (method, path, body, key, first) in firsts {
        let again = keyed(s, method.clone(), path, body, key).await;
        assert!(again.replayed(), "{key}: {}", again.text);
        assert_eq!(answer(&again), answer(first), "{key}");
    }
}

#[tokio::test]
async fn a_replay_rebuilds_the_first_answer_byte_for_byte() {
    let s = Server::start().await;
    let create = json!({"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"}}, "labels": {"room": "12"}});
    let created = keyed(&s, Method::POST, "/v1/sessions", &create, "create").await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");

    let grow = growth("A", 300);
    let grown = keyed(&s, Method::PATCH, &path, &grow, "grow").await;
    assert_eq!(grown.status, StatusCode::OK, "{}", grown.text);
    let small = json!({"base_scores": {"CG1": 0.625}, "labels": {"bed": "3"}});
    let changed = keyed(&s, Method::PATCH, &path, &small, "small").await;
    assert_eq!(changed.body["version"], 3, "{}", changed.text);
    let mut firsts: Vec<First> = vec![
        (
            Method::POST,
            "/v1/sessions".to_string(),
            create,
            "create",
            created,
        ),
        (Method::PATCH, path.clone(), grow, "grow", grown),
        (Method::PATCH, path.clone(), small, "small", changed),
    ];

    // The session moves on: unkeyed changes, and one heavy enough to write a checkpoint.
    for i in 0..20 {
        let r = s
            .patch(&path, json!({"base_scores": {"CG2": 0.01 * f64::from(i)}}))
            .await;
        assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    }
    let r = s.patch(&path, growth("B", 600)).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    // The last write is keyed too: its replay is of the version the session is at.
    let last = json!({"deactivate": ["CG4"]});
    let at_head = keyed(&s, Method::PATCH, &path, &last, "last").await;
    assert_eq!(at_head.body["version"], 25, "{}", at_head.text);
    firsts.push((Method::PATCH, path.clone(), last, "last", at_head));

    replays_match(&s, &firsts).await;
    // A cold cache: every body is rebuilt from the log (checkpoint, then events).
    let s = s.restart().await;
    replays_match(&s, &firsts).await;
    // Nothing was applied twice.
    assert_eq!(s.get(&path).await.body["version"], 25);
    s.stop().await;
}

#[tokio::test]
async fn a_record_with_its_body_stored_replays_as_stored() {
    let s = Server::start().await;
    let created = s
        .post("/v1/sessions", json!({"framework": "frailty-repeat"}))
        .await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let change = json!({"activate": ["T3"]});
    let first = keyed(&s, Method::PATCH, &path, &change, "old").await;
    assert_eq!(first.status, StatusCode::OK, "{}", first.text);
    // What an earlier release stored: the whole body, and no version to rebuild it from. The
    // same view, pretty-printed, so the replay shows which bytes it served.
    let stored = serde_json::to_string_pretty(&first.body).unwrap();
    let hex: String = stored.bytes().map(|b| format!("{b:02x}")).collect();
    let blob = if s.db().is_postgres() {
        format!("decode('{hex}', 'hex')")
    } else {
        format!("X'{hex}'")
    };
    let headers = json!([
        ["etag", first.header("etag")],
        ["x-decision-id", first.header("x-decision-id")],
        ["content-type", "application/json"]
    ]);
    let sql = format!(
        "UPDATE idempotency SET body = {blob}, headers = '{headers}', body_version = NULL \
         WHERE key = 'old'"
    );
    // `execute` takes the statement for the test's whole life.
    s.db().execute(Box::leak(sql.into_boxed_str())).await;
    let again = keyed(&s, Method::PATCH, &path, &change, "old").await;
    assert!(again.replayed());
    assert_eq!(again.text, stored);
    assert_eq!(
        (
            again.status,
            again.header("etag"),
            again.header("x-decision-id")
        ),
        (
            first.status,
            first.header("etag"),
            first.header("x-decision-id")
        )
    );
    s.stop().await;
}
