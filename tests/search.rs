//! Labels and the session list's search over HTTP: each label rule, each filter and order, cursors
//! bound to their list, pages that stay stable while sessions are created and changed, and the
//! summary sentence. A real server on 127.0.0.1:0 with a temporary SQLite file; every response is
//! checked against the committed OpenAPI document.

use std::collections::{BTreeMap, HashSet};

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::{Reply, Server};

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

/// Applies a change set to the session `id`.
async fn patch(s: &Server, id: &str, body: Value) -> Reply {
    s.patch(&format!("/v1/sessions/{id}"), body).await
}

/// Creates a session and returns its view.
async fn create(s: &Server, body: Value) -> Value {
    let r = s.post("/v1/sessions", body).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    r.body
}

/// One page of a list (200 asserted).
async fn page(s: &Server, query: &str, limit: u32, cursor: Option<&str>) -> Value {
    let mut path = format!("/v1/sessions?limit={limit}&{query}");
    if let Some(c) = cursor {
        path.push_str(&format!("&cursor={c}"));
    }
    let page = s.get(&path).await;
    assert_eq!(page.status, StatusCode::OK, "{path}: {}", page.text);
    page.body
}

/// Every page of a list, following `next`; the ids in order.
async fn walk(s: &Server, query: &str, limit: u32) -> Vec<String> {
    let mut ids = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let page = page(s, query, limit, cursor.as_deref()).await;
        ids.extend(ids_of(&page));
        match page["next"].as_str() {
            Some(next) => cursor = Some(next.to_string()),
            None => return ids,
        }
    }
}

fn ids_of(page: &Value) -> Vec<String> {
    page["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap().to_string())
        .collect()
}

/// A preference profile that makes the frailty session select `r`, `not_r`, or neither.
fn frailty(prefer: Option<&str>, labels: Value) -> Value {
    let preferences = match prefer {
        Some("r") => json!({"caregiver": {"r": "+"}, "care_recipient": {"r": "+"}}),
        Some(_) => json!({"caregiver": {"not_r": "+"}, "care_recipient": {"not_r": "+"}}),
        None => json!({}),
    };
    json!({"framework": "frailty-repeat", "preferences": preferences, "labels": labels,
           "tie_policy": "report"})
}

/// Lets the clock move on a millisecond, so the next write has a later time.
async fn tick() {
    tokio::time::sleep(std::time::Duration::from_millis(3)).await;
}

#[tokio::test]
async fn labels_are_set_changed_removed_and_recorded_in_the_events() {
    let s = Server::start().await;
    let v = create(
        &s,
        json!({"framework": "frailty-repeat",
                       "labels": {"subject": "p-0042", "room": "3B", "robot": "tiago-2"}}),
    )
    .await;
    let id = v["id"].as_str().unwrap();
    assert_eq!(
        v["labels"],
        json!({"subject": "p-0042", "room": "3B", "robot": "tiago-2"})
    );
    // null removes a label, a string sets one, labels not named keep theirs.
    let r = patch(
        &s,
        id,
        json!({"labels": {"room": "4A", "robot": null}, "actor": "nurse-1"}),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["version"], 2);
    assert_eq!(r.body["labels"], json!({"subject": "p-0042", "room": "4A"}));
    assert_eq!(
        s.get(&format!("/v1/sessions/{id}")).await.body["labels"],
        r.body["labels"]
    );
    // A change of labels that changes nothing records nothing.
    for nothing in [json!({"room": "4A"}), json!({"robot": null}), json!({})] {
        let r = patch(&s, id, json!({"labels": nothing})).await;
        assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
        assert_eq!(r.body["type"], "https://mupqbaf.org/problems/empty-change");
    }
    // The event log shows what each change did to the labels, by itself.
    let events = s.get(&format!("/v1/sessions/{id}/events")).await.body;
    let items = events["items"].as_array().unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(
        items[0]["change"]["labels"],
        json!({"subject": "p-0042", "room": "3B", "robot": "tiago-2"})
    );
    assert_eq!(
        items[1]["change"]["labels"],
        json!({"room": "4A", "robot": null})
    );
    assert_eq!(items[1]["change"]["actor"], "nurse-1");
    // A label change that rides along with another change is recorded with it.
    let r = patch(
        &s,
        id,
        json!({"activate": ["T1"], "labels": {"bed": "7", "room": "4A"}}),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let events = s.get(&format!("/v1/sessions/{id}/events")).await.body;
    assert_eq!(events["items"][2]["change"]["labels"], json!({"bed": "7"}));
    assert_eq!(events["items"][2]["change"]["activate"], json!(["T1"]));
}

#[tokio::test]
async fn every_label_rule_is_a_422_naming_the_label_and_changes_nothing() {
    let s = Server::start().await;
    let long_key = "k".repeat(63);
    let ok = create(
        &s,
        json!({"framework": "frailty-repeat",
                       "labels": {long_key.clone(): "v".repeat(256), "a.b/c_d-9": "ü ok"}}),
    )
    .await;
    assert_eq!(ok["labels"][&long_key], "v".repeat(256));
    let id = ok["id"].as_str().unwrap().to_string();
    let bad_keys = ["Room", "room 1", "räum", &"k".repeat(64), "a=b"];
    for key in bad_keys {
        let field = format!("labels.{key}");
        s.post(
            "/v1/sessions",
            json!({"framework": "frailty-repeat", "labels": {key: "x"}}),
        )
        .await
        .problem_at(422, &field);
        patch(&s, &id, json!({"labels": {key: "x"}}))
            .await
            .problem_at(422, &field);
    }
    patch(&s, &id, json!({"labels": {"": "x"}}))
        .await
        .problem_at(422, "labels.");
    for value in [String::new(), "v".repeat(257), "line\nbreak".to_string()] {
        s.post(
            "/v1/sessions",
            json!({"framework": "frailty-repeat", "labels": {"room": value}}),
        )
        .await
        .problem_at(422, "labels.room");
        patch(&s, &id, json!({"labels": {"room": value}}))
            .await
            .problem_at(422, "labels.room");
    }
    // At creation a label needs a value; a value is a string.
    let r = s
        .post(
            "/v1/sessions",
            json!({"framework": "frailty-repeat", "labels": {"room": null}}),
        )
        .await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    assert!(
        r.body["field"].as_str().unwrap().starts_with("labels"),
        "{}",
        r.text
    );
    let r = patch(&s, &id, json!({"labels": {"room": 3}})).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", r.text);
    // At most 16 labels, counted after the change (removals first make room).
    let sixteen: BTreeMap<String, String> = (0..16)
        .map(|i| (format!("k{i}"), "v".to_string()))
        .collect();
    let mut seventeen = sixteen.clone();
    seventeen.insert("k16".into(), "v".into());
    s.post(
        "/v1/sessions",
        json!({"framework": "frailty-repeat", "labels": seventeen}),
    )
    .await
    .problem_at(422, "labels");
    let full = create(
        &s,
        json!({"framework": "frailty-repeat", "labels": sixteen}),
    )
    .await;
    let full_id = full["id"].as_str().unwrap();
    patch(&s, full_id, json!({"labels": {"k16": "v"}}))
        .await
        .problem_at(422, "labels");
    let r = patch(&s, full_id, json!({"labels": {"k16": "v", "k0": null}})).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    assert_eq!(r.body["labels"].as_object().unwrap().len(), 16);
    // Nothing refused was recorded.
    let v = s.get(&format!("/v1/sessions/{id}")).await.body;
    assert_eq!(v["version"], 1);
    assert_eq!(v["labels"], ok["labels"]);
    let listed = s.get("/v1/sessions?label=room=x").await;
    assert_eq!(ids_of(&listed.body), Vec::<String>::new());
}

#[tokio::test]
async fn the_list_filters_by_labels_status_selected_framework_and_time() {
    let s = Server::start().await;
    let tiny = s
        .post(
            "/v1/frameworks",
            json!({"id": "tiny", "name": "Tiny", "options": [{"id": "a"}, {"id": "b"}]}),
        )
        .await;
    assert_eq!(tiny.status, StatusCode::CREATED, "{}", tiny.text);
    let mut all = Vec::new();
    for (i, prefer) in [
        Some("r"),
        Some("not_r"),
        None,
        Some("r"),
        Some("not_r"),
        None,
    ]
    .into_iter()
    .enumerate()
    {
        let room = if i % 2 == 0 { "3B" } else { "4A" };
        let labels = json!({"room": room, "robot": format!("tiago-{}", i % 3)});
        all.push(create(&s, frailty(prefer, labels)).await);
        tick().await;
    }
    all.push(create(&s, json!({"framework": "tiny", "labels": {"room": "3B"}})).await);
    tick().await;
    // Newest first; the list repeats labels, preferences and the decision of each session.
    let listed = s.get("/v1/sessions").await.body;
    let items = listed["items"].as_array().unwrap();
    assert_eq!(items.len(), all.len());
    for (item, view) in items.iter().zip(all.iter().rev()) {
        for field in [
            "id",
            "labels",
            "preferences",
            "decision",
            "version",
            "updated_at",
        ] {
            assert_eq!(item[field], view[field], "{field}");
        }
        assert!(item.get("summary").is_none());
    }
    let expect = |keep: &dyn Fn(&Value) -> bool| -> Vec<String> {
        all.iter()
            .rev()
            .filter(|v| keep(v))
            .map(|v| v["id"].as_str().unwrap().to_string())
            .collect()
    };
    let label = |v: &Value, k: &str, want: &str| v["labels"][k] == want;
    let status = |v: &Value, want: &str| v["decision"]["status"] == want;
    let cases: Vec<(&str, Vec<String>)> = vec![
        ("label=room=3B", expect(&|v| label(v, "room", "3B"))),
        (
            "label=room=3B&label=robot=tiago-0",
            expect(&|v| label(v, "room", "3B") && label(v, "robot", "tiago-0")),
        ),
        ("label=room=5C", Vec::new()),
        ("status=tie", expect(&|v| status(v, "tie"))),
        ("status=resolved", expect(&|v| status(v, "resolved"))),
        ("selected=r", expect(&|v| v["decision"]["selected"] == "r")),
        ("framework=tiny", expect(&|v| v["framework"] == "tiny")),
        (
            "framework=frailty-repeat&status=resolved&label=room=4A",
            expect(&|v| {
                v["framework"] == "frailty-repeat"
                    && status(v, "resolved")
                    && label(v, "room", "4A")
            }),
        ),
    ];
    for (query, want) in &cases {
        assert!(
            !want.is_empty() || query.contains("5C"),
            "{query} matches something"
        );
        assert_eq!(&walk(&s, query, 2).await, want, "{query}");
    }
    assert!(
        cases[3].1.len() >= 2 && cases[4].1.len() >= 2,
        "both statuses occur"
    );
    // Time windows: strictly after, strictly before (RFC 3339; any offset).
    let at = |i: usize| all[i]["updated_at"].as_str().unwrap().to_string();
    let window = format!("updated_after={}&updated_before={}", at(1), at(4));
    let want: Vec<String> = [3, 2]
        .iter()
        .map(|&i| all[i]["id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(walk(&s, &window.replace('+', "%2B"), 10).await, want);
    let t = time::OffsetDateTime::parse(&at(5), &time::format_description::well_known::Rfc3339)
        .unwrap()
        .to_offset(time::macros::offset!(+02:00));
    let shifted = t
        .format(&time::format_description::well_known::Rfc3339)
        .unwrap()
        .replace('+', "%2B");
    assert_eq!(
        walk(&s, &format!("updated_after={shifted}"), 10).await,
        [all[6]["id"].as_str().unwrap()]
    );
    // Bad parameters are 422s naming them; unknown ones too.
    for (query, field) in [
        ("status=open", "status"),
        ("order=oldest", "order"),
        ("include=everything", "include"),
        ("updated_after=yesterday", "updated_after"),
        ("updated_before=2026-13-01T00:00:00Z", "updated_before"),
        ("label=room", "label"),
        ("label=Room=3B", "label"),
        ("label=room=", "label"),
        ("labels=room=3B", "query"),
        ("status=tie&status=resolved", "query"),
    ] {
        s.get(&format!("/v1/sessions?{query}"))
            .await
            .problem_at(422, field);
    }
    let many: Vec<String> = (0..17).map(|i| format!("label=k{i}=v")).collect();
    s.get(&format!("/v1/sessions?{}", many.join("&")))
        .await
        .problem_at(422, "label");
}

#[tokio::test]
async fn order_updated_puts_the_latest_change_first_and_cursors_belong_to_their_list() {
    let s = Server::start().await;
    let mut ids = Vec::new();
    for i in 0..4 {
        let v = create(&s, frailty(None, json!({"ward": "A", "n": i.to_string()}))).await;
        ids.push(v["id"].as_str().unwrap().to_string());
        tick().await;
    }
    let r = patch(&s, &ids[1], json!({"activate": ["T1"]})).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let created: Vec<String> = ids.iter().rev().cloned().collect();
    assert_eq!(walk(&s, "label=ward=A", 3).await, created);
    assert_eq!(walk(&s, "order=created&label=ward=A", 1).await, created);
    let updated = vec![
        ids[1].clone(),
        ids[3].clone(),
        ids[2].clone(),
        ids[0].clone(),
    ];
    assert_eq!(walk(&s, "order=updated&label=ward=A", 3).await, updated);
    assert_eq!(walk(&s, "order=updated", 1).await, updated);
    // A cursor is read only by the list that made it.
    let page = s.get("/v1/sessions?order=updated&limit=1").await.body;
    let cursor = page["next"].as_str().unwrap();
    for other in [
        "order=created",
        "",
        "order=updated&label=ward=A",
        "order=updated&status=tie",
    ] {
        s.get(&format!("/v1/sessions?{other}&cursor={cursor}"))
            .await
            .problem_at(422, "cursor");
    }
    let r = s
        .get(&format!(
            "/v1/sessions?order=updated&limit=1&cursor={cursor}"
        ))
        .await;
    assert_eq!(ids_of(&r.body), [ids[3].clone()]);
    let plain = s.get("/v1/sessions?limit=1").await.body;
    let cursor = plain["next"].as_str().unwrap();
    s.get(&format!("/v1/sessions?order=updated&cursor={cursor}"))
        .await
        .problem_at(422, "cursor");
}

/// A walk of `order` in pages of 2 while sessions are created and changed between the pages:
/// every session that existed at the start and did not change is seen exactly once, and none
/// twice.
async fn walk_while_changing(s: &Server, order: &str) {
    let ward = format!("walk-{order}");
    let mut before = Vec::new();
    for _ in 0..9 {
        let v = create(s, frailty(None, json!({"ward": ward}))).await;
        before.push(v["id"].as_str().unwrap().to_string());
        tick().await;
    }
    let mut seen = Vec::new();
    let mut changed = HashSet::new();
    let mut cursor: Option<String> = None;
    let mut round = 0;
    loop {
        let query = format!("order={order}&label=ward={ward}");
        let page = page(s, &query, 2, cursor.as_deref()).await;
        seen.extend(ids_of(&page));
        // Between pages: a new session, and a change to one seen and one not yet seen.
        create(s, frailty(None, json!({"ward": ward}))).await;
        let first_seen = ids_of(&page).into_iter().next();
        for id in first_seen.iter().chain([&before[round]]) {
            let r = patch(s, id, json!({"labels": {"round": round.to_string()}})).await;
            assert_eq!(r.status, StatusCode::OK, "{}", r.text);
            changed.insert(id.clone());
        }
        tick().await;
        round += 1;
        match page["next"].as_str() {
            Some(next) => cursor = Some(next.to_string()),
            None => break,
        }
    }
    let unique: HashSet<&String> = seen.iter().collect();
    assert_eq!(
        unique.len(),
        seen.len(),
        "{order}: an item repeated: {seen:?}"
    );
    for id in &before {
        if !changed.contains(id) || order == "created" {
            assert!(seen.contains(id), "{order}: {id} was lost");
        }
    }
    assert!(
        changed.len() < before.len(),
        "some sessions stayed unchanged"
    );
}

#[tokio::test]
async fn pages_are_stable_under_each_order_while_sessions_are_created_and_changed() {
    let s = Server::start().await;
    walk_while_changing(&s, "created").await;
    walk_while_changing(&s, "updated").await;
}

#[tokio::test]
async fn include_summary_adds_the_explanations_sentence() {
    let s = Server::start().await;
    let mut ids = Vec::new();
    for prefer in [Some("r"), None] {
        let v = create(
            &s,
            json!({"framework": "frailty-repeat", "active": ["CG4", "CR3"],
                           "preferences": frailty(prefer, json!({}))["preferences"]}),
        )
        .await;
        ids.push(v["id"].as_str().unwrap().to_string());
    }
    for _ in 0..2 {
        // The second read is served from the memo of each session's version.
        let listed = s.get("/v1/sessions?include=summary").await.body;
        for item in listed["items"].as_array().unwrap() {
            let id = item["id"].as_str().unwrap();
            let explained = s
                .get(&format!("/v1/sessions/{id}/decision?explain=true"))
                .await
                .body;
            let summary = item["summary"].as_str().unwrap();
            assert!(!summary.is_empty());
            assert_eq!(summary, explained["explanation"]["summary"], "{id}");
        }
    }
    // After a change, the summary is the new version's.
    let r = patch(&s, &ids[0], json!({"activate": ["T3"]})).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    let listed = s
        .get("/v1/sessions?include=summary&limit=1&order=updated")
        .await;
    let explained = s
        .get(&format!("/v1/sessions/{}/decision?explain=true", ids[0]))
        .await
        .body;
    assert_eq!(
        listed.body["items"][0]["summary"],
        explained["explanation"]["summary"]
    );
}
