//! Issue 25 on sessions, over HTTP against the real server (SQLite, and PostgreSQL in CI): unknown
//! observations on creation and in change sets, the decision read reporting `determined`,
//! `outcomes` and `relevant` as `POST /v1/evaluate` does (with `next=true` and
//! `robustness=true`), an observation taking an unknown out of the set, preference orders turned
//! into base scores and recorded in the event log, and all of it surviving a restart.

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// Example 1 of the paper with the task observations T2-T5 unknown, with priors.
fn example1_unknown() -> Value {
    json!({
        "framework": "frailty-repeat",
        "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}},
        "unknown": ["T2", "T3", "T4", "T5"],
        "p_active": [0.1, 0.3, 0.2, 0.1]
    })
}

/// The same state as a stateless body: the template's arguments with the session's state.
async fn as_evaluate(s: &Server, id: &str, extra: Value) -> Value {
    let r = s.get(&format!("/v1/sessions/{id}")).await;
    let framework = s.get("/v1/frameworks/frailty-repeat").await.body;
    let session = r.body;
    let active: Vec<Value> = session["explicit"].as_array().unwrap().clone();
    let unknown = session["unknown"].clone();
    let mut arguments = Vec::new();
    for a in framework["options"]
        .as_array()
        .unwrap()
        .iter()
        .chain(framework["arguments"].as_array().unwrap())
    {
        let id = a["id"].as_str().unwrap();
        let observed = framework["options"]
            .as_array()
            .unwrap()
            .iter()
            .any(|o| o["id"] == a["id"])
            || active.iter().any(|x| x == id)
            || unknown.as_array().unwrap().iter().any(|x| x == id)
            || a["activation"] == "any_supporter";
        if observed {
            let mut arg = a.clone();
            arg["base_score"] = session["base_scores"][id].clone();
            arguments.push(arg);
        }
    }
    let present = |id: &Value| arguments.iter().any(|a| &a["id"] == id);
    let relations: Vec<Value> = framework["relations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| present(&r["from"]) && present(&r["to"]))
        .cloned()
        .collect();
    let mut body = json!({
        "arguments": arguments,
        "relations": relations,
        "options": ["r", "not_r"],
        "preferences": session["preferences"],
        "unknown": unknown,
        "p_active": session["p_active"],
    });
    for (k, v) in extra.as_object().unwrap() {
        body[k] = v.clone();
    }
    body
}

async fn create(s: &Server, body: Value) -> String {
    let r = s.post("/v1/sessions", body).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    r.body["id"].as_str().unwrap().to_string()
}

async fn change(s: &Server, id: &str, body: Value) -> Reply {
    let r = s.patch(&format!("/v1/sessions/{id}"), body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    r
}

#[tokio::test]
async fn a_session_decides_with_unknowns_as_evaluate_does() {
    let s = Server::start().await;
    let id = create(&s, example1_unknown()).await;
    let v = s.get(&format!("/v1/sessions/{id}")).await;
    assert_eq!(v.body["unknown"], json!(["T2", "T3", "T4", "T5"]));
    assert_eq!(v.body["p_active"], json!([0.1, 0.3, 0.2, 0.1]));

    // With every unknown inactive the decision is Example 1's, r; 15 of the 16 completions
    // activate T1 and choose not_r.
    let d = s.get(&format!("/v1/sessions/{id}/decision")).await;
    assert_eq!(d.status, StatusCode::OK, "{}", d.text);
    assert_eq!(d.body["decision"]["selected"], "r");
    assert_eq!(d.body["determined"], false);
    let outcomes = d.body["outcomes"].as_array().unwrap();
    assert_eq!(outcomes[0]["selected"], "not_r");
    assert_eq!(
        (&outcomes[0]["completions"], &outcomes[1]["completions"]),
        (&json!(15), &json!(1))
    );
    assert_eq!(d.body["relevant"], json!(["T2", "T3", "T4", "T5"]));
    assert!(d.body.get("next").is_none() && d.body.get("margin").is_none());

    // next and the margin: the same answer, field for field, as the stateless evaluation of the
    // same state.
    let full = s
        .get(&format!(
            "/v1/sessions/{id}/decision?next=true&robustness=true"
        ))
        .await;
    assert_eq!(full.status, StatusCode::OK, "{}", full.text);
    let stateless = s
        .post(
            "/v1/evaluate",
            as_evaluate(&s, &id, json!({"next": true, "robustness": true})).await,
        )
        .await;
    assert_eq!(stateless.status, StatusCode::OK, "{}", stateless.text);
    for field in ["determined", "outcomes", "relevant", "next", "margin"] {
        assert_eq!(full.body[field], stateless.body[field], "{field}");
    }
    assert_eq!(full.body["next"][0]["argument"], "T3");
    let m = &full.body["margin"];
    assert!(m["lower"].as_f64().unwrap() > 0.0, "{m}");

    // Observing T3 takes it out of the unknowns and settles the decision: T1 is active whatever
    // T2, T4 and T5 are.
    let r = change(&s, &id, json!({"activate": ["T3"]})).await;
    assert_eq!(r.body["unknown"], json!(["T2", "T4", "T5"]));
    assert_eq!(r.body["p_active"], json!([0.1, 0.2, 0.1]));
    let d = s
        .get(&format!("/v1/sessions/{id}/decision?next=true"))
        .await;
    assert_eq!(d.body["determined"], true);
    let only = &d.body["outcomes"][0];
    assert_eq!(d.body["outcomes"].as_array().unwrap().len(), 1);
    assert_eq!(
        (&only["selected"], &only["completions"]),
        (&json!("not_r"), &json!(8))
    );
    // The probabilities of the 8 completions sum to 1 up to a few rounding errors of the products.
    assert!((only["probability"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(
        (&d.body["relevant"], &d.body["next"]),
        (&json!([]), &json!([]))
    );

    // `unknown: []` clears them; the plain decision read then has no unknown fields.
    let r = change(&s, &id, json!({"unknown": []})).await;
    assert!(r.body.get("unknown").is_none(), "{}", r.text);
    let d = s.get(&format!("/v1/sessions/{id}/decision")).await;
    assert!(d.body.get("determined").is_none(), "{}", d.text);
    // A session without unknowns asked what to check next is determined, with nothing to check.
    let d = s
        .get(&format!("/v1/sessions/{id}/decision?next=true"))
        .await;
    assert_eq!(
        (&d.body["determined"], &d.body["next"]),
        (&json!(true), &json!([]))
    );

    // The log records each change's unknowns as given.
    let events = s.get(&format!("/v1/sessions/{id}/events")).await;
    let items = events.body["items"].as_array().unwrap();
    assert_eq!(
        items[0]["change"]["unknown"],
        json!(["T2", "T3", "T4", "T5"])
    );
    assert_eq!(items[0]["change"]["p_active"], json!([0.1, 0.3, 0.2, 0.1]));
    assert_eq!(items[2]["change"]["unknown"], json!([]));
    // And says it in words.
    let line = items[0]["description"].as_str().unwrap();
    assert!(line.contains("not known: "), "{line}");
    assert!(line.contains("Lost balance"), "{line}");
    assert!(
        items[2]["description"]
            .as_str()
            .unwrap()
            .contains("every observation known")
    );
}

#[tokio::test]
async fn bad_unknowns_are_refused_naming_the_field() {
    let s = Server::start().await;
    let id = create(&s, example1_unknown()).await;
    for (body, field, argument) in [
        (json!({"unknown": ["r"]}), "unknown[0]", Some("r")),
        (json!({"unknown": ["T2", "T1"]}), "unknown[1]", Some("T1")),
        (json!({"unknown": ["CG4"]}), "unknown[0]", Some("CG4")),
        (json!({"unknown": ["T2", "T2"]}), "unknown[1]", Some("T2")),
        (json!({"unknown": ["nope"]}), "unknown[0]", Some("nope")),
        (
            json!({"unknown": ["T3"], "activate": ["T3"]}),
            "unknown[0]",
            Some("T3"),
        ),
        (
            json!({"unknown": ["T2"], "p_active": [1.5]}),
            "p_active[0]",
            Some("T2"),
        ),
        (json!({"unknown": ["T2"], "p_active": []}), "p_active", None),
        (json!({"p_active": [0.5]}), "p_active", None),
        (json!({"extraction": "linear"}), "extraction", None),
        (
            json!({"orders": {"caregiver": "CG4 > CR3"}}),
            "orders.caregiver",
            Some("CR3"),
        ),
        (
            json!({"orders": {"caregiver": "CG4 >"}}),
            "orders.caregiver",
            None,
        ),
    ] {
        let r = s.patch(&format!("/v1/sessions/{id}"), body.clone()).await;
        assert_eq!(
            r.status,
            StatusCode::UNPROCESSABLE_ENTITY,
            "{body}: {}",
            r.text
        );
        assert_eq!(r.body["field"], field, "{body}: {}", r.text);
        if let Some(a) = argument {
            assert_eq!(r.body["argument"], a, "{body}: {}", r.text);
        }
    }
    // Setting the unknowns the session has changes nothing.
    let r = s
        .patch(
            &format!("/v1/sessions/{id}"),
            json!({"unknown": ["T2", "T3", "T4", "T5"], "p_active": [0.1, 0.3, 0.2, 0.1]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    // Nothing was written.
    let v = s.get(&format!("/v1/sessions/{id}")).await;
    assert_eq!(v.body["version"], 1);
}

#[tokio::test]
async fn orders_become_base_scores_recorded_in_the_log_and_survive_a_restart() {
    let s = Server::start().await;
    let id = create(
        &s,
        json!({
            "framework": "frailty-repeat",
            "active": ["CG4", "CG5", "CR3"],
            "orders": {"caregiver": "CG4 >> CG5"},
            "extraction": "from_rank"
        }),
    )
    .await;
    // R = 4: CG4 (4 − 1 + 1)/5 = 0.8, CG5 (4 − 4 + 1)/5 = 0.2.
    let v = s.get(&format!("/v1/sessions/{id}")).await;
    let score = |v: &Reply, a: &str| v.body["base_scores"][a].as_f64().unwrap();
    assert!((score(&v, "CG4") - 0.8).abs() < 1e-12, "{}", v.text);
    assert!((score(&v, "CG5") - 0.2).abs() < 1e-12, "{}", v.text);
    let r = change(
        &s,
        &id,
        json!({"orders": {"caregiver": "CG5 > CG4"}, "unknown": ["T3"], "actor": "tablet"}),
    )
    .await;
    // R = 2 under the default from_rank_edged over [0, 1]: 1 and 0.
    assert_eq!(
        (score(&r, "CG5"), score(&r, "CG4")),
        (1.0, 0.0),
        "{}",
        r.text
    );
    let events = s.get(&format!("/v1/sessions/{id}/events")).await;
    let logged = |e: &Value| {
        (
            e["change"]["orders"].clone(),
            e["change"]["extraction"].clone(),
            e["change"]["base_scores"].clone(),
        )
    };
    let items = events.body["items"].as_array().unwrap().clone();
    assert_eq!(
        logged(&items[0]).0,
        json!({"caregiver": "CG4 >> CG5"}),
        "{}",
        events.text
    );
    assert_eq!(logged(&items[0]).1, "from_rank");
    assert_eq!(logged(&items[1]).2, json!({"CG4": 0.0, "CG5": 1.0}));
    let line = items[1]["description"].as_str().unwrap();
    assert!(line.contains("Caregiver orders CG5 > CG4"), "{line}");
    let decision = s
        .get(&format!("/v1/sessions/{id}/decision?next=true"))
        .await;

    // The same session, log and decision after a restart (read back from the database).
    let s = s.restart().await;
    let again = s.get(&format!("/v1/sessions/{id}")).await;
    assert_eq!(again.body, r.body);
    let events_again = s.get(&format!("/v1/sessions/{id}/events")).await;
    assert_eq!(events_again.body, events.body);
    let past = s
        .get(&format!(
            "/v1/decisions/{}",
            items[1]["decision"]["decision_id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(past.status, StatusCode::OK, "{}", past.text);
    // The past decision reports the unknowns' answer the decision read gave at that version
    // (here: not settled, T3 relevant).
    assert_eq!(
        past.body["relevant"],
        serde_json::json!(["T3"]),
        "{}",
        past.text
    );
    for field in ["determined", "outcomes", "relevant"] {
        assert_eq!(
            past.body[field], decision.body[field],
            "{field}: {}",
            past.text
        );
    }
    let decision_again = s
        .get(&format!("/v1/sessions/{id}/decision?next=true"))
        .await;
    assert_eq!(decision_again.body, decision.body);
}

#[tokio::test]
async fn what_if_takes_the_same_unknowns() {
    let s = Server::start().await;
    let id = create(&s, example1_unknown()).await;
    let r = s
        .post(
            &format!("/v1/sessions/{id}/what-if"),
            json!({"unknown": ["T2"], "activate": ["T3"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["decision"]["selected"], "not_r");
    // With T3 observed and only T2 unknown, T1 is active either way: settled.
    assert_eq!(r.body["determined"], true, "{}", r.text);
    assert_eq!(r.body["outcomes"][0]["completions"], 2);
    assert_eq!(r.body["next"], json!([]));
    // Without a change of the unknowns, what-if reports the session's own.
    let r = s
        .post(
            &format!("/v1/sessions/{id}/what-if"),
            json!({"base_scores": {"CG4": 0.6}}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["relevant"], json!(["T2", "T3", "T4", "T5"]));
    assert_eq!(r.body["next"][0]["argument"], "T3");
    let r = s
        .post(
            &format!("/v1/sessions/{id}/what-if"),
            json!({"unknown": ["r"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert_eq!(r.body["field"], "unknown[0]");
}

#[tokio::test]
async fn an_interaction_sets_each_features_unknowns() {
    let s = Server::start().await;
    let r = s
        .post(
            "/v1/interactions",
            json!({
                "features": {
                    "repeat": {"framework": "frailty-repeat", "preferences":
                        {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}},
                    "speed": {"framework": "robot-speed"}
                },
                "active": ["CG4", "CG5", "CR3"]
            }),
        )
        .await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    let ix = r.body["id"].as_str().unwrap().to_string();
    let session = |f: &str| {
        r.body["features"][f]["session"]
            .as_str()
            .unwrap()
            .to_string()
    };
    let (repeat, speed) = (session("repeat"), session("speed"));
    // T2 and T3 are shared; T6 only the repeat framework has.
    let c = s
        .patch(
            &format!("/v1/interactions/{ix}"),
            json!({"unknown": ["T2", "T6", "T3"], "p_active": [0.1, 0.2, 0.3]}),
        )
        .await;
    assert_eq!(c.status, StatusCode::OK, "{}", c.text);
    let v = s.get(&format!("/v1/sessions/{repeat}")).await;
    assert_eq!(v.body["unknown"], json!(["T2", "T6", "T3"]));
    let v = s.get(&format!("/v1/sessions/{speed}")).await;
    assert_eq!(
        (&v.body["unknown"], &v.body["p_active"]),
        (&json!(["T2", "T3"]), &json!([0.1, 0.3]))
    );
    let d = s.get(&format!("/v1/sessions/{speed}/decision")).await;
    assert!(d.body["determined"].is_boolean(), "{}", d.text);
    // The interaction reports each feature's unknowns' answer as its decision read does.
    let ixv = s.get(&format!("/v1/interactions/{ix}")).await;
    for (feature, id) in [("repeat", &repeat), ("speed", &speed)] {
        let read = s.get(&format!("/v1/sessions/{id}/decision")).await;
        for field in ["determined", "outcomes", "relevant"] {
            assert_eq!(
                ixv.body["features"][feature][field], read.body[field],
                "{feature}.{field}: {}",
                ixv.text
            );
        }
    }
    assert!(
        ixv.body["features"]["repeat"]["determined"].is_boolean(),
        "{}",
        ixv.text
    );
    // The same unknowns again change nothing.
    let c = s
        .patch(
            &format!("/v1/interactions/{ix}"),
            json!({"unknown": ["T2", "T6", "T3"], "p_active": [0.1, 0.2, 0.3]}),
        )
        .await;
    assert_eq!(c.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", c.text);
    // A bad prior names the interaction's own field, whichever feature refused it.
    let c = s
        .patch(
            &format!("/v1/interactions/{ix}"),
            json!({"unknown": ["T6", "T3"], "p_active": [0.5, 2.0]}),
        )
        .await;
    assert_eq!(c.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", c.text);
    assert_eq!(c.body["field"], "p_active[1]", "{}", c.text);
}
