//! Interactions over HTTP (issue 14): one robot deciding several features at once, each a session
//! of its own framework, with shared observations applied to all of them in one transaction.
//! A real server on 127.0.0.1:0 with a temporary SQLite file (or PostgreSQL, through
//! `on_postgres`); every response is checked against the committed OpenAPI document, and the
//! database is read directly where "changes none" must hold in it too.

use std::collections::BTreeMap;

use mupqbaf::http::Config;
use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// Strengths are compared with the closed forms of the paper's examples; 1e-9 absorbs the
/// float noise of a few additions and one division (the acyclic pass is exact otherwise).
const CLOSED_FORM: f64 = 1e-9;

/// `PATCH /v1/interactions/{id}`, with `If-Match` when given.
async fn patch(s: &Server, id: &str, body: Value, if_match: Option<&str>) -> Reply {
    let path = format!("/v1/interactions/{id}");
    match if_match {
        Some(tag) => s.patch_if(&path, body, tag).await,
        None => s.patch(&path, body).await,
    }
}

/// Creates an interaction and returns its view (201 asserted).
async fn create(s: &Server, body: Value) -> Value {
    let r = s.post("/v1/interactions", body).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    assert_eq!(r.etag(), Some("\"1\""));
    r.body
}

/// A number read straight from the database.
async fn count(s: &Server, sql: &'static str) -> i64 {
    s.db().query_i64(sql).await
}

fn paper_preferences() -> Value {
    // Sec. 5.3: the caregiver wants to repeat the test, the care recipient does not.
    json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
}

fn speed_preferences() -> Value {
    // The caregiver wants the robot fast, the care recipient very slow.
    json!({"caregiver": {"fast": "+", "slow": "0", "very_slow": "-"},
           "care_recipient": {"fast": "-", "slow": "0", "very_slow": "+"}})
}

/// The paper's Example 1 (repeat the test?) and the speed example in one interaction: CG4, CG5
/// and CR3 of the frailty framework, CGS1, CGS2 and CRS2 of the speed framework.
fn ward_interaction() -> Value {
    json!({
        "features": {
            "repeat": {"framework": "frailty-repeat", "preferences": paper_preferences()},
            "speed": {"framework": "robot-speed", "preferences": speed_preferences()}
        },
        "active": ["CG4", "CG5", "CR3", "CGS1", "CGS2", "CRS2"],
        "labels": {"room": "3B"},
        "actor": "robot-1"
    })
}

fn strength(view: &Value, feature: &str, option: &str) -> f64 {
    view["features"][feature]["decision"]["strengths"][option]
        .as_f64()
        .unwrap_or_else(|| panic!("no strength of {option} in {feature}: {view}"))
}

fn session_of(view: &Value, feature: &str) -> String {
    view["features"][feature]["session"]
        .as_str()
        .unwrap()
        .to_string()
}

#[tokio::test]
async fn one_observation_moves_both_decisions_in_one_version_step() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap().to_string();
    assert_eq!(created["version"], 1);
    // Example 1: σ(r) = 0.6, σ(not_r) = 0.4, the robot repeats the test. Speed: CGS2 supports
    // slow alone (σ = 0.6); CGS1 and CRS2 cancel out on fast and very slow (0.5 each).
    assert_eq!(
        created["decisions"],
        json!({"repeat": "r", "speed": "slow"})
    );
    assert!((strength(&created, "repeat", "r") - 0.6).abs() <= CLOSED_FORM);
    assert!((strength(&created, "speed", "slow") - 0.6).abs() <= CLOSED_FORM);
    assert!((strength(&created, "speed", "fast") - 0.5).abs() <= CLOSED_FORM);
    // Each feature is a full session, linked to the interaction by its labels.
    let repeat = session_of(&created, "repeat");
    let session = s.get(&format!("/v1/sessions/{repeat}")).await;
    assert_eq!(session.body["labels"]["interaction"], id.as_str());
    assert_eq!(session.body["labels"]["feature"], "repeat");
    assert_eq!(session.body["labels"]["room"], "3B");

    // The lost balance (T3) is observed once; T1 follows in both frameworks.
    let changed = patch(
        &s,
        &id,
        json!({"activate": ["T3"], "actor": "robot-1"}),
        Some("\"1\""),
    )
    .await;
    assert_eq!(changed.status, StatusCode::OK, "{}", changed.text);
    assert_eq!(changed.etag(), Some("\"2\""));
    let v = &changed.body;
    assert_eq!(v["version"], 2);
    assert_eq!(
        v["decisions"],
        json!({"repeat": "not_r", "speed": "very_slow"})
    );
    // Example 1 after T3: E(r) = −0.1, σ(r) = 50/101, σ(not_r) = 51/101.
    assert!((strength(v, "repeat", "r") - 50.0 / 101.0).abs() <= CLOSED_FORM);
    assert!((strength(v, "repeat", "not_r") - 51.0 / 101.0).abs() <= CLOSED_FORM);
    // Speed: σ(T1) = 0.6 attacks fast and supports very slow: E = ∓0.6, σ = 0.5 ± 0.5·0.36/1.36.
    let moved = 0.5 * 0.36 / 1.36;
    assert!((strength(v, "speed", "very_slow") - (0.5 + moved)).abs() <= CLOSED_FORM);
    assert!((strength(v, "speed", "fast") - (0.5 - moved)).abs() <= CLOSED_FORM);
    for feature in ["repeat", "speed"] {
        assert_eq!(v["features"][feature]["version"], 2, "{feature}");
    }
    // The observation is one fact, listed once with both features.
    let t1: Vec<&Value> = v["observations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["id"] == "T1")
        .collect();
    assert_eq!(t1.len(), 1, "{}", v["observations"]);
    assert_eq!(t1[0]["features"], json!(["repeat", "speed"]));
    assert_eq!(
        (t1[0]["active"].clone(), t1[0]["explicit"].clone()),
        (json!(true), json!(false))
    );

    // The interaction's log lists each change with the session versions it produced.
    let log = s.get(&format!("/v1/interactions/{id}/events")).await;
    assert_eq!(log.status, StatusCode::OK, "{}", log.text);
    let items = log.body["items"].as_array().unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(items[0]["kind"], "created");
    assert_eq!(items[0]["sessions"], json!({"repeat": 1, "speed": 1}));
    assert_eq!(items[1]["change"]["activate"], json!(["T3"]));
    assert_eq!(items[1]["sessions"], json!({"repeat": 2, "speed": 2}));
    assert_eq!(items[1]["actor"], "robot-1");
    // Each session's own log has the change too.
    let events = s.get(&format!("/v1/sessions/{repeat}/events")).await;
    assert_eq!(events.body["items"][1]["change"]["activate"], json!(["T3"]));

    // A stale If-Match is refused with the current ETag.
    let stale = patch(&s, &id, json!({"activate": ["T5"]}), Some("\"1\"")).await;
    assert_eq!(
        stale.status,
        StatusCode::PRECONDITION_FAILED,
        "{}",
        stale.text
    );
    assert_eq!(stale.etag(), Some("\"2\""));

    // An observation only one framework has moves only that feature.
    let t9 = patch(&s, &id, json!({"activate": ["T9"]}), None).await;
    assert_eq!(t9.status, StatusCode::OK, "{}", t9.text);
    assert_eq!(t9.body["features"]["repeat"]["version"], 2);
    assert_eq!(t9.body["features"]["speed"]["version"], 3);
    let log = s
        .get(&format!("/v1/interactions/{id}/events?after_version=2"))
        .await;
    assert_eq!(log.body["items"][0]["sessions"], json!({"speed": 3}));

    // Found by its labels.
    let list = s.get("/v1/interactions?label=room=3B").await;
    assert_eq!(list.status, StatusCode::OK, "{}", list.text);
    assert_eq!(list.body["items"][0]["id"], id.as_str());
    let none = s.get("/v1/interactions?label=room=4A").await;
    assert_eq!(none.body["items"], json!([]));

    // Pages: a cursor walks the list it came from, and only that one.
    let second = create(&s, ward_interaction()).await;
    let page = s.get("/v1/interactions?label=room=3B&limit=1").await;
    assert_eq!(page.body["items"][0]["id"], second["id"]);
    let next = page.body["next"].as_str().unwrap();
    let rest = s
        .get(&format!(
            "/v1/interactions?label=room=3B&limit=1&cursor={next}"
        ))
        .await;
    assert_eq!(rest.body["items"][0]["id"], id.as_str());
    let foreign = s
        .get(&format!(
            "/v1/interactions?label=room=4A&limit=1&cursor={next}"
        ))
        .await;
    assert_eq!(
        foreign.status,
        StatusCode::UNPROCESSABLE_ENTITY,
        "{}",
        foreign.text
    );
    assert_eq!(foreign.body["field"], "cursor");
}

#[tokio::test]
async fn a_change_that_fails_for_one_feature_changes_none() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let before = (
        count(&s, "SELECT COUNT(*) FROM events").await,
        count(&s, "SELECT COUNT(*) FROM interaction_events").await,
        count(&s, "SELECT CAST(SUM(version) AS BIGINT) FROM sessions").await,
    );
    assert_eq!(before, (2, 1, 2));

    // T3 is fine for both, but `slow` is an option of the speed framework: refused there, so
    // the repeat feature does not get T3 either.
    let r = patch(&s, id, json!({"activate": ["T3", "slow"]}), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["field"], "activate[1]");
    assert!(
        r.body["detail"].as_str().unwrap().contains("speed"),
        "{}",
        r.text
    );

    // An argument no feature has is a 422 naming it.
    let r = patch(&s, id, json!({"activate": ["T3", "X9"]}), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["field"], "activate[1]");
    assert_eq!(r.body["argument"], "X9");
    let r = patch(&s, id, json!({"base_scores": {"T2": 1.5}}), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["field"], "base_scores.T2");
    let r = patch(&s, id, json!({"actor": "robot-1"}), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);

    // Nothing moved, in the database either.
    let after = (
        count(&s, "SELECT COUNT(*) FROM events").await,
        count(&s, "SELECT COUNT(*) FROM interaction_events").await,
        count(&s, "SELECT CAST(SUM(version) AS BIGINT) FROM sessions").await,
    );
    assert_eq!(after, before);
    let view = s.get(&format!("/v1/interactions/{id}")).await;
    assert_eq!(view.body["version"], 1);
    assert_eq!(
        view.body["decisions"],
        json!({"repeat": "r", "speed": "slow"})
    );
}

#[tokio::test]
async fn a_change_that_would_split_a_shared_observation_is_refused() {
    let s = Server::start().await;
    // A variant of the speed framework where T9 (obstacles) also supports T1: activating T9
    // would make T1 active in it but not in the frailty framework.
    let mut variant: Value =
        serde_json::from_str(include_str!("../templates/robot-speed.json")).unwrap();
    variant["id"] = json!("speed-variant");
    variant["relations"]
        .as_array_mut()
        .unwrap()
        .push(json!({"type": "support", "from": "T9", "to": "T1"}));
    let r = s.send(Method::POST, "/v1/frameworks", Some(variant)).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    let created = create(
        &s,
        json!({"features": {
            "repeat": {"framework": "frailty-repeat"},
            "speed": {"framework": "speed-variant"}}}),
    )
    .await;
    let id = created["id"].as_str().unwrap();
    let r = patch(&s, id, json!({"activate": ["T9"]}), None).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["argument"], "T1");
    assert!(
        r.body["type"]
            .as_str()
            .unwrap()
            .ends_with("observation-conflict"),
        "{}",
        r.text
    );
    // Observing what activates T1 in both keeps it one fact.
    let r = patch(&s, id, json!({"activate": ["T9", "T3"]}), None).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    // A base score is one fact too: set for both at once.
    let r = patch(&s, id, json!({"base_scores": {"T1": 0.8}}), None).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let t1: Vec<&Value> = r.body["observations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["id"] == "T1")
        .collect();
    assert_eq!(t1.len(), 1);
    assert_eq!(t1[0]["base_score"], 0.8);
}

#[tokio::test]
async fn concurrent_changes_to_one_interaction_lose_nothing() {
    let s = std::sync::Arc::new(Server::start().await);
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap().to_string();
    // Without If-Match every change chains after the others: all are applied.
    let n = 12;
    let tasks: Vec<_> = (1..=n)
        .map(|k| {
            let (s, id) = (s.clone(), id.clone());
            tokio::spawn(async move {
                let score = f64::from(k) / 20.0;
                patch(&s, &id, json!({"base_scores": {"T2": score}}), None).await
            })
        })
        .collect();
    for t in tasks {
        let r = t.await.unwrap();
        assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    }
    let view = s.get(&format!("/v1/interactions/{id}")).await;
    assert_eq!(view.body["version"], 1 + n);
    for feature in ["repeat", "speed"] {
        assert_eq!(
            view.body["features"][feature]["version"],
            1 + n,
            "{feature}"
        );
    }
    let log = s.get(&format!("/v1/interactions/{id}/events")).await;
    let versions: Vec<i64> = log.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["version"].as_i64().unwrap())
        .collect();
    assert_eq!(versions, (1..=1 + i64::from(n)).collect::<Vec<_>>());
    // Each change is in both sessions' logs, the same versions in step.
    for e in &log.body["items"].as_array().unwrap()[1..] {
        let v = e["version"].as_i64().unwrap();
        assert_eq!(e["sessions"], json!({"repeat": v, "speed": v}));
    }
    assert_eq!(
        count(&s, "SELECT COUNT(*) FROM events").await,
        2 * (1 + i64::from(n))
    );

    // With If-Match on one version, exactly one of several concurrent changes wins.
    let at = format!("\"{}\"", 1 + n);
    let tasks: Vec<_> = (0..6)
        .map(|k| {
            let (s, id, at) = (s.clone(), id.clone(), at.clone());
            tokio::spawn(async move {
                let score = 0.3 + f64::from(k) / 100.0;
                patch(&s, &id, json!({"base_scores": {"T4": score}}), Some(&at))
                    .await
                    .status
            })
        })
        .collect();
    let mut statuses = Vec::new();
    for t in tasks {
        statuses.push(t.await.unwrap());
    }
    assert_eq!(statuses.iter().filter(|s| **s == StatusCode::OK).count(), 1);
    assert!(
        statuses
            .iter()
            .all(|s| *s == StatusCode::OK || *s == StatusCode::PRECONDITION_FAILED),
        "{statuses:?}"
    );
}

/// A speed-only interaction with `preferences` and `tie_policy`, nothing else active unless
/// `active` says: its speed decision.
async fn speed_decision(s: &Server, preferences: Value, tie_policy: &str, active: Value) -> Value {
    let body = json!({
        "features": {"speed": {"framework": "robot-speed", "preferences": preferences,
                               "tie_policy": tie_policy}},
        "active": active
    });
    let created = create(s, body).await;
    created["features"]["speed"]["decision"].clone()
}

#[tokio::test]
async fn three_options_tie_under_each_tie_policy() {
    let s = Server::start().await;
    // A conflict (C cases): every option is a candidate. CGS1 and CRS2 cancel out on fast and
    // very slow, so all three options stay at 0.5: a tie among three.
    let conflict = speed_preferences();
    let active = json!(["CGS1", "CRS2"]);
    let d = speed_decision(&s, conflict.clone(), "report", active.clone()).await;
    assert_eq!(d["status"], "tie");
    assert_eq!(d["selected"], Value::Null);
    assert_eq!(d["tied"], json!(["fast", "slow", "very_slow"]));
    assert_eq!(d["candidates"], json!(["fast", "slow", "very_slow"]));
    let d = speed_decision(&s, conflict.clone(), "first", active.clone()).await;
    assert_eq!(
        (d["status"].clone(), d["selected"].clone()),
        (json!("tie"), json!("fast"))
    );
    let d = speed_decision(&s, conflict.clone(), "prefer:very_slow", active.clone()).await;
    assert_eq!(d["selected"], "very_slow");
    assert_eq!(d["tied"], json!(["fast", "slow", "very_slow"]));

    // NC.1 (both users agree: slow or very slow, not fast): the candidates are O⁺ = {slow,
    // very slow}, so fast is no candidate though its strength ties too.
    let agreed = json!({"caregiver": {"fast": "-", "slow": "+", "very_slow": "+"},
                        "care_recipient": {"fast": "-", "slow": "+", "very_slow": "+"}});
    let d = speed_decision(&s, agreed.clone(), "report", json!([])).await;
    assert_eq!(d["case"], "NC.1");
    assert_eq!(d["candidates"], json!(["slow", "very_slow"]));
    assert_eq!(d["tied"], json!(["slow", "very_slow"]));
    assert_eq!(d["selected"], Value::Null);
    let d = speed_decision(&s, agreed.clone(), "first", json!([])).await;
    assert_eq!(d["selected"], "slow");
    // The preferred safe default is not among the tied: `first` of the tied.
    let d = speed_decision(&s, agreed.clone(), "prefer:fast", json!([])).await;
    assert_eq!(d["selected"], "slow");
    let d = speed_decision(&s, agreed, "prefer:very_slow", json!([])).await;
    assert_eq!(d["selected"], "very_slow");

    // An unknown option in a feature's tie policy names the feature's field.
    let r = s
        .send(
            Method::POST,
            "/v1/interactions",
            Some(json!({"features": {"speed": {"framework": "robot-speed",
                                               "tie_policy": "prefer:r"}}})),
        )
        .await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["field"], "features.speed.tie_policy");
}

#[tokio::test]
async fn explanations_come_per_feature() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    assert!(created["features"]["repeat"].get("explanation").is_none());
    let r = s.get(&format!("/v1/interactions/{id}?explain=true")).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let mut summaries = BTreeMap::new();
    for feature in ["repeat", "speed"] {
        let f = &r.body["features"][feature];
        let summary = f["summary"].as_str().unwrap_or_else(|| panic!("{f}"));
        assert_eq!(f["explanation"]["summary"], summary);
        summaries.insert(feature, summary.to_string());
    }
    // Each feature is explained by its own framework's arguments and options.
    let repeat = r.body["features"]["repeat"]["explanation"].to_string();
    let speed = r.body["features"]["speed"]["explanation"].to_string();
    assert!(
        repeat.contains("CG4") && !repeat.contains("CGS1"),
        "{repeat}"
    );
    assert!(speed.contains("CGS2") && !speed.contains("CG4"), "{speed}");
    assert_ne!(summaries["repeat"], summaries["speed"]);
    // The same as each session's own explained decision.
    let session = session_of(&r.body, "speed");
    let own = s
        .get(&format!("/v1/sessions/{session}/decision?explain=true"))
        .await;
    assert_eq!(
        own.body["explanation"],
        r.body["features"]["speed"]["explanation"]
    );
}

#[tokio::test]
async fn deleting_an_interaction_erases_its_sessions_with_records() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let sessions = [
        session_of(&created, "repeat"),
        session_of(&created, "speed"),
    ];
    let stale = s
        .send_with(
            Method::DELETE,
            &format!("/v1/interactions/{id}"),
            None,
            &[("if-match", "\"7\"")],
        )
        .await;
    assert_eq!(
        stale.status,
        StatusCode::PRECONDITION_FAILED,
        "{}",
        stale.text
    );
    let r = s
        .send_with(
            Method::DELETE,
            &format!("/v1/interactions/{id}?actor=nurse-1"),
            None,
            &[("if-match", "\"1\"")],
        )
        .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT, "{}", r.text);
    assert_eq!(
        s.get(&format!("/v1/interactions/{id}")).await.status,
        StatusCode::NOT_FOUND
    );
    for session in &sessions {
        let r = s.get(&format!("/v1/sessions/{session}")).await;
        assert_eq!(r.status, StatusCode::NOT_FOUND, "{session}");
    }
    // Audited like sessions: one record per session, naming the interaction (keys only).
    let erasures = s.get("/v1/erasures").await;
    let items = erasures.body["items"].as_array().unwrap();
    assert_eq!(items.len(), 2, "{}", erasures.text);
    for e in items {
        assert_eq!(e["interaction"], id);
        assert_eq!(e["actor"], "nurse-1");
        assert_eq!(e["label_keys"], json!(["feature", "interaction", "room"]));
        assert!(sessions.iter().any(|s| e["session_id"] == s.as_str()));
    }
    assert_eq!(count(&s, "SELECT COUNT(*) FROM events").await, 0);
    assert_eq!(
        count(&s, "SELECT COUNT(*) FROM interaction_events").await,
        0
    );
    assert_eq!(count(&s, "SELECT COUNT(*) FROM interactions").await, 0);
    let gone = s
        .send(Method::DELETE, &format!("/v1/interactions/{id}"), None)
        .await;
    assert_eq!(gone.status, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn a_feature_session_changed_on_its_own_stays_in_step() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let speed = session_of(&created, "speed");
    // The session is a full session: a change of its own preferences goes to it alone.
    let own = s
        .send(
            Method::PATCH,
            &format!("/v1/sessions/{speed}"),
            Some(json!({"preferences": {"caregiver": {"slow": "+"}}})),
        )
        .await;
    assert_eq!(own.status, StatusCode::OK, "{}", own.text);
    let r = patch(&s, id, json!({"activate": ["T5"]}), None).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["features"]["repeat"]["version"], 2);
    assert_eq!(r.body["features"]["speed"]["version"], 3);
    let log = s.get(&format!("/v1/interactions/{id}/events")).await;
    assert_eq!(
        log.body["items"][1]["sessions"],
        json!({"repeat": 2, "speed": 3})
    );
}

#[tokio::test]
async fn a_feature_session_may_not_move_a_shared_observation_on_its_own() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let speed = session_of(&created, "speed");
    let path = format!("/v1/sessions/{speed}");
    let direct = |body: Value| s.send(Method::PATCH, &path, Some(body));
    let refused = [
        (
            json!({"activate": ["CGS1", "T3"]}),
            "activate[1]",
            "shared-observation",
        ),
        (
            json!({"base_scores": {"T1": 0.9}}),
            "base_scores.T1",
            "shared-observation",
        ),
        // CG4 is an argument of the repeat feature.
        (
            json!({"add_arguments": [{"id": "CG4", "owner": "caregiver"}]}),
            "add_arguments[0].id",
            "shared-observation",
        ),
        // A relation into a shared argument: T1 would be supported here alone.
        (
            json!({"add_arguments": [{"id": "X1", "owner": "task"}],
                   "add_relations": [{"type": "support", "from": "X1", "to": "T1"}],
                   "activate": ["X1"]}),
            "add_relations[0].to",
            "shared-observation",
        ),
        (
            json!({"labels": {"interaction": null}}),
            "labels.interaction",
            "interaction-label",
        ),
    ];
    for (body, field, kind) in refused {
        let r = direct(body).await;
        assert_eq!(r.status, StatusCode::CONFLICT, "{}", r.text);
        assert_eq!(r.body["field"], field, "{}", r.text);
        assert!(
            r.body["type"].as_str().unwrap().ends_with(kind),
            "{}",
            r.text
        );
    }
    // What-if answers what the PATCH would: the same refusals.
    for body in [
        json!({"activate": ["T5"]}),
        json!({"labels": {"interaction": "x"}}),
    ] {
        let r = s
            .send(Method::POST, &format!("{path}/what-if"), Some(body))
            .await;
        assert_eq!(r.status, StatusCode::CONFLICT, "{}", r.text);
    }
    let r = direct(json!({"activate": ["T3"]})).await;
    assert!(
        r.text.contains(&format!("PATCH /v1/interactions/{id}")),
        "{}",
        r.text
    );
    assert_eq!(r.body["argument"], "T3");
    // Nothing was written; the interaction changes the observation in both at once.
    let r = s.get(&path).await;
    assert_eq!(r.etag(), Some("\"1\""));
    let r = patch(&s, id, json!({"activate": ["T3"]}), None).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    // Its own arguments and other labels still change directly.
    let r = direct(json!({"activate": ["T9"], "labels": {"robot": "tiago-2"}})).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    // A session merely carrying a copy of the link label links nothing.
    let body =
        json!({"framework": "robot-speed", "labels": {"interaction": id, "feature": "speed"}});
    let other = s.send(Method::POST, "/v1/sessions", Some(body)).await;
    assert_eq!(other.status, StatusCode::CREATED, "{}", other.text);
    let other = other.body["id"].as_str().unwrap().to_string();
    let r = s
        .send(
            Method::PATCH,
            &format!("/v1/sessions/{other}"),
            Some(json!({"activate": ["T3"]})),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
}

/// With no session in memory (`--session-cache 0`), membership comes from the store's index,
/// without restoring the session: feature sessions are still guarded, and a session whose stored
/// state no longer restores can still be erased.
#[tokio::test]
async fn without_a_cache_the_store_says_which_sessions_are_features() {
    let s = Server::builder()
        .config(|c| Config {
            session_cache: 0,
            ..c
        })
        .start()
        .await;
    let created = create(&s, ward_interaction()).await;
    let speed = session_of(&created, "speed");
    let path = format!("/v1/sessions/{speed}");
    let r = s.send(Method::DELETE, &path, None).await;
    assert_eq!(r.status, StatusCode::CONFLICT, "{}", r.text);
    let r = s
        .send(Method::PATCH, &path, Some(json!({"activate": ["T3"]})))
        .await;
    assert_eq!(r.status, StatusCode::CONFLICT, "{}", r.text);
    let plain = s
        .send(
            Method::POST,
            "/v1/sessions",
            Some(json!({"framework": "frailty-repeat"})),
        )
        .await;
    assert_eq!(plain.status, StatusCode::CREATED, "{}", plain.text);
    let plain = format!("/v1/sessions/{}", plain.body["id"].as_str().unwrap());
    // Break the plain session's stored state: it no longer restores.
    s.db()
        .execute(
            "UPDATE checkpoints SET snapshot = '{\"format\": 99}' \
         WHERE session_id NOT IN (SELECT session_id FROM interaction_features)",
        )
        .await;
    let broken = s.get(&plain).await;
    assert!(broken.status.is_server_error(), "{}", broken.text);
    let r = s.send(Method::DELETE, &plain, None).await;
    assert_eq!(r.status, StatusCode::NO_CONTENT, "{}", r.text);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM erasures").await, 1);
}

#[tokio::test]
async fn bad_creations_name_the_field_and_create_nothing() {
    let s = Server::start().await;
    let cases = [
        (json!({"features": {}}), "features"),
        (
            json!({"features": {"Speed!": {"framework": "robot-speed"}}}),
            "features.Speed!",
        ),
        (
            json!({"features": {"speed": {"framework": "nope"}}}),
            "features.speed.framework",
        ),
        (
            json!({"features": {"speed": {"framework": "robot-speed"}}, "active": ["X1"]}),
            "active[0]",
        ),
        (
            json!({"features": {"speed": {"framework": "robot-speed"}},
                   "labels": {"interaction": "x"}}),
            "labels.interaction",
        ),
        (
            json!({"features": {"speed": {"framework": "robot-speed",
                                          "preferences": {"nurse": {"fast": "+"}}}}}),
            "features.speed.preferences",
        ),
    ];
    for (body, field) in cases {
        let r = s
            .send(Method::POST, "/v1/interactions", Some(body.clone()))
            .await;
        assert_eq!(
            r.status,
            StatusCode::UNPROCESSABLE_ENTITY,
            "{body}: {}",
            r.text
        );
        let got = r.body["field"].as_str().unwrap_or("");
        assert!(got.starts_with(field), "{body}: field {got:?}, not {field}");
    }
    assert_eq!(count(&s, "SELECT COUNT(*) FROM sessions").await, 0);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM interactions").await, 0);
}

#[tokio::test]
async fn the_stream_sends_each_change_of_the_interaction() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let r = patch(&s, id, json!({"activate": ["T3"]}), None).await;
    assert_eq!(r.status, StatusCode::OK);
    // Resume after version 0: the creation and the change, then wait for the next.
    let mut stream = s
        .client()
        .get(s.url(&format!("/v1/interactions/{id}/stream?after_version=0")))
        .send()
        .await
        .unwrap();
    assert_eq!(stream.status(), StatusCode::OK);
    let mut text = String::new();
    while text.matches("event: change").count() < 2 {
        let chunk = stream
            .chunk()
            .await
            .unwrap()
            .expect("the stream stays open");
        text.push_str(&String::from_utf8_lossy(&chunk));
    }
    assert!(text.contains("id: 1") && text.contains("id: 2"), "{text}");
    // Each feature's own session stream sees the versions the interaction's changes made.
    let speed = session_of(&created, "speed");
    let mut own = s
        .client()
        .get(s.url(&format!("/v1/sessions/{speed}/stream")))
        .send()
        .await
        .unwrap();
    assert_eq!(own.status(), StatusCode::OK);
    let third = patch(&s, id, json!({"activate": ["T4"]}), None).await;
    assert_eq!(third.status, StatusCode::OK);
    while !text.contains("id: 3") {
        let chunk = stream
            .chunk()
            .await
            .unwrap()
            .expect("the stream stays open");
        text.push_str(&String::from_utf8_lossy(&chunk));
    }
    assert!(
        text.contains("\"sessions\":{\"repeat\":3,\"speed\":3}"),
        "{text}"
    );
    let mut seen = String::new();
    while !seen.contains("id: 3") {
        let chunk = own
            .chunk()
            .await
            .unwrap()
            .expect("the session stream stays open");
        seen.push_str(&String::from_utf8_lossy(&chunk));
    }
    assert!(seen.contains("event: change"), "{seen}");
}

/// The store's side of atomicity, on either backend: an interaction change whose sessions are
/// not all at the versions it was resolved against writes nothing, not even for the sessions
/// that are; with every version right, all of it commits at once.
#[tokio::test]
async fn the_store_commits_every_feature_or_none() {
    use mupqbaf::app::session::{Change, Event};
    use mupqbaf::app::store::{Commit, InteractionAppend, InteractionEvent, SessionAppend};

    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    // A second handle on the same database, as another process would have.
    let settings = mupqbaf::store::PgSettings {
        pool_size: 2,
        ..Default::default()
    };
    let store = mupqbaf::store::open(s.db().path(), &settings)
        .await
        .unwrap();
    let record = store.interaction(id).await.unwrap().unwrap();
    assert_eq!(record.version, 1);
    let mut appends = Vec::new();
    for session in record.features.values() {
        let loaded = store.load(session).await.unwrap().unwrap();
        let mut decision = loaded.decision.clone();
        decision.decision_id = uuid::Uuid::now_v7().to_string();
        let change = Change {
            activate: Some(vec!["T3".into()]),
            ..Change::default()
        };
        appends.push(SessionAppend {
            id: session.clone(),
            expected_version: 1,
            commit: Commit {
                checkpoint: None,
                updated_at: "2026-12-15T10:00:00.000Z".into(),
                updated_ms: 1_765_792_800_000,
                labels: None,
                preferences: None,
                event: Event {
                    version: 2,
                    time: "2026-12-15T10:00:00.000Z".into(),
                    actor: Some("store-test".into()),
                    on_behalf_of: None,
                    change: change.clone(),
                    decision,
                },
                remember: None,
            },
        });
    }
    let event = InteractionEvent {
        version: 2,
        time: "2026-12-15T10:00:00.000Z".into(),
        actor: Some("store-test".into()),
        on_behalf_of: None,
        change: Change {
            activate: Some(vec!["T3".into()]),
            ..Change::default()
        },
        sessions: record.features.keys().map(|f| (f.clone(), 2)).collect(),
    };
    let counts = || async {
        (
            count(&s, "SELECT COUNT(*) FROM events").await,
            count(&s, "SELECT COUNT(*) FROM interaction_events").await,
            count(&s, "SELECT CAST(SUM(version) AS BIGINT) FROM sessions").await,
            count(&s, "SELECT CAST(SUM(version) AS BIGINT) FROM interactions").await,
        )
    };
    assert_eq!(counts().await, (2, 1, 2, 1));

    // The second session "moved" (its expected version is wrong): nothing is written, the
    // first session's append included.
    let mut moved = appends.clone();
    moved[1].expected_version = 7;
    let outcome = store
        .append_interaction(id, 1, &event, &moved, None)
        .await
        .unwrap();
    assert_eq!(
        outcome,
        InteractionAppend::SessionMoved {
            session: moved[1].id.clone()
        }
    );
    assert_eq!(counts().await, (2, 1, 2, 1));
    // The interaction at another version: nothing either.
    let outcome = store
        .append_interaction(id, 5, &event, &appends, None)
        .await
        .unwrap();
    assert_eq!(outcome, InteractionAppend::Stale { current: 1 });
    assert_eq!(counts().await, (2, 1, 2, 1));

    // All right: every session's event and the interaction's, in one commit; sent together
    // with the moved one (likely one group commit: each change has a savepoint of its own), the
    // moved one still writes nothing.
    let (done, refused) = tokio::join!(
        store.append_interaction(id, 1, &event, &appends, None),
        store.append_interaction(id, 1, &event, &moved, None)
    );
    assert_eq!(done.unwrap(), InteractionAppend::Done);
    assert!(
        matches!(
            refused.unwrap(),
            InteractionAppend::SessionMoved { .. } | InteractionAppend::Stale { current: 2 }
        ),
        "the moved change wrote nothing"
    );
    assert_eq!(counts().await, (4, 2, 4, 2));
    let log = store.interaction_events(id, 0, 10).await.unwrap().unwrap();
    assert_eq!(log.len(), 2);
    assert_eq!(log[1], event);
    store.close().await;
}

#[tokio::test]
async fn retries_with_an_idempotency_key_apply_once() {
    let s = Server::start().await;
    let key = [("idempotency-key", "\"ix-create-1\"")];
    let first = s
        .send_with(
            Method::POST,
            "/v1/interactions",
            Some(ward_interaction()),
            &key,
        )
        .await;
    assert_eq!(first.status, StatusCode::CREATED, "{}", first.text);
    assert!(!first.replayed());
    let again = s
        .send_with(
            Method::POST,
            "/v1/interactions",
            Some(ward_interaction()),
            &key,
        )
        .await;
    assert_eq!(again.status, StatusCode::CREATED, "{}", again.text);
    assert!(again.replayed());
    assert_eq!(again.body, first.body);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM interactions").await, 1);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM sessions").await, 2);
    // The same key for another body is refused.
    let other = s
        .send_with(
            Method::POST,
            "/v1/interactions",
            Some(json!({"features": {"speed": {"framework": "robot-speed"}}})),
            &key,
        )
        .await;
    assert!(other.status.is_client_error(), "{}", other.text);

    let id = first.body["id"].as_str().unwrap();
    let path = format!("/v1/interactions/{id}");
    let key = [("idempotency-key", "\"ix-t3\"")];
    let change = json!({"activate": ["T3"]});
    let changed = s
        .send_with(Method::PATCH, &path, Some(change.clone()), &key)
        .await;
    assert_eq!(changed.status, StatusCode::OK, "{}", changed.text);
    let retried = s.send_with(Method::PATCH, &path, Some(change), &key).await;
    assert_eq!(retried.status, StatusCode::OK, "{}", retried.text);
    assert!(retried.replayed());
    assert_eq!(retried.body, changed.body);
    assert_eq!(
        count(&s, "SELECT COUNT(*) FROM interaction_events").await,
        2
    );
    assert_eq!(count(&s, "SELECT COUNT(*) FROM events").await, 4);
    // Erasing the interaction forgets its keys.
    let r = s.send(Method::DELETE, &path, None).await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    assert_eq!(
        count(
            &s,
            "SELECT COUNT(*) FROM idempotency WHERE scope <> '/v1/interactions'"
        )
        .await,
        0
    );
}

#[tokio::test]
async fn a_feature_session_is_erased_only_with_its_interaction() {
    let s = Server::start().await;
    let created = create(&s, ward_interaction()).await;
    let id = created["id"].as_str().unwrap();
    let speed = session_of(&created, "speed");
    let r = s
        .send(Method::DELETE, &format!("/v1/sessions/{speed}"), None)
        .await;
    assert_eq!(r.status, StatusCode::CONFLICT, "{}", r.text);
    assert!(
        r.body["type"]
            .as_str()
            .unwrap()
            .ends_with("interaction-feature")
    );
    assert!(
        r.text.contains(&format!("DELETE /v1/interactions/{id}")),
        "{}",
        r.text
    );
    // Nothing was erased: the interaction still decides both features.
    let view = s.get(&format!("/v1/interactions/{id}")).await;
    assert_eq!(view.status, StatusCode::OK, "{}", view.text);
    assert_eq!(
        view.body["decisions"],
        json!({"repeat": "r", "speed": "slow"})
    );
    assert_eq!(count(&s, "SELECT COUNT(*) FROM erasures").await, 0);
    // Erasing the interaction erases both, with a record each.
    let r = s
        .send(Method::DELETE, &format!("/v1/interactions/{id}"), None)
        .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM sessions").await, 0);
    assert_eq!(count(&s, "SELECT COUNT(*) FROM erasures").await, 2);
}
