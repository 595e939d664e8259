//! Issue 24 item 4 over HTTP against the real server (SQLite, and PostgreSQL in CI): a session
//! moved onto another framework revision as one audited event (the decision before and after, a
//! change explanation, deactivated arguments named), a refused migration writing nothing,
//! batches by label that continue where they stopped, impact naming exactly the sessions a
//! migration then changes, and concurrent migrations and changes losing nothing.

use std::collections::BTreeSet;

use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// The corridor framework with `obstacle`'s base score, and optionally without O1.
fn corridor(obstacle: f64, with_obstacle: bool) -> Value {
    let mut arguments = vec![
        json!({"id": "N1", "owner": "nurse", "base_score": 0.6, "label": "The ward round is late"}),
        json!({"id": "P1", "owner": "patient", "base_score": 0.7}),
    ];
    let mut relations = vec![
        json!({"type": "support", "from": "N1", "to": "fast"}),
        json!({"type": "attack", "from": "P1", "to": "fast"}),
        json!({"type": "support", "from": "P1", "to": "slow"}),
    ];
    if with_obstacle {
        arguments.push(json!({"id": "O1", "owner": "task", "base_score": obstacle,
                              "label": "An obstacle is in the corridor"}));
        relations.push(json!({"type": "attack", "from": "O1", "to": "fast"}));
    }
    json!({
        "id": "corridor", "name": "Move fast or slow", "tie_policy": "prefer:slow",
        "options": [{"id": "fast"}, {"id": "slow"}],
        "users": [{"id": "nurse"}, {"id": "patient"}],
        "arguments": arguments, "relations": relations
    })
}

async fn session(s: &Server, active: Value, labels: Value) -> String {
    let r = s
        .post(
            "/v1/sessions",
            json!({"framework": "corridor", "active": active, "labels": labels}),
        )
        .await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    r.body["id"].as_str().unwrap().to_string()
}

async fn migrate(s: &Server, id: &str, revision: u64) -> Reply {
    s.post(
        &format!("/v1/sessions/{id}/migrate"),
        json!({"revision": revision, "actor": "ward-lead"}),
    )
    .await
}

async fn events(s: &Server, id: &str) -> Vec<Value> {
    s.get(&format!("/v1/sessions/{id}/events")).await.body["items"]
        .as_array()
        .unwrap()
        .clone()
}

#[tokio::test]
async fn a_migration_is_one_audited_event_and_the_past_stays_as_it_was() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8, true)).await;
    let id = session(&s, json!(["N1", "O1"]), json!({})).await;
    let first_decision = s.get(&format!("/v1/sessions/{id}/decision")).await.body;
    // Revision 2 drops the obstacle the session had observed.
    let r2 = s.post("/v1/frameworks", corridor(0.8, false)).await;
    assert_eq!(r2.body["revision"], 2);

    let m = migrate(&s, &id, 2).await;
    assert_eq!(m.status, StatusCode::OK, "{}", m.text);
    assert_eq!(m.body["migrated"], true);
    assert_eq!(
        (m.body["from"].clone(), m.body["to"].clone()),
        (json!(1), json!(2))
    );
    assert_eq!(m.body["deactivated"], json!(["O1"]));
    assert_eq!(m.body["decision_before"]["selected"], "slow");
    assert_eq!(m.body["decision_after"]["selected"], "fast");
    assert_eq!(m.body["decision_changed"], true);
    assert_eq!(m.body["session"]["framework_revision"], 2);
    assert_eq!(m.body["session"]["version"], 2);
    assert_eq!(m.header("etag"), "\"2\"");

    // One event, in words, with its change explanation.
    let log = events(&s, &id).await;
    assert_eq!(log.len(), 2);
    assert_eq!(log[1]["kind"], "migrated");
    assert_eq!(
        log[1]["migration"],
        json!({"from": 1, "to": 2, "deactivated": ["O1"]})
    );
    let line = log[1]["description"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(line.contains("framework revised r1 → r2"), "{line}");
    assert!(line.contains("An obstacle is in the corridor"), "{line}");
    assert_eq!(log[1]["actor"], "ward-lead");
    let link = m.body["explanation"].as_str().unwrap();
    let explained = s.get(link).await;
    assert_eq!(explained.status, StatusCode::OK, "{}", explained.text);
    let sufficient = explained.body["sufficient"].to_string();
    assert!(
        sufficient.contains("O1"),
        "the obstacle's removal explains it: {sufficient}"
    );

    // Migrating again is nothing; the session keeps deciding on r2, after a restart too.
    let again = migrate(&s, &id, 2).await;
    assert_eq!(again.body["migrated"], false);
    assert_eq!(events(&s, &id).await.len(), 2);
    let s = s.restart().await;
    let view = s.get(&format!("/v1/sessions/{id}")).await;
    assert_eq!(view.body["framework_revision"], 2);
    assert_eq!(view.body["active"], json!(["N1"]));
    let patched = s
        .patch(&format!("/v1/sessions/{id}"), json!({"activate": ["P1"]}))
        .await;
    assert_eq!(patched.status, StatusCode::OK, "{}", patched.text);
    assert_eq!(patched.body["framework_revision"], 2);
    // The decision before the migration is still the one revision 1 made.
    let d1 = log[0]["decision"]["decision_id"].as_str().unwrap();
    let past = s.get(&format!("/v1/decisions/{d1}")).await;
    assert_eq!(past.status, StatusCode::OK, "{}", past.text);
    assert_eq!(past.body["strengths"], first_decision["strengths"]);
    // And the log's explanation of the creation still rebuilds on revision 1.
    let creation = s
        .get(&format!("/v1/sessions/{id}/events/1/explanation"))
        .await;
    assert_eq!(creation.status, StatusCode::OK, "{}", creation.text);
    // Back onto revision 1: the obstacle is declared again, but stays off until observed.
    let back = migrate(&s, &id, 1).await;
    assert_eq!(back.status, StatusCode::OK, "{}", back.text);
    assert_eq!(back.body["session"]["framework_revision"], 1);
    assert_eq!(back.body["session"]["active"], json!(["N1", "P1"]));
    s.stop().await;
}

#[tokio::test]
async fn a_refused_migration_writes_nothing() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8, true)).await;
    let id = session(&s, json!(["N1"]), json!({})).await;
    s.patch(
        &format!("/v1/sessions/{id}"),
        json!({"preferences": {"nurse": {"fast": "+", "slow": "-"}}}),
    )
    .await;
    // Revision 2 drops the nurse, who holds a preference in the session.
    let mut no_nurse = corridor(0.8, true);
    no_nurse["users"] = json!([{"id": "patient"}]);
    no_nurse["arguments"][0]["owner"] = json!("task");
    assert_eq!(s.post("/v1/frameworks", no_nurse).await.body["revision"], 2);
    let before = s.get(&format!("/v1/sessions/{id}")).await.body;
    let refused = migrate(&s, &id, 2).await;
    let p = refused.problem(422);
    assert!(
        p["field"].as_str().unwrap().starts_with("preferences"),
        "{p}"
    );
    assert!(p["detail"].as_str().unwrap().contains("nurse"), "{p}");
    assert_eq!(s.get(&format!("/v1/sessions/{id}")).await.body, before);
    assert_eq!(events(&s, &id).await.len(), 2);
    // A revision the framework does not have, and a stale If-Match.
    migrate(&s, &id, 9).await.problem_at(422, "revision");
    let stale = s
        .send_with(
            Method::POST,
            &format!("/v1/sessions/{id}/migrate"),
            Some(json!({"revision": 2})),
            &[("if-match", "\"7\"")],
        )
        .await;
    stale.problem(412);
    s.post(
        &format!("/v1/sessions/{id}/migrate"),
        json!({"revision": 2, "extra": 1}),
    )
    .await
    .problem(422);
    assert_eq!(events(&s, &id).await.len(), 2);
    s.stop().await;
}

#[tokio::test]
async fn impact_names_exactly_the_sessions_a_batch_migration_then_changes() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8, true)).await;
    let mut ward_a = Vec::new();
    for (i, active) in [
        json!(["N1"]),
        json!(["N1", "O1"]),
        json!(["P1", "O1"]),
        json!(["N1", "P1"]),
        json!(["O1"]),
    ]
    .into_iter()
    .enumerate()
    {
        ward_a.push(session(&s, active, json!({"ward": "a", "bed": i.to_string()})).await);
    }
    let other = session(&s, json!(["N1", "O1"]), json!({"ward": "b"})).await;
    // Revision 2: the obstacle barely matters.
    s.post("/v1/frameworks", corridor(0.05, true)).await;
    let impact = s
        .post(
            "/v1/frameworks/corridor/impact?label=ward=a",
            json!({"from": 1, "to": 2, "patterns": false}),
        )
        .await;
    assert_eq!(impact.status, StatusCode::OK, "{}", impact.text);
    let predicted: BTreeSet<String> = impact.body["changed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert!(!predicted.is_empty(), "{}", impact.text);

    // Two batches of two and one of one, with progress; then nothing remains.
    let mut moved = BTreeSet::new();
    let mut changed = BTreeSet::new();
    let mut cursor: Option<String> = None;
    let mut batches = 0;
    loop {
        let mut body = json!({"from": 1, "to": 2, "label": ["ward=a"], "limit": 2});
        if let Some(c) = &cursor {
            body["cursor"] = json!(c);
        }
        let b = s.post("/v1/frameworks/corridor/migrate", body).await;
        assert_eq!(b.status, StatusCode::OK, "{}", b.text);
        batches += 1;
        for m in b.body["migrated"].as_array().unwrap() {
            moved.insert(m["id"].as_str().unwrap().to_string());
        }
        assert_eq!(b.body["refused"], json!([]));
        match b.body["next"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => break,
        }
        assert!(batches < 10);
    }
    assert_eq!(moved, ward_a.iter().cloned().collect::<BTreeSet<_>>());
    for id in &ward_a {
        let log = events(&s, id).await;
        assert_eq!(log.len(), 2, "one migration event each");
        let (before, after) = (&log[0]["decision"], &log[1]["decision"]);
        if before["selected"] != after["selected"] || before["status"] != after["status"] {
            changed.insert(id.clone());
        }
    }
    assert_eq!(
        changed, predicted,
        "impact named exactly the sessions whose decision moved"
    );
    // The other ward stays on revision 1; a batch again finds nothing.
    assert_eq!(
        s.get(&format!("/v1/sessions/{other}")).await.body["framework_revision"],
        1
    );
    let again = s
        .post(
            "/v1/frameworks/corridor/migrate",
            json!({"from": 1, "to": 2, "label": ["ward=a"]}),
        )
        .await;
    assert_eq!(again.body["migrated"], json!([]));
    let on_one = s
        .get("/v1/sessions?framework=corridor&framework_revision=1")
        .await;
    assert_eq!(on_one.body["items"].as_array().unwrap().len(), 1);
    s.stop().await;
}

#[tokio::test]
async fn concurrent_migrations_and_changes_lose_nothing() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8, true)).await;
    let id = session(&s, json!(["N1"]), json!({})).await;
    s.post("/v1/frameworks", corridor(0.3, true)).await;
    let path = format!("/v1/sessions/{id}");
    let patches = (0..12).map(|i| {
        let path = path.clone();
        let s = &s;
        async move {
            s.patch(&path, json!({"labels": {"n": i.to_string()}}))
                .await
        }
    });
    let migrations = (0..3).map(|_| migrate(&s, &id, 2));
    let (patched, migrated) = tokio::join!(
        futures_util::future::join_all(patches),
        futures_util::future::join_all(migrations)
    );
    for p in &patched {
        assert_eq!(p.status, StatusCode::OK, "{}", p.text);
    }
    for m in &migrated {
        assert_eq!(m.status, StatusCode::OK, "{}", m.text);
    }
    let moved = migrated
        .iter()
        .filter(|m| m.body["migrated"] == true)
        .count();
    assert_eq!(
        moved, 1,
        "one migration moved it; the others found it moved"
    );
    let log = events(&s, &id).await;
    assert_eq!(
        log.len(),
        1 + 12 + 1,
        "every acknowledged change is in the log"
    );
    let view = s.get(&path).await.body;
    assert_eq!(view["framework_revision"], 2);
    assert_eq!(view["version"], 14);
    s.stop().await;
}

#[tokio::test]
async fn the_command_line_migrates_in_batches_and_reports_the_refused() {
    // The test keeps the database: the command reads it after the server stops.
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    s.post("/v1/frameworks", corridor(0.8, true)).await;
    let mut ids = Vec::new();
    for i in 0..5 {
        ids.push(
            session(
                &s,
                json!(["N1", "O1"]),
                json!({"ward": "a", "bed": i.to_string()}),
            )
            .await,
        );
    }
    // One the next revision cannot take: a preference of the nurse, whom it drops.
    let stuck = session(&s, json!(["N1"]), json!({"ward": "a"})).await;
    s.patch(
        &format!("/v1/sessions/{stuck}"),
        json!({"preferences": {"nurse": {"fast": "+", "slow": "-"}}}),
    )
    .await;
    let mut no_nurse = corridor(0.05, true);
    no_nurse["users"] = json!([{"id": "patient"}]);
    no_nurse["arguments"][0]["owner"] = json!("task");
    s.post("/v1/frameworks", no_nurse).await;
    let database = db.path().to_str().unwrap().to_string();
    // The embedded database has one process at a time.
    s.stop().await;

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .args([
            "migrate", "corridor", "--from", "1", "--to", "2", "--batch", "2",
        ])
        .args([
            "--label",
            "ward=a",
            "--actor",
            "ward-lead",
            "--database",
            &database,
        ])
        .output()
        .expect("the binary runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "one was refused: {stdout}");
    assert!(
        stdout.starts_with("5 session(s) of corridor moved from revision 1 to 2; 1 refused"),
        "{stdout}"
    );
    assert!(stdout.contains(&stuck), "{stdout}");

    let s = Server::builder().at(db.path()).start().await;
    for id in &ids {
        let log = events(&s, id).await;
        assert_eq!(log.len(), 2);
        assert_eq!(log[1]["kind"], "migrated");
        assert_eq!(log[1]["actor"], "ward-lead");
    }
    assert_eq!(
        events(&s, &stuck).await.len(),
        2,
        "created and patched, not migrated"
    );
    s.stop().await;
}

#[tokio::test]
async fn an_interaction_migrates_its_features_in_one_transaction() {
    let s = Server::start().await;
    let created = s
        .post(
            "/v1/interactions",
            json!({"features": {"repeat": {"framework": "frailty-repeat"},
                                "speed": {"framework": "robot-speed"}},
                   "active": ["T3"]}),
        )
        .await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap().to_string();
    let session = |f: &str| {
        created.body["features"][f]["session"]
            .as_str()
            .unwrap()
            .to_string()
    };
    let (repeat, speed) = (session("repeat"), session("speed"));

    // Revision 2 of the speed framework: the risk of falling counts for more.
    let mut spec = s.get("/v1/frameworks/robot-speed").await.body;
    for view_only in ["builtin", "created_at", "revision"] {
        spec.as_object_mut().unwrap().remove(view_only);
    }
    spec["name"] = json!("How fast should the robot move? (ward 3)");
    assert_eq!(s.post("/v1/frameworks", spec).await.body["revision"], 2);

    // A feature alone cannot move.
    migrate(&s, &speed, 2).await.problem(409);
    let path = format!("/v1/interactions/{id}/migrate");
    s.post(&path, json!({"revisions": {"ghost": 2}}))
        .await
        .problem_at(422, "revisions.ghost");
    s.post(&path, json!({"revisions": {"speed": 7}}))
        .await
        .problem_at(422, "revisions.speed");

    let moved = s
        .post(
            &path,
            json!({"revisions": {"speed": 2}, "actor": "ward-lead"}),
        )
        .await;
    assert_eq!(moved.status, StatusCode::OK, "{}", moved.text);
    assert_eq!(moved.body["migrated"], true);
    assert_eq!(moved.header("etag"), "\"2\"");
    let speed_view = s.get(&format!("/v1/sessions/{speed}")).await.body;
    assert_eq!(speed_view["framework_revision"], 2);
    assert_eq!(
        speed_view["active"],
        json!(["T1", "T3"]),
        "the shared observation stays"
    );
    let log = events(&s, &speed).await;
    assert_eq!(log.last().unwrap()["kind"], "migrated");
    assert_eq!(
        events(&s, &repeat).await.len(),
        1,
        "the other feature is untouched"
    );
    // Again: nothing to move.
    let again = s.post(&path, json!({"revisions": {"speed": 2}})).await;
    assert_eq!(again.body["migrated"], false);
    assert_eq!(again.header("etag"), "\"2\"");
    // A shared observation still moves both features.
    let r = s
        .patch(
            &format!("/v1/interactions/{id}"),
            json!({"activate": ["T4"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    s.stop().await;
}
