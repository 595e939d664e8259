//! Issue 24 item 1 and the server side of item 2, over HTTP against the real server (SQLite, and
//! PostgreSQL in CI): numbered immutable framework revisions made by `POST /v1/frameworks` with
//! an existing id (conditional with `If-Match`, none for an identical body), every revision
//! readable, the revision list with what changed, sessions keeping the revision they were made on,
//! and the test cases a framework carries run on the server and refusing a failing revision.

use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// The corridor framework of the OpenAPI example, with `obstacle`'s base score.
fn corridor(obstacle: f64) -> Value {
    json!({
        "id": "corridor", "name": "Move fast or slow", "tie_policy": "prefer:slow",
        "options": [{"id": "fast"}, {"id": "slow"}],
        "users": [{"id": "nurse"}, {"id": "patient"}],
        "arguments": [
            {"id": "N1", "owner": "nurse", "base_score": 0.6},
            {"id": "P1", "owner": "patient", "base_score": 0.7},
            {"id": "O1", "owner": "task", "base_score": obstacle}
        ],
        "relations": [
            {"type": "support", "from": "N1", "to": "fast"},
            {"type": "attack", "from": "P1", "to": "fast"},
            {"type": "support", "from": "P1", "to": "slow"},
            {"type": "attack", "from": "O1", "to": "fast"}
        ]
    })
}

fn with(mut body: Value, key: &str, value: Value) -> Value {
    body[key] = value;
    body
}

async fn post_if(s: &Server, body: Value, if_match: Option<&str>) -> Reply {
    let headers: Vec<(&str, &str)> = if_match.map(|m| ("if-match", m)).into_iter().collect();
    s.send_with(Method::POST, "/v1/frameworks", Some(body), &headers)
        .await
}

fn count(s: &Reply) -> usize {
    s.body["items"].as_array().map_or(0, Vec::len)
}

#[tokio::test]
async fn revisions_are_numbered_immutable_and_made_only_by_a_new_body() {
    let s = Server::start().await;
    let first = s.post("/v1/frameworks", corridor(0.8)).await;
    assert_eq!(first.status, StatusCode::CREATED, "{}", first.text);
    assert_eq!(first.body["revision"], 1);
    assert_eq!(first.header("etag"), "\"1\"");

    // The same body again is no revision: 200 with the latest, nothing written.
    let same = s.post("/v1/frameworks", corridor(0.8)).await;
    assert_eq!(same.status, StatusCode::OK, "{}", same.text);
    assert_eq!(same.body["revision"], 1);
    // Only the note differs: still the same revision.
    let noted = s
        .post(
            "/v1/frameworks",
            with(corridor(0.8), "note", json!("again")),
        )
        .await;
    assert_eq!(noted.status, StatusCode::OK);

    // Unconditional: revision 2.
    let second = s
        .post(
            "/v1/frameworks",
            with(corridor(0.3), "note", json!("obstacles are rarer")),
        )
        .await;
    assert_eq!(second.status, StatusCode::CREATED, "{}", second.text);
    assert_eq!(second.body["revision"], 2);
    assert_eq!(second.body["note"], "obstacles are rarer");

    // Conditional on an old revision: 412 with the current ETag, nothing written.
    let stale = post_if(&s, corridor(0.5), Some("\"1\"")).await;
    stale.problem(412);
    assert_eq!(stale.header("etag"), "\"2\"");
    // A malformed tag is a 400 naming the header.
    post_if(&s, corridor(0.5), Some("2"))
        .await
        .problem_at(400, "If-Match");
    // On the current one: revision 3.
    let third = post_if(&s, corridor(0.5), Some("\"2\"")).await;
    assert_eq!(third.status, StatusCode::CREATED, "{}", third.text);
    assert_eq!(third.body["revision"], 3);
    // If-Match on an id with no framework fails.
    let nothing = post_if(&s, with(corridor(0.5), "id", json!("ghost")), Some("*")).await;
    nothing.problem(412);
    s.get("/v1/frameworks/ghost").await.problem(404);

    // Every revision reads as it was made; the latest without `revision`.
    for (n, score) in [(1, 0.8), (2, 0.3), (3, 0.5)] {
        let r = s
            .get(&format!("/v1/frameworks/corridor?revision={n}"))
            .await;
        assert_eq!(r.status, StatusCode::OK, "{}", r.text);
        assert_eq!(r.body["revision"], n);
        assert_eq!(r.header("etag"), format!("\"{n}\""));
        assert_eq!(r.body["arguments"][2]["base_score"], score);
    }
    let latest = s.get("/v1/frameworks/corridor").await;
    assert_eq!(latest.body["revision"], 3);
    assert_eq!(latest.header("etag"), "\"3\"");
    s.get("/v1/frameworks/corridor?revision=4")
        .await
        .problem_at(422, "revision");
    s.get("/v1/frameworks/corridor?revision=0")
        .await
        .problem_at(422, "revision");
    // The list shows each framework once, at its latest revision.
    let list = s.get("/v1/frameworks").await;
    let mine: Vec<&Value> = list.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["id"] == "corridor")
        .collect();
    assert_eq!(mine.len(), 1);
    assert_eq!(mine[0]["revision"], 3);

    // The revision list: oldest first, with what changed, paged.
    let revisions = s.get("/v1/frameworks/corridor/revisions").await;
    assert_eq!(revisions.status, StatusCode::OK, "{}", revisions.text);
    assert_eq!(count(&revisions), 3);
    let items = &revisions.body["items"];
    assert_eq!(items[0]["changes"], Value::Null);
    assert_eq!(items[1]["note"], "obstacles are rarer");
    assert_eq!(
        items[1]["changes"]["base_scores"]["O1"],
        json!({"before": 0.8, "after": 0.3})
    );
    assert_eq!(items[1]["summary"], "Base score of O1 0.8 → 0.3.");
    let page = s.get("/v1/frameworks/corridor/revisions?limit=2").await;
    assert_eq!(count(&page), 2);
    let next = page.body["next"].as_str().unwrap().to_string();
    let rest = s
        .get(&format!(
            "/v1/frameworks/corridor/revisions?limit=2&cursor={next}"
        ))
        .await;
    assert_eq!(count(&rest), 1);
    assert_eq!(rest.body["items"][0]["revision"], 3);
    // Its changes are of revision 2, though that is on the page before.
    assert_eq!(
        rest.body["items"][0]["changes"]["base_scores"]["O1"],
        json!({"before": 0.3, "after": 0.5})
    );
    assert_eq!(rest.body["next"], Value::Null);
    s.get("/v1/frameworks/ghost/revisions").await.problem(404);

    // Built-ins are revision 1 of their id and can be revised like any other.
    let builtin = s.get("/v1/frameworks/frailty-repeat").await;
    assert_eq!(builtin.body["revision"], 1);
    let mut spec = builtin.body.clone();
    for view_only in ["builtin", "created_at", "revision"] {
        spec.as_object_mut().unwrap().remove(view_only);
    }
    spec["name"] = json!("Repeat the test? (ward 3)");
    let revised = post_if(&s, spec, Some("\"1\"")).await;
    assert_eq!(revised.status, StatusCode::CREATED, "{}", revised.text);
    assert_eq!(revised.body["revision"], 2);
    assert_eq!(revised.body["builtin"], true);
    s.stop().await;
}

#[tokio::test]
async fn a_session_keeps_the_revision_it_was_made_on() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8)).await;
    let body = json!({
        "framework": "corridor", "active": ["N1", "O1"],
        "preferences": {"nurse": {"fast": "+", "slow": "-"}}
    });
    let old = s.post("/v1/sessions", body.clone()).await;
    assert_eq!(old.status, StatusCode::CREATED, "{}", old.text);
    assert_eq!(old.body["framework_revision"], 1);
    let id = old.body["id"].as_str().unwrap().to_string();
    let before = s.get(&format!("/v1/sessions/{id}/decision")).await.body;

    // Revision 2 makes the obstacle all but certain to stop a fast robot.
    let revised = s.post("/v1/frameworks", corridor(0.01)).await;
    assert_eq!(revised.body["revision"], 2);
    let new = s.post("/v1/sessions", body).await;
    assert_eq!(new.body["framework_revision"], 2);
    let new_id = new.body["id"].as_str().unwrap().to_string();

    // The old session still decides on revision 1, after a change too, and after a restart.
    let s = s.restart().await;
    let view = s.get(&format!("/v1/sessions/{id}")).await;
    assert_eq!(view.body["framework_revision"], 1);
    assert_eq!(view.body["base_scores"]["O1"], 0.8);
    let decision = s.get(&format!("/v1/sessions/{id}/decision")).await.body;
    assert_eq!(decision["strengths"], before["strengths"]);
    let patched = s
        .patch(
            &format!("/v1/sessions/{id}"),
            json!({"labels": {"room": "3"}}),
        )
        .await;
    assert_eq!(patched.status, StatusCode::OK, "{}", patched.text);
    assert_eq!(patched.body["framework_revision"], 1);
    let fresh = s.get(&format!("/v1/sessions/{new_id}")).await;
    assert_eq!(fresh.body["framework_revision"], 2);
    assert_eq!(fresh.body["base_scores"]["O1"], 0.01);
    // Past decisions of both rebuild on their own revisions.
    for sid in [&id, &new_id] {
        let events = s.get(&format!("/v1/sessions/{sid}/events")).await;
        for e in events.body["items"].as_array().unwrap() {
            let d = e["decision"]["decision_id"].as_str().unwrap();
            let past = s.get(&format!("/v1/decisions/{d}?explain=true")).await;
            assert_eq!(past.status, StatusCode::OK, "{}", past.text);
        }
    }
    let list = s.get("/v1/sessions?framework=corridor").await;
    let revisions: Vec<i64> = list.body["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["framework_revision"].as_i64().unwrap())
        .collect();
    assert_eq!(revisions, [2, 1], "newest first");
    s.stop().await;
}

/// Two cases that pass on the corridor framework at `obstacle` 0.8.
fn tests() -> Value {
    json!([
        {"name": "late round, clear corridor", "active": ["N1"],
         "preferences": {"nurse": {"fast": "+", "slow": "-"}}, "expect": {"selected": "fast"}},
        {"name": "a frightened patient and an obstacle: slow", "active": ["P1", "O1"],
         "preferences": {"patient": {"fast": "-", "slow": "+"}},
         "expect": {"selected": "slow", "most_influential": {"argument": "P1"}}}
    ])
}

#[tokio::test]
async fn a_frameworks_tests_run_on_the_server_and_a_failing_revision_is_refused() {
    let s = Server::start().await;
    // No tests: nothing to run.
    s.post("/v1/frameworks", corridor(0.8)).await;
    s.post("/v1/frameworks/corridor/tests", json!({}))
        .await
        .problem_at(422, "tests");

    let carried = s
        .post("/v1/frameworks", with(corridor(0.8), "tests", tests()))
        .await;
    assert_eq!(carried.status, StatusCode::CREATED, "{}", carried.text);
    assert_eq!(carried.body["revision"], 2);
    assert_eq!(carried.body["tests"], tests());
    let report = s.post("/v1/frameworks/corridor/tests", json!({})).await;
    assert_eq!(report.status, StatusCode::OK, "{}", report.text);
    assert_eq!(report.body["revision"], 2);
    assert_eq!(report.body["passed"], 2);
    assert_eq!(report.body["failed"], 0);
    assert_eq!(report.body["coverage"]["percent"], 100.0);
    assert_eq!(report.body["cases"][1]["observed"]["selected"], "slow");
    // An earlier revision's, by number.
    s.post("/v1/frameworks/corridor/tests?revision=1", json!({}))
        .await
        .problem_at(422, "tests");

    // A revision whose own case fails is refused, naming the case, and nothing is written.
    let mut wrong = tests();
    wrong[1]["expect"]["selected"] = json!("fast");
    let refused = s
        .post("/v1/frameworks", with(corridor(0.8), "tests", wrong))
        .await;
    let p = refused.problem_type(422, "test-failed");
    assert_eq!(p["field"], "tests[1]");
    let detail = p["detail"].as_str().unwrap();
    assert!(
        detail.contains("a frightened patient and an obstacle"),
        "{detail}"
    );
    assert_eq!(s.get("/v1/frameworks/corridor").await.body["revision"], 2);
    // So is one whose new framework breaks a case that still expects the old outcome: with no
    // strength of its own, P1 can no longer be the most influential.
    let mut broken = with(corridor(0.8), "tests", tests());
    broken["arguments"][1]["base_score"] = json!(0.0);
    let refused = s.post("/v1/frameworks", broken).await;
    refused.problem_type(422, "test-failed");
    // A case naming what the framework lacks is a 422 naming the field.
    let mut ghost = tests();
    ghost[0]["active"] = json!(["ghost"]);
    let p = s
        .post("/v1/frameworks", with(corridor(0.8), "tests", ghost))
        .await;
    let field = p.problem(422)["field"].as_str().unwrap().to_string();
    assert!(field.starts_with("tests[0]"), "{field}");
    assert_eq!(s.get("/v1/frameworks/corridor").await.body["revision"], 2);
    assert_eq!(count(&s.get("/v1/frameworks/corridor/revisions").await), 2);
    s.stop().await;
}

#[tokio::test]
async fn concurrent_revisions_get_distinct_numbers_and_one_conditional_winner() {
    let s = Server::start().await;
    s.post("/v1/frameworks", corridor(0.8)).await;
    // Unconditional: every distinct body gets its own number.
    let bodies: Vec<Value> = (1..=8)
        .map(|i| corridor(f64::from(i) / 10.0 + 0.01))
        .collect();
    let made =
        futures_util::future::join_all(bodies.into_iter().map(|b| s.post("/v1/frameworks", b)))
            .await;
    let mut numbers: Vec<i64> = made
        .iter()
        .map(|r| {
            assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
            r.body["revision"].as_i64().unwrap()
        })
        .collect();
    numbers.sort_unstable();
    assert_eq!(numbers, (2..=9).collect::<Vec<i64>>());
    // Conditional on the same revision: exactly one wins, the others are 412.
    let racers: Vec<Value> = (1..=6)
        .map(|i| corridor(f64::from(i) / 10.0 + 0.02))
        .collect();
    let raced =
        futures_util::future::join_all(racers.into_iter().map(|b| post_if(&s, b, Some("\"9\""))))
            .await;
    let won = raced
        .iter()
        .filter(|r| r.status == StatusCode::CREATED)
        .count();
    let lost = raced
        .iter()
        .filter(|r| r.status == StatusCode::PRECONDITION_FAILED)
        .count();
    assert_eq!((won, lost), (1, 5));
    assert_eq!(count(&s.get("/v1/frameworks/corridor/revisions").await), 10);
    s.stop().await;
}
