//! The audit trail for people, over HTTP against the real server (a temporary SQLite file): the
//! event log in either order within version windows with stable cursors and a line in words per
//! event, past decisions found by id and explained bit for bit as they were served, and erasures
//! that remove a session with its log and leave a record. Every response is checked against the
//! committed OpenAPI document.

use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// Creates a session and returns its id (201 asserted).
async fn create(s: &Server, body: Value) -> String {
    let r = s.post("/v1/sessions", body).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    r.body["id"].as_str().unwrap().to_string()
}

/// Applies a change set (200 asserted).
async fn change(s: &Server, id: &str, body: Value) -> Reply {
    let r = s.patch(&format!("/v1/sessions/{id}"), body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    r
}

/// The versions of an event page's items.
fn versions(r: &Reply) -> Vec<i64> {
    r.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["version"].as_i64().unwrap())
        .collect()
}

/// The current-state decision, explained with counterfactuals and plain.
async fn record(s: &Server, id: &str) -> (Value, Value) {
    let r = s
        .get(&format!("/v1/sessions/{id}/decision?counterfactuals=true"))
        .await;
    assert_eq!(r.status, StatusCode::OK);
    let plain = s.get(&format!("/v1/sessions/{id}/decision")).await;
    (r.body, plain.body)
}

fn example1() -> Value {
    json!({
        "framework": "frailty-repeat",
        "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}},
        "actor": "tablet"
    })
}

/// Every version visited by following `next` from `first` (a path with its query).
async fn walk(s: &Server, first: &str) -> Vec<Vec<i64>> {
    let mut pages = Vec::new();
    let mut r = s.get(first).await;
    loop {
        assert_eq!(r.status, StatusCode::OK, "{}", r.text);
        pages.push(versions(&r));
        match r.body["next"].as_str() {
            Some(next) => r = s.get(&format!("{first}&cursor={next}")).await,
            None => return pages,
        }
    }
}

#[tokio::test]
async fn events_in_either_order_within_windows_with_lines_in_words() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let id = create(&s, example1()).await;
    change(&s, &id, json!({"activate": ["T3"]})).await;
    change(&s, &id, json!({"base_scores": {"T1": 0.8}})).await;
    change(
        &s,
        &id,
        json!({"base_scores": {"T1": 0.25}, "deactivate": ["CG5"]}),
    )
    .await;
    change(
        &s,
        &id,
        json!({"preferences": {"care_recipient": {"r": "+"}}}),
    )
    .await;
    change(
        &s,
        &id,
        json!({"add_arguments": [{"id": "X1", "label": "Dizzy today", "owner": "task"}],
               "add_relations": [{"type": "attack", "from": "X1", "to": "r"}]}),
    )
    .await;
    change(
        &s,
        &id,
        json!({"semantics": "df_quad", "tie_policy": "first"}),
    )
    .await;
    let events = format!("/v1/sessions/{id}/events");

    // Ascending by default, each event with its line.
    let r = s.get(&events).await;
    assert_eq!(versions(&r), [1, 2, 3, 4, 5, 6, 7]);
    let lines: Vec<&str> = r.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["description"].as_str().unwrap())
        .collect();
    assert_eq!(
        lines,
        [
            "session created; Caregiver argues: The robot sometimes fails to measure tests \
             accurately and Allow retaking tests after failures; Care recipient argues: No time \
             to repeat the tests; Caregiver now prefers Repeat the test and is against Do not \
             repeat the test; Care recipient now prefers Do not repeat the test and is against \
             Repeat the test",
            "observed: Lost balance in the SPPB standing-balance test",
            "Risk of falling detected: base score 0.5 → 0.8",
            "Caregiver withdraws: Allow retaking tests after failures; \
             Risk of falling detected: base score 0.8 → 0.25",
            "Care recipient now prefers Repeat the test",
            "added argument Dizzy today; added: Dizzy today attacks Repeat the test",
            "arguments now weighed with the DF-QuAD semantics; ties now go to the first option",
        ]
    );
    // The score before a change comes from the log even when the page starts after it.
    let r = s.get(&format!("{events}?after_version=3&limit=1")).await;
    assert_eq!(
        r.body["items"][0]["description"],
        "Caregiver withdraws: Allow retaking tests after failures; \
         Risk of falling detected: base score 0.8 → 0.25"
    );

    // Newest first, in pages; windows in both orders; cursors stay in their window.
    assert_eq!(
        walk(&s, &format!("{events}?order=desc&limit=3")).await,
        [vec![7, 6, 5], vec![4, 3, 2], vec![1]]
    );
    assert_eq!(
        walk(&s, &format!("{events}?order=asc&limit=2")).await,
        [vec![1, 2], vec![3, 4], vec![5, 6], vec![7]]
    );
    assert_eq!(
        walk(
            &s,
            &format!("{events}?order=desc&after_version=2&before_version=7&limit=2")
        )
        .await,
        [vec![6, 5], vec![4, 3]]
    );
    assert_eq!(
        walk(
            &s,
            &format!("{events}?after_version=2&before_version=7&limit=3")
        )
        .await,
        [vec![3, 4, 5], vec![6]]
    );
    assert!(
        versions(
            &s.get(&format!("{events}?after_version=5&before_version=6"))
                .await
        )
        .is_empty()
    );
    // An event appended while paging newest first does not shift the pages already read.
    let r = s.get(&format!("{events}?order=desc&limit=4")).await;
    let next = r.body["next"].as_str().unwrap().to_string();
    change(&s, &id, json!({"activate": ["T2"]})).await;
    let r = s
        .get(&format!("{events}?order=desc&limit=4&cursor={next}"))
        .await;
    assert_eq!(versions(&r), [3, 2, 1]);

    // Bad values are 422s naming the parameter; a cursor of the other order is refused.
    s.get(&format!("{events}?order=sideways"))
        .await
        .problem_at(422, "order");
    s.get(&format!("{events}?after_version=-1"))
        .await
        .problem_at(422, "after_version");
    s.get(&format!("{events}?before_version=x"))
        .await
        .problem_at(422, "before_version");
    s.get(&format!("{events}?order=asc&cursor={next}"))
        .await
        .problem_at(422, "cursor");
    s.get("/v1/sessions/00000000-0000-7000-8000-000000000000/events")
        .await
        .problem(404);
    s.stop().await;
}

/// The parts of a decision answer that must match bit for bit (numbers as served: equal
/// `Value`s parsed from the served texts are equal doubles, since the shortest round-trip text
/// of a double is unique).
fn numbers(v: &Value) -> Value {
    json!({"decision": v["decision"], "strengths": v["strengths"], "explanation": v["explanation"]})
}

#[tokio::test]
async fn past_decisions_are_explained_bit_for_bit_as_they_were_served() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let id = create(&s, example1()).await;
    let scores: Vec<String> = s.get(&format!("/v1/sessions/{id}")).await.body["base_scores"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    // (decision_id, version, the answer of the current-state endpoint then) at several versions.
    let mut seen = Vec::new();
    seen.push(record(&s, &id).await);
    change(
        &s,
        &id,
        json!({"activate": ["T3"], "base_scores": {"T1": 0.7}}),
    )
    .await;
    seen.push(record(&s, &id).await);
    change(&s, &id, json!({"preferences": {"caregiver": {"r": "0"}}})).await;
    seen.push(record(&s, &id).await);
    // Then the session changes further: every argument's score, several times, so a checkpoint
    // is written past the recorded versions (they must be rebuilt from the creation).
    for k in 0..6 {
        let all: serde_json::Map<String, Value> = scores
            .iter()
            .map(|a| (a.clone(), json!(0.1 + 0.1 * f64::from(k))))
            .collect();
        change(&s, &id, json!({"base_scores": all})).await;
    }
    seen.push(record(&s, &id).await);
    change(&s, &id, json!({"deactivate": ["CG4"]})).await;
    s.stop().await;

    // After a restart (nothing cached), each past decision answers what was served then.
    let checkpoint = db.query_i64("SELECT version FROM checkpoints").await;
    assert!(
        checkpoint > 3,
        "a checkpoint past the first versions: {checkpoint}"
    );
    let s = Server::builder().at(db.path()).start().await;
    for (explained, plain) in &seen {
        let decision_id = explained["decision"]["decision_id"].as_str().unwrap();
        let version = explained["version"].as_i64().unwrap();
        let past = format!("/v1/decisions/{decision_id}");
        let r = s
            .get(&format!("{past}?explain=true&counterfactuals=true"))
            .await;
        assert_eq!(r.status, StatusCode::OK, "{}", r.text);
        assert_eq!(
            (&r.body["session_id"], r.body["version"].as_i64()),
            (&json!(id), Some(version))
        );
        assert_eq!(numbers(&r.body), numbers(explained), "version {version}");
        let r = s.get(&past).await;
        assert_eq!(numbers(&r.body), numbers(plain), "version {version}");
        assert!(r.body.get("explanation").is_none());
        // The time is the event's.
        let events = s
            .get(&format!(
                "/v1/sessions/{id}/events?after_version={}&limit=1",
                version - 1
            ))
            .await;
        assert_eq!(r.body["time"], events.body["items"][0]["time"]);
    }
    s.get("/v1/decisions/00000000-0000-7000-8000-000000000000")
        .await
        .problem(404);
    s.get("/v1/decisions/not-a-decision").await.problem(404);
    let some = seen[0].0["decision"]["decision_id"].as_str().unwrap();
    s.get(&format!("/v1/decisions/{some}?explain=maybe"))
        .await
        .problem_at(422, "explain");
    s.stop().await;
}

#[tokio::test]
async fn an_erasure_removes_the_session_and_its_log_and_leaves_a_record() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let first = create(&s, example1()).await;
    let decision =
        change(&s, &first, json!({"activate": ["T3"]})).await.body["decision"]["decision_id"]
            .as_str()
            .unwrap()
            .to_string();
    change(&s, &first, json!({"activate": ["T2"]})).await;
    let second = create(
        &s,
        json!({"framework": "frailty-repeat",
                       "labels": {"subject": "p-0042", "room": "3B"}}),
    )
    .await;

    // Refused deletions change nothing and record nothing.
    let path = format!("/v1/sessions/{first}");
    s.send(Method::DELETE, &format!("{path}?actor="), None)
        .await
        .problem_at(422, "actor");
    let r = s.send(Method::DELETE, &format!("{path}?who=x"), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(s.get(&path).await.status, StatusCode::OK);
    assert!(
        s.get("/v1/erasures").await.body["items"]
            .as_array()
            .unwrap()
            .is_empty()
    );

    let r = s
        .send(Method::DELETE, &format!("{path}?actor=ward-lead"), None)
        .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    let r = s
        .send(Method::DELETE, &format!("/v1/sessions/{second}"), None)
        .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    // Gone: the session, its events, its decisions.
    s.get(&path).await.problem(404);
    s.get(&format!("{path}/events")).await.problem(404);
    s.get(&format!("/v1/decisions/{decision}"))
        .await
        .problem(404);
    s.send(Method::DELETE, &path, None).await.problem(404);

    // The records, newest first, one page at a time.
    let r = s.get("/v1/erasures?limit=1").await;
    let newest = &r.body["items"][0];
    assert_eq!(newest["session_id"], json!(second));
    // The keys of its labels, never their values.
    assert_eq!(newest["label_keys"], json!(["room", "subject"]));
    assert!(!r.text.contains("p-0042"), "{}", r.text);
    assert_eq!(
        (&newest["events"], &newest["actor"]),
        (&json!(1), &Value::Null)
    );
    let next = r.body["next"].as_str().unwrap();
    let r = s.get(&format!("/v1/erasures?limit=1&cursor={next}")).await;
    let older = &r.body["items"][0];
    assert_eq!(r.body["next"], Value::Null);
    assert_eq!(older["session_id"], json!(first));
    assert_eq!(older["framework"], "frailty-repeat");
    assert_eq!(older["events"], 3);
    assert_eq!(older["actor"], "ward-lead");
    assert_eq!(older["label_keys"], json!([]));
    assert!(older["erased_at"].as_str().unwrap().ends_with('Z'));
    s.get("/v1/erasures?cursor=zz")
        .await
        .problem_at(422, "cursor");
    s.stop().await;
}

/// Why did the robot change its mind? Example 1 as a session: observing T3 (lost balance) flips
/// the decision at version 2; the event links its change explanation, which rebuilds versions 1
/// and 2 from the log and names the risk of falling (T1) as the counterfactual; version 3 only
/// changes a label, which keeps the decision, so its event has no link. The creation is explained
/// against the framework's initial state; unknown versions are 404.
#[tokio::test]
async fn changes_of_decision_are_explained_from_the_event_log() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let id = create(&s, example1()).await;
    change(&s, &id, json!({"activate": ["T3"], "actor": "robot-1"})).await;
    change(&s, &id, json!({"labels": {"ward": "b"}})).await;
    let events = s.get(&format!("/v1/sessions/{id}/events")).await;
    assert_eq!(events.status, StatusCode::OK, "{}", events.text);
    let items = events.body["items"].as_array().unwrap();
    let link = format!("/v1/sessions/{id}/events/2/explanation");
    assert_eq!(
        items[0]["explanation"],
        Value::Null,
        "the creation has nothing before it"
    );
    assert_eq!(items[1]["explanation"], link.as_str());
    assert_eq!(
        items[2]["explanation"],
        Value::Null,
        "version 3 keeps the decision"
    );

    let e = s.get(&link).await;
    assert_eq!(e.status, StatusCode::OK, "{}", e.text);
    assert_eq!(e.body["before"]["selected"], "r");
    assert_eq!(e.body["after"]["selected"], "not_r");
    assert_eq!(e.body["decision_changed"], true);
    assert_eq!(e.body["order_changed"], true);
    assert_eq!(e.body["counterfactual"], json!([["T1"]]));
    assert_eq!(e.body["sufficient"], json!([["T1"]]));
    assert_eq!(e.body["necessary"], json!([["T1"]]));
    assert_eq!(
        e.body["sentence"],
        "The robot changed its mind because it observed \"Lost balance in the SPPB standing-balance test\", a sign of \"Risk of falling detected\"; without that it would still choose \"Repeat the test\"."
    );
    // Version 3 changed a label only: nothing to explain, only ∅.
    let e = s
        .get(&format!("/v1/sessions/{id}/events/3/explanation"))
        .await;
    assert_eq!(e.status, StatusCode::OK, "{}", e.text);
    assert_eq!(e.body["order_changed"], false);
    assert_eq!(e.body["counterfactual"], json!([[]]));
    let e = s
        .get(&format!("/v1/sessions/{id}/events/1/explanation"))
        .await;
    assert_eq!(e.status, StatusCode::OK, "{}", e.text);
    assert_eq!(e.body["after"]["selected"], "r");
    // The largest i64 too: a client's number is never overflowed into a 500.
    for v in [
        "0",
        "4",
        "x",
        "-1",
        "9223372036854775807",
        "9223372036854775808",
    ] {
        let r = s
            .get(&format!("/v1/sessions/{id}/events/{v}/explanation"))
            .await;
        r.problem(404);
    }
    s.stop().await;
}

/// What-if answers the decision, explanation and change explanation a change set would lead to,
/// and writes nothing: the version, the event log and the decision stay as they were. An invalid
/// change set is refused as PATCH refuses it.
#[tokio::test]
async fn what_if_answers_and_writes_nothing() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let id = create(&s, example1()).await;
    let before = s.get(&format!("/v1/sessions/{id}")).await.body;
    let events_before = s.get(&format!("/v1/sessions/{id}/events")).await.body;
    let path = format!("/v1/sessions/{id}/what-if");
    let r = s
        .send(Method::POST, &path, Some(json!({"activate": ["T3"]})))
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["version"], 1);
    assert_eq!(r.body["decision"]["selected"], "not_r");
    assert_eq!(r.body["change"]["counterfactual"], json!([["T1"]]));
    assert!(
        r.body["explanation"]["summary_short"]
            .as_str()
            .unwrap()
            .split_whitespace()
            .count()
            <= 25
    );
    assert!(
        r.body["explanation"]["arguments"]["items"]
            .as_array()
            .unwrap()
            .len()
            >= 4
    );
    // Nothing was written.
    assert_eq!(s.get(&format!("/v1/sessions/{id}")).await.body, before);
    assert_eq!(
        s.get(&format!("/v1/sessions/{id}/events")).await.body,
        events_before
    );
    let version: i64 = db.query_i64("SELECT COUNT(*) FROM events").await;
    assert_eq!(version, 1, "one event: the creation");
    // Refused like PATCH refuses it.
    s.send(Method::POST, &path, Some(json!({"activate": ["nope"]})))
        .await
        .problem_at(422, "activate[0]");
    s.send(Method::POST, &path, Some(json!({})))
        .await
        .problem(422);
    s.send(
        Method::POST,
        "/v1/sessions/0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b/what-if",
        Some(json!({"activate": ["T3"]})),
    )
    .await
    .problem(404);
    // Undoing the observation: T1 and T3 go together, and the sentence says it once.
    let r = s
        .send(
            Method::PATCH,
            &format!("/v1/sessions/{id}"),
            Some(json!({"activate": ["T3"]})),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let r = s
        .send(Method::POST, &path, Some(json!({"deactivate": ["T3"]})))
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let sentence = r.body["change"]["sentence"].as_str().unwrap();
    assert_eq!(sentence.matches("Lost balance").count(), 1, "{sentence}");
    assert!(
        sentence.contains("so no longer \"Risk of falling detected\""),
        "{sentence}"
    );
    // With If-Match, only on the version it names (the session is at 2).
    let body = json!({"deactivate": ["T3"]});
    let stale = s
        .send_with(
            Method::POST,
            &path,
            Some(body.clone()),
            &[("if-match", "\"1\"")],
        )
        .await;
    stale.problem(412);
    let r = s
        .send_with(Method::POST, &path, Some(body), &[("if-match", "\"2\"")])
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    s.stop().await;
}

/// `POST /v1/evaluate/change` over HTTP: both decisions and the sets; a bad side is a 422 naming
/// the field under `before.` or `after.`.
#[tokio::test]
async fn evaluate_change_over_http() {
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    let side = |extra: bool| {
        let mut args = vec![
            json!({"id": "r", "label": "Repeat the test"}),
            json!({"id": "not_r", "label": "Do not repeat the test"}),
            json!({"id": "CG5", "owner": "caregiver", "label": "Allow retaking tests after failures"}),
        ];
        let mut rels = vec![
            json!({"type": "support", "from": "CG5", "to": "r"}),
            json!({"type": "attack", "from": "CG5", "to": "not_r"}),
        ];
        if extra {
            args.push(
                json!({"id": "T3", "owner": "task", "base_score": 0.9, "label": "Lost balance"}),
            );
            rels.push(json!({"type": "attack", "from": "T3", "to": "r"}));
            rels.push(json!({"type": "support", "from": "T3", "to": "not_r"}));
        }
        json!({"arguments": args, "relations": rels, "options": ["r", "not_r"]})
    };
    let r = s
        .send(
            Method::POST,
            "/v1/evaluate/change",
            Some(json!({"before": side(false), "after": side(true)})),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["before"]["selected"], "r");
    assert_eq!(r.body["after"]["selected"], "not_r");
    assert_eq!(r.body["counterfactual"], json!([["T3"]]));
    assert_eq!(
        r.body["sentence"],
        "The robot changed its mind because it observed \"Lost balance\"; without that it would still choose \"Repeat the test\"."
    );
    let mut bad = side(true);
    bad["options"] = json!([]);
    s.send(
        Method::POST,
        "/v1/evaluate/change",
        Some(json!({"before": side(false), "after": bad})),
    )
    .await
    .problem_at(422, "after.options");
    s.send(
        Method::POST,
        "/v1/evaluate/change",
        Some(json!({"before": side(false)})),
    )
    .await
    .problem(422);
    s.stop().await;
}
