//! One rule chain, every path (issue 20): the same refused body sent through `PATCH
//! /v1/sessions/{id}`, `POST /v1/sessions/{id}/what-if` and, where the interaction's change has
//! the field, `PATCH /v1/interactions/{id}`, must be refused with the same status, problem
//! `type`, `field` and `limit`, and must change nothing. Each row is one refusal kind, including
//! each growth limit (what-if once skipped them).

use mupqbaf::api::limits::Limits;
use reqwest::Method;
use serde_json::{Value, json};

use crate::support::server::Server;

async fn start(limits: Limits) -> Server {
    Server::builder()
        .config(|c| mupqbaf::http::Config { limits, ..c })
        .start()
        .await
}

/// Sends `body` with `method`; the status and the JSON answer (each checked against the OpenAPI
/// document by the harness).
async fn send(s: &Server, method: Method, path: &str, body: &Value) -> (u16, Value) {
    let r = s.send(method, path, Some(body.clone())).await;
    (r.status.as_u16(), r.body.clone())
}

/// The parts of a problem document every path must agree on.
fn refusal(status: u16, body: &Value) -> Value {
    json!({
        "status": status,
        "type": body["type"],
        "field": body["field"],
        "argument": body["argument"],
        "limit": body["limit"],
    })
}

fn paper_preferences() -> Value {
    json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
}

fn speed_preferences() -> Value {
    json!({"caregiver": {"fast": "+", "very_slow": "-"}, "care_recipient": {"fast": "-", "very_slow": "+"}})
}

#[tokio::test]
async fn patch_what_if_and_interactions_refuse_the_same_bodies_alike() {
    let s = start(Limits {
        max_session_added_arguments: 2,
        max_session_added_relations: 2,
        ..Limits::default()
    })
    .await;
    let (status, created) = send(
        &s,
        Method::POST,
        "/v1/interactions",
        &json!({
            "features": {
                "repeat": {"framework": "frailty-repeat", "preferences": paper_preferences()},
                "speed": {"framework": "robot-speed", "preferences": speed_preferences()}
            },
            "active": ["CG4", "CG5", "CR3", "CGS1", "CGS2", "CRS2"]
        }),
    )
    .await;
    assert_eq!(status, 201, "{created}");
    let ix = created["id"].as_str().unwrap().to_string();
    let feature = created["features"]["repeat"]["session"]
        .as_str()
        .unwrap()
        .to_string();
    let (status, plain) = send(
            &s,
            Method::POST,
            "/v1/sessions",
            &json!({"framework": "frailty-repeat", "active": ["CG4"], "preferences": paper_preferences()}),
        )
        .await;
    assert_eq!(status, 201, "{plain}");
    let plain = plain["id"].as_str().unwrap().to_string();

    let arg = |id: &str| json!({"id": id, "owner": "task", "base_score": 0.5});
    let rel = |from: &str| json!({"type": "support", "from": from, "to": "r"});
    // (what the row checks, the body, also an interaction change?, the kind expected)
    let rows: Vec<(&str, Value, bool, &str)> = vec![
        (
            "growth: arguments",
            json!({"add_arguments": [arg("X1"), arg("X2"), arg("X3")]}),
            false,
            "limit-exceeded",
        ),
        (
            "growth: relations",
            json!({"add_relations": [rel("CG4"), rel("CG5"), rel("CR3")]}),
            false,
            "limit-exceeded",
        ),
        ("empty change", json!({}), true, "empty-change"),
        (
            "unknown argument",
            json!({"activate": ["NOPE"]}),
            true,
            "unknown-argument",
        ),
        (
            "base score out of range",
            json!({"base_scores": {"CG4": 1.5}}),
            true,
            "invalid-value",
        ),
        (
            "an option activated",
            json!({"activate": ["r"]}),
            true,
            "invalid-value",
        ),
        (
            "both activated and deactivated",
            json!({"activate": ["CG5"], "deactivate": ["CG5"]}),
            true,
            "invalid-value",
        ),
        (
            "an argument the framework has",
            json!({"add_arguments": [arg("CG4")]}),
            false,
            "duplicate-argument",
        ),
        (
            "a relation the framework has",
            json!({"add_relations": [{"type": "attack", "from": "CG4", "to": "not_r"}]}),
            false,
            "duplicate-relation",
        ),
        (
            "a support where an attack is",
            json!({"add_relations": [{"type": "support", "from": "CG4", "to": "not_r"}]}),
            false,
            "attack-and-support",
        ),
        (
            "an argument with no path to an option",
            json!({"add_arguments": [arg("X9")]}),
            false,
            "invalid-structure",
        ),
        (
            "a relation from an unknown argument",
            json!({"add_relations": [{"type": "support", "from": "NOPE", "to": "r"}]}),
            false,
            "unknown-argument",
        ),
        (
            "a bad actor",
            json!({"activate": ["CG5"], "actor": ""}),
            true,
            "invalid-value",
        ),
        // Unknown observations (issue 25): read as POST /v1/evaluate reads them, on every path.
        (
            "an option unknown",
            json!({"unknown": ["r"]}),
            true,
            "invalid-value",
        ),
        (
            "an active argument unknown",
            json!({"unknown": ["CG4"]}),
            true,
            "invalid-value",
        ),
        (
            "an unknown that is no argument",
            json!({"unknown": ["NOPE"]}),
            true,
            "invalid-value",
        ),
        (
            "an unknown named twice",
            json!({"unknown": ["CG1", "CG1"]}),
            true,
            "invalid-value",
        ),
        (
            "an unknown activated by the same change",
            json!({"unknown": ["CG1"], "activate": ["CG1"]}),
            true,
            "invalid-value",
        ),
        (
            "a prior out of range",
            json!({"unknown": ["CG1"], "p_active": [1.5]}),
            true,
            "invalid-value",
        ),
        (
            "priors of another count",
            json!({"unknown": ["CG1"], "p_active": [0.5, 0.5]}),
            true,
            "invalid-value",
        ),
        (
            "priors without unknowns",
            json!({"p_active": [0.5]}),
            true,
            "invalid-value",
        ),
        (
            "more unknowns than a session holds",
            json!({"unknown": (0..21).map(|i| format!("U{i}")).collect::<Vec<_>>()}),
            false,
            "invalid-value",
        ),
        (
            "an order over another user's argument",
            json!({"orders": {"caregiver": "CG4 > CR3"}}),
            false,
            "invalid-value",
        ),
        (
            "an extraction without orders",
            json!({"extraction": "linear"}),
            false,
            "invalid-value",
        ),
    ];
    for (what, body, on_interaction, kind) in &rows {
        let patch = send(&s, Method::PATCH, &format!("/v1/sessions/{plain}"), body).await;
        let what_if = send(
            &s,
            Method::POST,
            &format!("/v1/sessions/{plain}/what-if"),
            body,
        )
        .await;
        let expected = refusal(patch.0, &patch.1);
        assert!(
            patch.1["type"].as_str().unwrap_or("").ends_with(kind),
            "{what}: PATCH answered {}",
            patch.1
        );
        assert_eq!(refusal(what_if.0, &what_if.1), expected, "{what}: what-if");
        // A feature's own change of its own arguments passes the same chain.
        let feature_patch = send(&s, Method::PATCH, &format!("/v1/sessions/{feature}"), body).await;
        assert_eq!(
            refusal(feature_patch.0, &feature_patch.1),
            expected,
            "{what}: PATCH of a feature session"
        );
        if *on_interaction {
            let ix_patch = send(&s, Method::PATCH, &format!("/v1/interactions/{ix}"), body).await;
            assert_eq!(
                refusal(ix_patch.0, &ix_patch.1),
                expected,
                "{what}: PATCH of the interaction"
            );
        }
    }
    // The interaction rules: a feature's own change of a shared observation or of its link
    // labels is refused by PATCH and what-if alike.
    for (body, field, kind) in [
        (
            json!({"activate": ["T3"]}),
            "activate[0]",
            "shared-observation",
        ),
        (
            json!({"labels": {"interaction": null}}),
            "labels.interaction",
            "interaction-label",
        ),
        (
            json!({"unknown": ["T2", "T3"]}),
            "unknown[0]",
            "shared-observation",
        ),
    ] {
        let patch = send(&s, Method::PATCH, &format!("/v1/sessions/{feature}"), &body).await;
        let what_if = send(
            &s,
            Method::POST,
            &format!("/v1/sessions/{feature}/what-if"),
            &body,
        )
        .await;
        assert_eq!(patch.0, 409, "{}", patch.1);
        assert_eq!(patch.1["field"], field);
        assert!(patch.1["type"].as_str().unwrap().ends_with(kind));
        assert_eq!(refusal(what_if.0, &what_if.1), refusal(patch.0, &patch.1));
    }
    // Nothing was written on any path.
    for id in [&plain, &feature] {
        let view = s.get(&format!("/v1/sessions/{id}")).await.body;
        assert_eq!(view["version"], 1, "{view}");
    }
    let view = s.get(&format!("/v1/interactions/{ix}")).await.body;
    assert_eq!(view["version"], 1, "{view}");
}

#[tokio::test]
async fn the_session_cap_is_one_rule_for_sessions_and_interactions() {
    let s = start(Limits {
        max_sessions: Some(2),
        ..Limits::default()
    })
    .await;
    let session = json!({"framework": "frailty-repeat", "preferences": paper_preferences()});
    let (status, body) = send(&s, Method::POST, "/v1/sessions", &session).await;
    assert_eq!(status, 201, "{body}");
    // Two features would make three sessions.
    let interaction = json!({"features": {
        "repeat": {"framework": "frailty-repeat", "preferences": paper_preferences()},
        "speed": {"framework": "robot-speed", "preferences": speed_preferences()}}});
    let (status, refused) = send(&s, Method::POST, "/v1/interactions", &interaction).await;
    assert_eq!(status, 422, "{refused}");
    assert_eq!(refused["limit"]["name"], "max_sessions");
    let (status, body) = send(&s, Method::POST, "/v1/sessions", &session).await;
    assert_eq!(status, 201, "{body}");
    let (status, again) = send(&s, Method::POST, "/v1/sessions", &session).await;
    assert_eq!(refusal(status, &again), refusal(422, &refused));
}
