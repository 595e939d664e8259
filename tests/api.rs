//! The REST API against the real server: `mupqbaf::http::serve` on 127.0.0.1:0 with a temporary
//! SQLite file (and, through `on_postgres`, a fresh PostgreSQL database), driven over HTTP with
//! reqwest.

use std::path::PathBuf;

use mupqbaf::http::Config;
use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

/// Strengths are computed in closed form below; 1e-12 absorbs only float rounding of a few
/// operations on values near 0.5.
const EPS: f64 = 1e-12;

/// A fresh database on this run's backend (tests/support/database.rs) and its name.
fn temp_db() -> (database::TestDb, PathBuf) {
    let db = database::TestDb::new();
    let path = db.path().to_path_buf();
    (db, path)
}

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

fn strength(reply: &Reply, option: &str) -> f64 {
    reply.body["decision"]["strengths"][option]
        .as_f64()
        .unwrap()
}

/// Paper Example 1 (Sec. 5.3): caregiver for repeating, care recipient against.
fn example1_session() -> Value {
    json!({
        "framework": "frailty-repeat",
        "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}},
        "actor": "tablet"
    })
}

#[tokio::test]
async fn example_1_t3_activates_and_t1_follows() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;

    let created = s.post("/v1/sessions", example1_session()).await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap().to_string();
    assert_eq!(created.header("location"), format!("/v1/sessions/{id}"));
    assert_eq!(created.header("etag"), "\"1\"");
    assert_eq!(created.body["version"], 1);
    assert_eq!(created.body["decision"]["selected"], "r");
    assert_eq!(created.body["decision"]["case"], "C.1");
    // E(r) = 0.5 + 0.5 − 0.5 = 0.5 → σ(r) = 0.5 + 0.5·0.25/1.25 = 0.6.
    assert!((strength(&created, "r") - 0.6).abs() < EPS);
    assert!((strength(&created, "not_r") - 0.4).abs() < EPS);
    assert_eq!(
        created.header("x-decision-id"),
        created.body["decision"]["decision_id"].as_str().unwrap()
    );
    assert_eq!(created.body["base_scores"].as_object().unwrap().len(), 23);

    let changed = s
        .patch_if(
            &format!("/v1/sessions/{id}"),
            json!({"activate": ["T3"], "actor": "robot-1"}),
            "\"1\"",
        )
        .await;
    assert_eq!(changed.status, StatusCode::OK, "{}", changed.text);
    assert_eq!(changed.header("etag"), "\"2\"");
    assert_eq!(changed.body["version"], 2);
    // T1 (any_supporter) follows its supporter T3.
    assert_eq!(
        changed.body["active"],
        json!(["T1", "T3", "CG4", "CG5", "CR3"])
    );
    assert_eq!(changed.body["explicit"], json!(["T3", "CG4", "CG5", "CR3"]));
    assert_eq!(changed.body["decision"]["selected"], "not_r");
    // σ(T1) = 0.6; E(r) = 1 − 0.5 − 0.6 = −0.1 → σ(r) = 0.5 − 0.5·0.01/1.01 ≈ 0.495.
    let r = 0.5 - 0.5 * 0.01 / 1.01;
    assert!((strength(&changed, "r") - r).abs() < EPS);
    assert!((strength(&changed, "not_r") - (1.0 - r)).abs() < EPS);

    let decision = s.get(&format!("/v1/sessions/{id}/decision")).await;
    assert_eq!(decision.status, StatusCode::OK);
    assert_eq!(decision.body["version"], 2);
    assert_eq!(
        decision.body["decision"]["decision_id"],
        changed.body["decision"]["decision_id"]
    );
    assert!((decision.body["strengths"]["T1"].as_f64().unwrap() - 0.6).abs() < EPS);
    assert!(decision.body["strengths"].get("T2").is_none());
    assert!(decision.body.get("explanation").is_none());

    let events = s.get(&format!("/v1/sessions/{id}/events")).await;
    assert_eq!(events.status, StatusCode::OK);
    let items = events.body["items"].as_array().unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(events.body["next"], Value::Null);
    assert_eq!(
        (&items[0]["version"], &items[0]["kind"], &items[0]["actor"]),
        (&json!(1), &json!("created"), &json!("tablet"))
    );
    assert_eq!(items[0]["change"]["activate"], json!(["CG4", "CG5", "CR3"]));
    assert_eq!(items[0]["decision"]["selected"], "r");
    assert_eq!(
        items[0]["decision"]["decision_id"],
        created.body["decision"]["decision_id"]
    );
    assert_eq!(
        (&items[1]["version"], &items[1]["actor"]),
        (&json!(2), &json!("robot-1"))
    );
    assert_eq!(
        items[1]["change"],
        json!({"activate": ["T3"], "actor": "robot-1"})
    );
    assert_eq!(items[1]["decision"]["selected"], "not_r");
    assert_eq!(
        items[1]["decision"]["decision_id"].as_str().unwrap(),
        changed.header("x-decision-id")
    );
    // UUID v7 ids sort by time.
    assert!(
        items[0]["decision"]["decision_id"].as_str().unwrap()
            < items[1]["decision"]["decision_id"].as_str().unwrap()
    );
    s.stop().await;
}

#[tokio::test]
async fn example_2_base_score_change_flips_the_decision() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s
        .post(
            "/v1/sessions",
            json!({
                "framework": "frailty-repeat",
                "active": ["CG1", "CR2"],
                "base_scores": {"CG1": 0.9, "CR2": 0.7},
                "preferences": {"caregiver": {"r": "-", "not_r": "+"},
                                "care_recipient": {"r": "+", "not_r": "-"}}
            }),
        )
        .await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap();
    assert_eq!(created.body["decision"]["selected"], "not_r");
    // E(r) = 0.7 − 0.9 = −0.2 → σ(r) = 0.5 − 0.5·0.04/1.04 ≈ 0.48 (paper: 0.48 / 0.52).
    let r = 0.5 - 0.5 * 0.04 / 1.04;
    assert!((strength(&created, "r") - r).abs() < EPS);
    assert!((strength(&created, "not_r") - (1.0 - r)).abs() < EPS);
    assert_eq!(created.body["base_scores"]["CG1"], 0.9);

    let changed = s
        .patch(
            &format!("/v1/sessions/{id}"),
            json!({"base_scores": {"CG1": 0.6}}),
        )
        .await;
    assert_eq!(changed.status, StatusCode::OK, "{}", changed.text);
    assert_eq!(changed.body["decision"]["selected"], "r");
    // E(r) = 0.7 − 0.6 = 0.1 → σ(r) = 0.5 + 0.5·0.01/1.01 ≈ 0.505 (paper: 0.505 / 0.495).
    let r = 0.5 + 0.5 * 0.01 / 1.01;
    assert!((strength(&changed, "r") - r).abs() < EPS);
    assert!((strength(&changed, "not_r") - (1.0 - r)).abs() < EPS);
    assert_eq!(changed.body["base_scores"]["CG1"], 0.6);
    assert_eq!(changed.body["base_scores"]["CR2"], 0.7);
    s.stop().await;
}

#[tokio::test]
async fn stale_if_match_is_412_and_changes_nothing() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let ok = s
        .patch_if(&path, json!({"activate": ["T2"]}), "\"1\"")
        .await;
    assert_eq!(ok.status, StatusCode::OK);
    let stale = s
        .patch_if(&path, json!({"activate": ["T3"]}), "\"1\"")
        .await;
    stale.problem(412);
    // The 412 carries the current ETag: the client learns the version without re-reading.
    assert_eq!(stale.header("etag"), "\"2\"");
    assert!(stale.body["detail"].as_str().unwrap().contains("\"2\""));
    // An unquoted tag is a malformed header (400), named as such (not "does not match version 2"),
    // with the current ETag.
    let bare = s.patch_if(&path, json!({"activate": ["T3"]}), "2").await;
    let p = bare.problem(400);
    assert_eq!(p["field"], "If-Match");
    assert!(p["type"].as_str().unwrap().ends_with("invalid-if-match"));
    assert_eq!(bare.header("etag"), "\"2\"");
    assert!(
        p["detail"].as_str().unwrap().contains("If-Match: \"2\""),
        "{}",
        bare.text
    );
    // Weak tags never match (strong comparison).
    s.patch_if(&path, json!({"activate": ["T3"]}), "W/\"2\"")
        .await
        .problem(412);
    let now = s.get(&path).await;
    assert_eq!(now.body["version"], 2);
    assert_eq!(now.header("etag"), "\"2\"");
    assert_eq!(now.body["explicit"], json!(["T2", "CG4", "CG5", "CR3"]));
    let events = s.get(&format!("{path}/events")).await;
    assert_eq!(events.body["items"].as_array().unwrap().len(), 2);
    let ok = s.patch_if(&path, json!({"activate": ["T3"]}), "*").await;
    assert_eq!(ok.body["version"], 3);
    // Conditional reads: 304 while the client's version is current, 200 once it is not.
    for p in [path.clone(), format!("{path}/decision?explain=true")] {
        let fresh = Reply::send(s.client().get(s.url(&p)).header("if-none-match", "\"3\"")).await;
        assert_eq!(fresh.status, StatusCode::NOT_MODIFIED, "{p}");
        assert_eq!(fresh.headers["etag"], "\"3\"");
        let stale = Reply::send(s.client().get(s.url(&p)).header("if-none-match", "\"2\"")).await;
        assert_eq!(stale.status, StatusCode::OK, "{p}");
    }
    s.stop().await;
}

#[tokio::test]
async fn every_error_class_is_a_problem_document() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());

    // 400: malformed JSON.
    let r = Reply::send(
        s.client()
            .patch(s.url(&path))
            .header("content-type", "application/json")
            .body("{\"activate\": ["),
    )
    .await;
    r.problem(400);
    // 415: not JSON.
    let r = Reply::send(
        s.client()
            .patch(s.url(&path))
            .header("content-type", "text/plain")
            .body("{}"),
    )
    .await;
    r.problem(415);
    // 413: larger than the 2 MiB default limit.
    let big = format!(
        "{{\"arguments\": [], \"pad\": \"{}\"}}",
        "x".repeat(3 << 20)
    );
    let r = Reply::send(
        s.client()
            .post(s.url("/v1/evaluate"))
            .header("content-type", "application/json")
            .body(big),
    )
    .await;
    let p = r.problem(413);
    assert!(
        p["detail"].as_str().unwrap().contains("2097152 bytes"),
        "{}",
        r.text
    );
    // 404: unknown route, unknown session, unknown framework.
    s.get("/v2/nothing").await.problem(404);
    s.get("/v1/sessions/0000").await.problem(404);
    s.get("/v1/sessions/0000/events").await.problem(404);
    s.patch("/v1/sessions/0000", json!({})).await.problem(404);
    s.get("/v1/frameworks/nope").await.problem(404);
    // 405: wrong method, with Allow.
    let r = s.send(Method::PUT, &path, None).await;
    r.problem(405);
    assert!(r.header("allow").contains("PATCH"), "{:?}", r.headers);
    s.send(Method::GET, "/v1/evaluate", None).await.problem(405);
    // 412: a revision conditional on a revision the framework is not at.
    let spec = s.get("/v1/frameworks/frailty-repeat").await.body;
    let mut spec: serde_json::Map<String, Value> = spec.as_object().unwrap().clone();
    for view_only in ["builtin", "created_at", "revision"] {
        spec.remove(view_only);
    }
    spec.insert("name".into(), json!("Renamed"));
    let p = s
        .send_with(
            Method::POST,
            "/v1/frameworks",
            Some(Value::Object(spec)),
            &[("if-match", "\"7\"")],
        )
        .await;
    p.problem(412);
    assert_eq!(p.header("etag"), "\"1\"");

    // 422 with the field (and ids) at fault; none of them changes the session.
    let cases = [
        (
            json!({"activate": ["CG4", "ghost", "spook"]}),
            "activate[1]",
        ),
        (json!({"deactivate": ["r"]}), "deactivate[0]"),
        (json!({"base_scores": {"CG1": 1.5}}), "base_scores.CG1"),
        (json!({"base_scores": {"CG1": -0.1}}), "base_scores.CG1"),
        (
            json!({"preferences": {"caregiver": {"T1": "+"}}}),
            "preferences.caregiver.T1",
        ),
        (
            json!({"preferences": {"nurse": {"r": "+"}}}),
            "preferences.nurse",
        ),
        (
            json!({"preferences": {"caregiver": {"r": "++"}}}),
            "preferences.caregiver.r",
        ),
        (json!({"add_arguments": [{"id": "X"}]}), "add_relations"),
        (
            json!({"add_relations": [{"type": "attack", "from": "r", "to": "T1"}]}),
            "add_relations",
        ),
        (
            json!({"add_relations": [{"type": "attack", "from": "CG1", "to": "zz"}]}),
            "add_relations[0].to",
        ),
        (json!({"activat": ["T3"]}), "activat"),
        (json!({"tie_policy": "prefer:maybe"}), "tie_policy"),
        (json!({"semantics": "astrology"}), "semantics"),
    ];
    for (body, field) in cases {
        let r = s.patch(&path, body.clone()).await;
        assert_eq!(r.problem(422)["field"], field, "{body}");
    }
    let r = s
        .patch(&path, json!({"activate": ["CG4", "ghost", "spook"]}))
        .await;
    assert_eq!(r.body["arguments"], json!(["ghost", "spook"]));
    let r = s.patch(&path, json!({"deactivate": ["r"]})).await;
    assert_eq!(r.body["argument"], "r");
    let unchanged = s.get(&path).await;
    assert_eq!(unchanged.body["version"], 1);

    // 422 on creation and queries.
    let r = s.post("/v1/sessions", json!({"framework": "nope"})).await;
    assert_eq!(r.problem(422)["field"], "framework");
    let r = s
        .post(
            "/v1/sessions",
            json!({"framework": "frailty-repeat", "active": ["CG9"]}),
        )
        .await;
    assert_eq!(r.problem(422)["field"], "active[0]");
    let r = s.get("/v1/sessions?limit=0").await;
    assert_eq!(r.problem(422)["field"], "limit");
    let r = s.get("/v1/sessions?cursor=zz").await;
    assert_eq!(r.problem(422)["field"], "cursor");
    let r = s.get(&format!("{path}/decision?explian=true")).await;
    assert_eq!(r.problem(422)["field"], "query");
    let r = s.get(&format!("{path}/decision?explain=maybe")).await;
    assert_eq!(r.problem(422)["field"], "explain");
    // A framework violating the structure rules names the offending argument.
    let r = s
        .post(
            "/v1/frameworks",
            json!({"id": "bad", "name": "Bad", "options": [{"id": "a"}, {"id": "b"}],
                   "arguments": [{"id": "x"}], "relations": [{"type": "attack", "from": "a", "to": "x"}]}),
        )
        .await;
    assert_eq!(r.problem(422)["argument"], "a");
    assert_eq!(
        s.get("/v1/frameworks/bad").await.status,
        StatusCode::NOT_FOUND
    );
    s.stop().await;
}

#[tokio::test]
async fn frameworks_are_created_listed_and_used() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let spec = json!({
        "id": "speed", "name": "Robot speed",
        "options": [{"id": "fast"}, {"id": "slow"}],
        "users": [{"id": "nurse"}, {"id": "patient"}],
        "arguments": [{"id": "busy", "owner": "nurse"}, {"id": "dizzy", "owner": "patient", "base_score": 0.8}],
        "relations": [{"type": "support", "from": "busy", "to": "fast"},
                      {"type": "support", "from": "dizzy", "to": "slow"},
                      {"type": "attack", "from": "dizzy", "to": "fast"}],
        "tie_policy": "prefer:slow"
    });
    let r = s.post("/v1/frameworks", spec).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    assert_eq!(r.header("location"), "/v1/frameworks/speed");
    assert_eq!(r.body["builtin"], false);
    let listed = s.get("/v1/frameworks?limit=1").await;
    assert_eq!(listed.body["items"][0]["id"], "frailty-repeat");
    let next = listed.body["next"].as_str().unwrap();
    let page2 = s
        .get(&format!("/v1/frameworks?limit=1&cursor={next}"))
        .await;
    // The built-ins first in id order (robot-speed is the second built-in), then the new one.
    assert_eq!(page2.body["items"][0]["id"], "robot-speed");
    assert_eq!(page2.body["items"][0]["builtin"], true);
    let next = page2.body["next"].as_str().unwrap();
    let page3 = s
        .get(&format!("/v1/frameworks?limit=1&cursor={next}"))
        .await;
    assert_eq!(page3.body["items"][0]["id"], "speed");
    assert_eq!(page3.body["next"], Value::Null);

    // Nothing active: both options at 0.5, a tie resolved by prefer:slow.
    let created = s.post("/v1/sessions", json!({"framework": "speed"})).await;
    assert_eq!(created.body["decision"]["status"], "tie");
    assert_eq!(created.body["decision"]["selected"], "slow");
    assert_eq!(created.body["decision"]["tied"], json!(["fast", "slow"]));
    assert_eq!(
        created.body["preferences"],
        json!({"nurse": {"fast": "0", "slow": "0"}, "patient": {"fast": "0", "slow": "0"}})
    );
    s.stop().await;
}

#[tokio::test]
async fn session_changes_add_arguments_and_relations() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    // A new caregiver argument attacking CR3, activated in the same change set.
    let r = s
        .patch(
            &path,
            json!({"add_arguments": [{"id": "CG6", "owner": "caregiver", "base_score": 1.0}],
                   "add_relations": [{"type": "attack", "from": "CG6", "to": "CR3"}],
                   "activate": ["CG6"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["added_arguments"][0]["id"], "CG6");
    assert_eq!(r.body["base_scores"]["CG6"], 1.0);
    // σ(CR3) = 0.5 − 0.5·1/2 = 0.25; E(r) = 1 − 0.25 = 0.75 → σ(r) = 0.5 + 0.5·0.5625/1.5625.
    let r_strength = 0.5 + 0.5 * 0.5625 / 1.5625;
    assert!((strength(&r, "r") - r_strength).abs() < EPS);
    // Deactivating an option is refused; deactivating CG6 restores example 1.
    let r = s.patch(&path, json!({"deactivate": ["CG6"]})).await;
    assert!((strength(&r, "r") - 0.6).abs() < EPS);
    assert_eq!(r.body["version"], 3);
    s.stop().await;
}

#[tokio::test]
async fn explained_decision_and_analysis() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    s.patch(&path, json!({"activate": ["T3"]})).await;

    let r = s
        .get(&format!(
            "{path}/decision?explain=true&counterfactuals=true"
        ))
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let e = &r.body["explanation"];
    assert_eq!(e["method"], "exact");
    let relations = e["relations"].as_array().unwrap();
    // Active relations: T3→T1, T1→r, T1→not_r, CG4/CG5/CR3 → r and not_r.
    assert_eq!(relations.len(), 9);
    // Efficiency (SPEC §6): contributions to an option sum to σ(o) − τ(o).
    for option in ["r", "not_r"] {
        let sum: f64 = relations
            .iter()
            .map(|rel| rel["contributions"][option].as_f64().unwrap())
            .sum();
        let sigma = r.body["strengths"][option].as_f64().unwrap();
        assert!((sum - (sigma - 0.5)).abs() < 1e-9, "{option}: {sum}");
    }
    assert!(!e["summary"].as_str().unwrap().is_empty());
    assert!(e["counterfactuals"].is_array());
    let plain = s.get(&format!("{path}/decision?explain=true")).await;
    assert!(plain.body["explanation"].get("counterfactuals").is_none());

    // Combinations over CG4 and CR3 with nothing else active (conflict case: both options are
    // candidates): neither or both balance r and not_r (tie); CG4 alone selects r, CR3 alone not_r.
    s.patch(&path, json!({"deactivate": ["T3", "CG5"]})).await;
    let r = s
        .post(
            &format!("{path}/analysis/combinations"),
            json!({"vary": ["CG4", "CR3"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["patterns"], 4);
    assert_eq!(r.body["outcomes"], json!({"r": 1, "not_r": 1, "tie": 2}));
    let r = s
        .post(
            &format!("{path}/analysis/sweep"),
            json!({"argument": "CG1", "from": 0.0, "to": 1.0, "step": 0.25, "vary": ["CG4"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["points"].as_array().unwrap().len(), 5);
    s.patch(&path, json!({})).await;
    s.stop().await;
}

#[tokio::test]
async fn the_pattern_limit_refuses_large_analyses() {
    let (_dir, db) = temp_db();
    let s = Server::builder()
        .at(&db)
        .config(|c| Config {
            max_patterns: 4,
            ..c
        })
        .start()
        .await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let ok = s
        .post(
            &format!("{path}/analysis/combinations"),
            json!({"vary": ["CG4", "CR3"]}),
        )
        .await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text);
    let refused = s
        .post(
            &format!("{path}/analysis/combinations"),
            json!({"vary": ["CG4", "CR3", "CG5"]}),
        )
        .await;
    assert_eq!(refused.status.as_u16(), 422, "{}", refused.text);
    s.stop().await;
}

#[tokio::test]
async fn lists_paginate_and_filter() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    s.post(
        "/v1/frameworks",
        json!({"id": "tiny", "name": "Tiny", "options": [{"id": "a"}, {"id": "b"}]}),
    )
    .await;
    let mut ids = Vec::new();
    for i in 0..5 {
        let framework = if i == 2 { "tiny" } else { "frailty-repeat" };
        let r = s
            .post("/v1/sessions", json!({"framework": framework}))
            .await;
        assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
        ids.push(r.body["id"].as_str().unwrap().to_string());
    }
    let mut seen = Vec::new();
    let mut url = "/v1/sessions?limit=2".to_string();
    loop {
        let page = s.get(&url).await;
        assert_eq!(page.status, StatusCode::OK, "{}", page.text);
        let items = page.body["items"].as_array().unwrap();
        assert!(items.len() <= 2);
        seen.extend(items.iter().map(|i| i["id"].as_str().unwrap().to_string()));
        match page.body["next"].as_str() {
            Some(next) => url = format!("/v1/sessions?limit=2&cursor={next}"),
            None => break,
        }
    }
    // Newest first.
    let mut newest_first = ids.clone();
    newest_first.reverse();
    assert_eq!(seen, newest_first);
    let tiny = s.get("/v1/sessions?framework=tiny").await;
    let items = tiny.body["items"].as_array().unwrap();
    assert_eq!(items.len(), 1);
    assert_eq!(items[0]["id"], ids[2].as_str());
    assert_eq!(items[0]["decision"]["status"], "tie");
    // limit above 1000 is clamped, not refused.
    let all = s.get("/v1/sessions?limit=5000").await;
    assert_eq!(all.body["items"].as_array().unwrap().len(), 5);

    // Events page in ascending version.
    let path = format!("/v1/sessions/{}", ids[0]);
    for t in ["T2", "T3", "T4"] {
        s.patch(&path, json!({"activate": [t]})).await;
    }
    let mut versions = Vec::new();
    let mut url = format!("{path}/events?limit=1");
    loop {
        let page = s.get(&url).await;
        let items = page.body["items"].as_array().unwrap();
        versions.extend(items.iter().map(|e| e["version"].as_i64().unwrap()));
        match page.body["next"].as_str() {
            Some(next) => url = format!("{path}/events?limit=1&cursor={next}"),
            None => break,
        }
    }
    assert_eq!(versions, [1, 2, 3, 4]);
    // A sessions cursor is not an events cursor.
    let first = s.get("/v1/sessions?limit=1").await;
    let cursor = first.body["next"].as_str().unwrap();
    let r = s.get(&format!("{path}/events?cursor={cursor}")).await;
    assert_eq!(r.problem(422)["field"], "cursor");

    // Delete: a stale If-Match is refused; then 204, and the session is gone with its events.
    let r = Reply::send(s.client().delete(s.url(&path)).header("if-match", "\"1\"")).await;
    r.problem(412);
    assert_eq!(s.get(&path).await.status, StatusCode::OK);
    let r = Reply::send(s.client().delete(s.url(&path)).header("if-match", "\"4\"")).await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    s.get(&path).await.problem(404);
    let r = s
        .send(Method::DELETE, &format!("/v1/sessions/{}", ids[1]), None)
        .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    s.get(&format!("{path}/events")).await.problem(404);
    s.send(Method::DELETE, &path, None).await.problem(404);
    s.stop().await;
}

#[tokio::test]
async fn concurrent_changes_are_serialised_without_losing_any() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let ids = [
        "T2", "T3", "T4", "T5", "T6", "T7", "T8", "CG1", "CG2", "CR1",
    ];
    let url = s.url(&path);
    let tasks: Vec<_> = ids
        .iter()
        .map(|a| {
            let client = s.client().clone();
            let url = url.clone();
            let body = json!({"activate": [a]});
            tokio::spawn(async move { Reply::send(client.patch(url).json(&body)).await.status })
        })
        .collect();
    for t in tasks {
        assert_eq!(t.await.unwrap(), StatusCode::OK);
    }
    let now = s.get(&path).await;
    assert_eq!(now.body["version"], 11);
    let explicit = now.body["explicit"].as_array().unwrap();
    assert_eq!(explicit.len(), 3 + ids.len());
    let events = s.get(&format!("{path}/events")).await;
    let versions: Vec<i64> = events.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["version"].as_i64().unwrap())
        .collect();
    assert_eq!(versions, (1..=11).collect::<Vec<_>>());
    s.stop().await;
}

#[tokio::test]
async fn a_restart_on_the_same_file_keeps_sessions_and_versions() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let path = format!("/v1/sessions/{id}");
    let changed = s.patch(&path, json!({"activate": ["T3"]})).await;
    s.post(
        "/v1/frameworks",
        json!({"id": "kept", "name": "Kept", "options": [{"id": "a"}]}),
    )
    .await;
    let before = s.get(&path).await.body;
    s.stop().await;

    let s = Server::builder().at(&db).start().await;
    let after = s.get(&path).await;
    assert_eq!(after.status, StatusCode::OK);
    assert_eq!(after.body, before);
    assert_eq!(after.header("etag"), "\"2\"");
    assert_eq!(
        after.body["decision"]["decision_id"],
        changed.body["decision"]["decision_id"]
    );
    assert_eq!(s.get("/v1/frameworks/kept").await.status, StatusCode::OK);
    let events = s.get(&format!("{path}/events")).await;
    assert_eq!(events.body["items"].as_array().unwrap().len(), 2);
    // The log continues where it stopped.
    let next = s
        .patch_if(&path, json!({"activate": ["T4"]}), "\"2\"")
        .await;
    assert_eq!(next.body["version"], 3);
    s.stop().await;
}

#[tokio::test]
async fn operations_endpoints() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let r = s.get("/healthz").await;
    assert_eq!((r.status, r.text.as_str()), (StatusCode::OK, "ok\n"));
    assert_eq!(s.get("/readyz").await.status, StatusCode::OK);
    s.post("/v1/sessions", example1_session()).await;
    let created = s.post("/v1/sessions", example1_session()).await;
    s.get(&format!(
        "/v1/sessions/{}",
        created.body["id"].as_str().unwrap()
    ))
    .await;
    s.get("/nowhere").await;
    let m = s.get("/metrics").await;
    assert!(m.header("content-type").starts_with("text/plain"));
    assert!(m.text.contains(
        "mupqbaf_http_requests_total{method=\"POST\",route=\"/v1/sessions\",status=\"201\"} 2"
    ));
    assert!(m.text.contains(
        "mupqbaf_http_requests_total{method=\"GET\",route=\"/v1/sessions/{id}\",status=\"200\"} 1"
    ));
    assert!(m.text.contains("route=\"unmatched\",status=\"404\"} 1"));
    assert!(
        m.text
            .contains("mupqbaf_decisions_total{outcome=\"resolved\"} 2")
    );
    assert!(m.text.contains(
        "mupqbaf_http_request_duration_seconds_count{method=\"POST\",route=\"/v1/sessions\"} 2"
    ));
    let docs = s.get("/docs/").await;
    assert_eq!(docs.status, StatusCode::OK);
    assert!(
        docs.text.contains("swagger"),
        "{}",
        &docs.text[..200.min(docs.text.len())]
    );

    // Stateless evaluation counts its decision too.
    let body: Value =
        serde_json::from_str(include_str!("../examples/evaluate-example1.json")).unwrap();
    let r = s.post("/v1/evaluate", body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["decision"]["selected"], "not_r");
    s.stop().await;
}

#[tokio::test]
async fn the_served_and_committed_openapi_documents_match_the_code() {
    let generated = mupqbaf::http::openapi_json();
    let committed = include_str!("../openapi/openapi.json");
    assert!(
        generated == committed,
        "openapi/openapi.json is stale: run `cargo run -- openapi > openapi/openapi.json`"
    );
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let served = s.get("/openapi.json").await;
    assert_eq!(served.text, committed);
    let doc = &served.body;
    assert!(doc["openapi"].as_str().unwrap().starts_with("3.1"));
    // Every API.md path is documented, each error with a problem document.
    for path in [
        "/v1/evaluate",
        "/v1/frameworks",
        "/v1/frameworks/{id}",
        "/v1/sessions",
        "/v1/sessions/{id}",
        "/v1/sessions/{id}/decision",
        "/v1/sessions/{id}/events",
        "/v1/sessions/{id}/analysis/combinations",
        "/v1/sessions/{id}/analysis/sweep",
        "/healthz",
        "/readyz",
        "/metrics",
        "/openapi.json",
    ] {
        assert!(doc["paths"].get(path).is_some(), "{path} undocumented");
    }
    let patch = &doc["paths"]["/v1/sessions/{id}"]["patch"]["responses"];
    for status in ["200", "400", "404", "412", "413", "415", "422", "500"] {
        assert!(patch.get(status).is_some(), "PATCH {status} undocumented");
    }
    assert!(
        patch["412"]["content"]
            .get("application/problem+json")
            .is_some()
    );
    assert!(
        doc["paths"]["/v1/frameworks"]["post"]["responses"]
            .get("409")
            .is_some()
    );
    s.stop().await;
}

#[tokio::test]
async fn cors_allows_only_the_configured_origins() {
    let (_dir, db) = temp_db();
    let s = Server::builder()
        .at(&db)
        .config(|c| Config {
            cors_origins: vec!["https://tablet.example.org".into()],
            ..c
        })
        .start()
        .await;
    let preflight = Reply::send(
        s.client()
            .request(Method::OPTIONS, s.url("/v1/sessions/x"))
            .header("origin", "https://tablet.example.org")
            .header("access-control-request-method", "PATCH")
            .header(
                "access-control-request-headers",
                "if-match, if-none-match, authorization, last-event-id, idempotency-key, content-type",
            ),
    )
    .await;
    assert!(preflight.status.is_success());
    let h = &preflight.headers;
    let allowed = h["access-control-allow-headers"]
        .to_str()
        .unwrap()
        .to_ascii_lowercase();
    for name in [
        "if-match",
        "if-none-match",
        "authorization",
        "last-event-id",
        "idempotency-key",
    ] {
        assert!(allowed.contains(name), "{name} not in {allowed}");
    }
    assert_eq!(
        h["access-control-allow-origin"],
        "https://tablet.example.org"
    );
    assert!(
        h["access-control-allow-methods"]
            .to_str()
            .unwrap()
            .contains("PATCH")
    );
    let r = Reply::send(
        s.client()
            .get(s.url("/healthz"))
            .header("origin", "https://tablet.example.org"),
    )
    .await;
    let expose = r.headers["access-control-expose-headers"]
        .to_str()
        .unwrap()
        .to_ascii_lowercase();
    assert!(
        ["etag", "x-decision-id", "location", "retry-after"]
            .iter()
            .all(|name| expose.contains(name)),
        "{expose}"
    );
    let r = Reply::send(
        s.client()
            .get(s.url("/healthz"))
            .header("origin", "https://evil.example.com"),
    )
    .await;
    assert!(r.headers.get("access-control-allow-origin").is_none());
    s.stop().await;

    // Without configured origins there are no CORS headers at all.
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let r = Reply::send(
        s.client()
            .get(s.url("/healthz"))
            .header("origin", "https://tablet.example.org"),
    )
    .await;
    assert!(r.headers.get("access-control-allow-origin").is_none());
    s.stop().await;
}

#[tokio::test]
async fn uncached_and_evicting_servers_give_the_same_answers() {
    for capacity in [0, 1] {
        let (_dir, db) = temp_db();
        let s = Server::builder()
            .at(&db)
            .config(|c| Config {
                session_cache: capacity,
                ..c
            })
            .start()
            .await;
        let a = s.post("/v1/sessions", example1_session()).await;
        let b = s
            .post("/v1/sessions", json!({"framework": "frailty-repeat"}))
            .await;
        let pa = format!("/v1/sessions/{}", a.body["id"].as_str().unwrap());
        let pb = format!("/v1/sessions/{}", b.body["id"].as_str().unwrap());
        let changed = s.patch(&pa, json!({"activate": ["T3"]})).await;
        assert_eq!(changed.body["decision"]["selected"], "not_r");
        // With capacity 1, reading b evicts a; a is then rebuilt from the database.
        assert_eq!(s.get(&pb).await.body["decision"]["status"], "tie");
        let d = s.get(&format!("{pa}/decision?explain=true")).await;
        assert_eq!(d.body["version"], 2, "capacity {capacity}");
        assert_eq!(d.body["decision"]["selected"], "not_r");
        assert!((d.body["strengths"]["T1"].as_f64().unwrap() - 0.6).abs() < EPS);
        assert_eq!(d.body["explanation"]["method"], "exact");
        s.send(Method::DELETE, &pa, None).await;
        s.get(&pa).await.problem(404);
        s.get(&format!("{pa}/decision")).await.problem(404);
        s.stop().await;
    }
}

#[tokio::test]
async fn concurrent_conditional_changes_have_exactly_one_winner() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let url = s.url(&format!(
        "/v1/sessions/{}",
        created.body["id"].as_str().unwrap()
    ));
    let tasks: Vec<_> = ["T2", "T3", "T4", "T5", "T6"]
        .iter()
        .map(|a| {
            let client = s.client().clone();
            let url = url.clone();
            let body = json!({"activate": [a]});
            tokio::spawn(async move {
                let r =
                    Reply::send(client.patch(url).header("if-match", "\"1\"").json(&body)).await;
                r.status.as_u16()
            })
        })
        .collect();
    let mut statuses = Vec::new();
    for t in tasks {
        statuses.push(t.await.unwrap());
    }
    statuses.sort();
    assert_eq!(statuses, [200, 412, 412, 412, 412]);
    let now = Reply::send(s.client().get(&url)).await;
    assert_eq!(now.body["version"], 2);
    assert_eq!(now.body["explicit"].as_array().unwrap().len(), 4);
    s.stop().await;
}

#[tokio::test]
async fn graceful_shutdown_finishes_in_flight_requests() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let url = s.url(&format!(
        "/v1/sessions/{}/analysis/sweep",
        created.body["id"].as_str().unwrap()
    ));
    // Every free argument (2^20 patterns) at 11 base scores of T1: still running when the shutdown
    // starts.
    let vary = [
        "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T2b", "CG1", "CG2", "CG3", "CG4", "CG5", "CR1",
        "CR2", "CR3", "CR4", "CR5", "CR6", "CR7",
    ];
    let client = s.client().clone();
    let request = tokio::spawn(async move {
        let r =
            Reply::send(client.post(url).json(
                &json!({"argument": "T1", "from": 0.0, "to": 1.0, "step": 0.1, "vary": vary}),
            ))
            .await;
        (r.status, serde_json::from_str::<Value>(&r.text).unwrap())
    });
    tokio::time::sleep(std::time::Duration::from_millis(30)).await;
    s.stop().await;
    let (status, body) = request.await.unwrap();
    assert_eq!(status, StatusCode::OK);
    let points = body["points"].as_array().unwrap();
    assert_eq!(points.len(), 11);
    assert_eq!(points[10]["patterns"], 1 << 20);
}

#[tokio::test]
async fn every_response_carries_a_request_id_and_problems_name_it() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    // A made-up id: a UUID v7, different per request.
    let a = s.get("/healthz").await;
    let b = s.get("/healthz").await;
    assert_eq!(a.header("x-request-id").len(), 36);
    assert_ne!(a.header("x-request-id"), b.header("x-request-id"));
    // A client's plausible id is kept, and is the problem document's `instance`.
    let r = Reply::send(
        s.client()
            .get(s.url("/v1/sessions/nope"))
            .header("x-request-id", "robot-7.req-42"),
    )
    .await;
    assert_eq!(r.header("x-request-id"), "robot-7.req-42");
    assert_eq!(r.problem(404)["instance"], "robot-7.req-42");
    // An implausible one (spaces, quotes) is replaced, not echoed.
    let r = Reply::send(
        s.client()
            .get(s.url("/v1/frameworks/nope"))
            .header("x-request-id", "a \"b\""),
    )
    .await;
    assert_eq!(r.header("x-request-id").len(), 36);
    r.problem(404);
    // Errors made outside the handlers (unknown route, 405) carry it too.
    s.get("/nowhere").await.problem(404);
    s.send(Method::PUT, "/v1/sessions", None).await.problem(405);
    s.stop().await;
}

#[tokio::test]
async fn bodies_are_one_json_object_and_a_change_must_change_something() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let raw = |method: Method, path: &str, body: &'static str| {
        s.client()
            .request(method, s.url(path))
            .header("content-type", "application/json")
            .body(body)
    };
    // Data after the document is not ignored.
    let r = Reply::send(raw(
        Method::PATCH,
        &path,
        r#"{"activate": ["T3"]} {"x": 1}"#,
    ))
    .await;
    let p = r.problem(400);
    assert!(
        p["detail"].as_str().unwrap().contains("after the JSON"),
        "{}",
        r.text
    );
    assert!(p.get("field").is_none(), "{}", r.text);
    // A top-level array is not read as an object (it used to create a session).
    let r = Reply::send(raw(Method::POST, "/v1/sessions", r#"["frailty-repeat"]"#)).await;
    let p = r.problem(422);
    assert!(
        p["detail"].as_str().unwrap().contains("not an array"),
        "{}",
        r.text
    );
    let r = Reply::send(raw(Method::POST, "/v1/evaluate", "42")).await;
    r.problem(422);
    let list = s.get("/v1/sessions").await;
    assert_eq!(list.body["items"].as_array().unwrap().len(), 1);
    // A change set that changes nothing writes no event and no version.
    for body in [
        json!({}),
        json!({"actor": "robot-1"}),
        json!({"activate": [], "base_scores": {}}),
    ] {
        let r = s.patch(&path, body.clone()).await;
        let p = r.problem(422);
        assert!(
            p["type"].as_str().unwrap().ends_with("empty-change"),
            "{body}: {}",
            r.text
        );
    }
    let now = s.get(&path).await;
    assert_eq!(now.body["version"], 1);
    s.stop().await;
}

#[tokio::test]
async fn null_is_not_absent_in_session_bodies() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let mut body = example1_session();
    body["tie_policy"] = Value::Null;
    let r = s.post("/v1/sessions", body).await;
    assert_eq!(r.problem(422)["field"], "tie_policy", "{}", r.text);
    let created = s.post("/v1/sessions", example1_session()).await;
    let path = format!("/v1/sessions/{}", created.body["id"].as_str().unwrap());
    let r = s
        .patch(&path, json!({"activate": ["T3"], "actor": null}))
        .await;
    assert_eq!(r.problem(422)["field"], "actor", "{}", r.text);
    let r = s.patch(&path, json!({"activate": null})).await;
    assert_eq!(r.problem(422)["field"], "activate", "{}", r.text);
    assert_eq!(s.get(&path).await.body["version"], 1);
    s.stop().await;
}
