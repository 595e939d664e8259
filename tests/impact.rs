//! Impact before publishing (`POST /v1/frameworks/{id}/impact`, issue 24 item 3) over HTTP
//! against the real server and a temporary database: the report names exactly the sessions whose
//! decision a candidate would change (each checked by creating a session with the same state on
//! the candidate, stored under another id, and reading its decision the normal way), follows the
//! label filter and the pages of the session list, lists a session that cannot be carried with
//! its problem, compares every pattern of the observations, and refuses bad bodies naming the
//! field. Every response is checked against the committed OpenAPI document.

use std::collections::BTreeSet;

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::Server;

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

fn frailty() -> Value {
    serde_json::from_str(include_str!("../templates/frailty-repeat.json")).unwrap()
}

/// The frailty framework revised: T8 removed (with its attack on CR7), the caregiver's CG5
/// weighs 0.9 and T3 0.2, and X1 declared as a task observation supporting `not_r`.
fn candidate(id: &str) -> Value {
    let mut f = frailty();
    f["id"] = json!(id);
    let args = f["arguments"].as_array_mut().unwrap();
    args.retain(|a| a["id"] != "T8");
    for a in args.iter_mut() {
        match a["id"].as_str() {
            Some("CG5") => a["base_score"] = json!(0.9),
            Some("T3") => a["base_score"] = json!(0.2),
            _ => {}
        }
    }
    args.push(json!({"id": "X1", "owner": "task", "base_score": 0.7}));
    let rels = f["relations"].as_array_mut().unwrap();
    rels.retain(|r| r["from"] != "T8");
    rels.push(json!({"type": "support", "from": "X1", "to": "not_r"}));
    f
}

fn example1_preferences() -> Value {
    json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
}

/// The sessions: active sets and rooms.
const SESSIONS: &[(&[&str], &str)] = &[
    (&["CG4", "CG5", "CR3"], "A"),
    (&["CG4", "CG5", "CR3", "T3"], "A"),
    (&["CG4", "CR3", "T8", "CR7"], "B"),
    (&["CG1", "CR2"], "B"),
    (&["CG5", "CR6", "T6"], "A"),
    (&["CR3", "CR4", "CG5"], "B"),
    (&["T2", "CG3", "T7", "CR7"], "A"),
    (&["CG5", "CR1", "CR7"], "B"),
];

async fn create(s: &Server, body: Value) -> String {
    let r = s.post("/v1/sessions", body).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);
    r.body["id"].as_str().unwrap().to_string()
}

/// The decision of session `id` through the normal read: (selected, status).
async fn decision(s: &Server, id: &str) -> (Value, Value) {
    let d = s.get(&format!("/v1/sessions/{id}/decision")).await;
    let d = d.ok();
    (
        d["decision"]["selected"].clone(),
        d["decision"]["status"].clone(),
    )
}

/// Stores every session of [`SESSIONS`] and one that added X1 as the caregiver's (which the
/// candidate declares differently); returns the ids of the first ones and the last.
async fn seed(s: &Server) -> (Vec<String>, String) {
    let mut ids = Vec::new();
    for (active, room) in SESSIONS {
        let body = json!({"framework": "frailty-repeat", "active": active,
            "preferences": example1_preferences(), "labels": {"room": room}});
        ids.push(create(s, body).await);
    }
    let odd = create(
        s,
        json!({"framework": "frailty-repeat", "active": ["CG4"], "labels": {"room": "C"}}),
    )
    .await;
    let r = s
        .patch(
            &format!("/v1/sessions/{odd}"),
            json!({"add_arguments": [{"id": "X1", "owner": "caregiver", "base_score": 0.7}],
                   "add_relations": [{"type": "support", "from": "X1", "to": "r"}],
                   "activate": ["X1"]}),
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    (ids, odd)
}

async fn impact(s: &Server, query: &str, body: Value) -> Value {
    s.post(
        &format!("/v1/frameworks/frailty-repeat/impact{query}"),
        body,
    )
    .await
    .ok()
    .clone()
}

#[tokio::test]
async fn impact_names_exactly_the_sessions_whose_decision_changes() {
    let s = Server::start().await;
    let (ids, odd) = seed(&s).await;
    // The candidate stored under another id: sessions with the same state decide there as the
    // carried ones would.
    let r = s.post("/v1/frameworks", candidate("frailty-next")).await;
    assert_eq!(r.status, StatusCode::CREATED, "{}", r.text);

    let report = impact(&s, "", json!({"candidate": candidate("frailty-repeat")})).await;
    assert_eq!(report["framework"], "frailty-repeat");
    assert_eq!(report["candidate"], true);
    assert_eq!(report["next"], Value::Null);
    let sessions = report["sessions"].as_array().unwrap();
    assert_eq!(
        sessions.len(),
        ids.len() + 1,
        "every stored session of the framework"
    );

    let mut expected_changed = BTreeSet::new();
    for (id, (active, _)) in ids.iter().zip(SESSIONS) {
        let item = sessions.iter().find(|i| i["id"] == **id).expect("listed");
        let before = decision(&s, id).await;
        assert_eq!(item["before"]["selected"], before.0, "{id}");
        let kept: Vec<&str> = active.iter().copied().filter(|a| *a != "T8").collect();
        let twin = create(
            &s,
            json!({"framework": "frailty-next", "active": kept,
                   "preferences": example1_preferences()}),
        )
        .await;
        let after = decision(&s, &twin).await;
        assert_eq!(item["after"]["selected"], after.0, "{id} {active:?}");
        assert_eq!(item["after"]["status"], after.1, "{id} {active:?}");
        let changed = before != after;
        assert_eq!(item["decision_changed"], changed, "{id} {active:?}");
        if changed {
            expected_changed.insert(id.clone());
            let e = &item["explanation"];
            assert_eq!(e["decision_changed"], true);
            assert!(!e["sufficient"].as_array().unwrap().is_empty(), "{e}");
            let sentence = item["sentence"].as_str().unwrap();
            assert_eq!(e["sentence"], sentence);
            assert!(sentence.contains("would"), "the conditional: {sentence}");
        } else {
            assert!(item.get("explanation").is_none(), "{item}");
        }
        let deactivated: Vec<&str> = item["deactivated"]
            .as_array()
            .map(|a| a.iter().map(|v| v.as_str().unwrap()).collect())
            .unwrap_or_default();
        assert_eq!(deactivated.contains(&"T8"), active.contains(&"T8"), "{id}");
    }
    assert!(
        !expected_changed.is_empty(),
        "the candidate changes some decision"
    );
    assert!(
        expected_changed.len() < ids.len(),
        "and leaves some unchanged"
    );
    let named: BTreeSet<String> = report["changed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(named, expected_changed);

    // The session that added X1 as the caregiver's cannot be carried onto a revision declaring
    // X1 as an observation: listed with the problem, the field naming its state.
    assert_eq!(report["not_carried"], json!([odd]));
    let item = sessions.iter().find(|i| i["id"] == *odd).unwrap();
    assert_eq!(item["problem"]["status"], 422);
    assert_eq!(item["problem"]["field"], "added_arguments[0]");
    assert_eq!(item["problem"]["argument"], "X1");
    assert_eq!(item["decision_changed"], false);
    assert!(item.get("after").is_none());

    // Every pattern: the observations of both revisions (T8 only the old one's, X1 only the
    // new one's), each pattern counted once.
    let p = &report["patterns"];
    let observations = p["observations"].as_array().unwrap();
    assert!(observations.contains(&json!("T8")) && observations.contains(&json!("X1")));
    assert_eq!(p["patterns"], 1u64 << observations.len());
    let total: u64 = p["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["patterns"].as_u64().unwrap())
        .sum();
    assert_eq!(total, p["patterns"].as_u64().unwrap());
    let changed: u64 = p["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["before"] != t["after"])
        .map(|t| t["patterns"].as_u64().unwrap())
        .sum();
    assert_eq!(p["changed"], changed);
    assert!(changed > 0);
    // The smallest changing patterns, fewest observations first; each one's outcomes are those
    // of a session activating exactly it on each framework.
    let smallest = p["smallest"].as_array().unwrap();
    assert!(!smallest.is_empty());
    let sizes: Vec<usize> = smallest
        .iter()
        .map(|c| c["active"].as_array().unwrap().len())
        .collect();
    assert!(sizes.windows(2).all(|w| w[0] <= w[1]), "{sizes:?}");
    for c in smallest.iter().take(3) {
        let active: Vec<&str> = c["active"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        let on =
            |framework: &str, active: Vec<&str>| json!({"framework": framework, "active": active});
        let old: Vec<&str> = active.iter().copied().filter(|a| *a != "X1").collect();
        let new: Vec<&str> = active.iter().copied().filter(|a| *a != "T8").collect();
        let old_id = create(&s, on("frailty-repeat", old)).await;
        let new_id = create(&s, on("frailty-next", new)).await;
        assert_eq!(
            decision(&s, &old_id).await.0,
            c["before"]["selected"],
            "{c}"
        );
        assert_eq!(decision(&s, &new_id).await.0, c["after"]["selected"], "{c}");
    }

    // The same framework changes nothing.
    let same = impact(&s, "", json!({"from": 1, "to": 1})).await;
    assert_eq!(same["changed"], json!([]));
    assert_eq!(same["patterns"]["changed"], 0);

    // Published as revision 2, the candidate's impact is revision 1 → 2's: the same sessions.
    let r = s.post("/v1/frameworks", candidate("frailty-repeat")).await;
    assert!(r.status.is_success(), "{}", r.text);
    let revised = impact(&s, "", json!({"from": 1, "to": 2})).await;
    assert_eq!(
        (revised["from"].clone(), revised["to"].clone()),
        (json!(1), json!(2))
    );
    assert_eq!(revised["candidate"], false);
    // (The sessions made for the pattern checks above are on revision 1 too; left aside.)
    let earlier: Vec<&Value> = sessions.iter().map(|i| &i["id"]).collect();
    let changed_earlier: Vec<&Value> = revised["changed"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|id| earlier.contains(id))
        .collect();
    let changed_then: Vec<&Value> = report["changed"].as_array().unwrap().iter().collect();
    assert_eq!(changed_earlier, changed_then);
    assert_eq!(revised["not_carried"], report["not_carried"]);
    assert_eq!(revised["patterns"], report["patterns"]);
    // Sessions keep revision 1 until migrated: a candidate against the latest (2) has none.
    let against_latest = impact(&s, "", json!({"candidate": candidate("frailty-repeat")})).await;
    assert_eq!(against_latest["from"], 2);
    assert_eq!(against_latest["sessions"], json!([]));
    assert_eq!(against_latest["patterns"]["changed"], 0);
    let r = s
        .post(
            "/v1/frameworks/frailty-repeat/impact",
            json!({"from": 1, "to": 3}),
        )
        .await;
    assert_eq!(r.problem(422)["field"], "to");
}

#[tokio::test]
async fn the_label_filter_and_the_pages_of_the_session_list() {
    let s = Server::start().await;
    let (ids, _) = seed(&s).await;
    let body = json!({"candidate": candidate("frailty-repeat"), "patterns": false});
    let in_a: BTreeSet<String> = ids
        .iter()
        .zip(SESSIONS)
        .filter(|(_, (_, room))| *room == "A")
        .map(|(id, _)| id.clone())
        .collect();
    let report = impact(&s, "?label=room=A", body.clone()).await;
    let listed: BTreeSet<String> = report["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(listed, in_a);
    assert!(report.get("patterns").is_none(), "patterns=false");

    // Pages of 3, newest first, each session once; patterns only on the first page.
    let mut seen = Vec::new();
    let mut query = "?limit=3".to_string();
    let mut pages = 0;
    let body = json!({"candidate": candidate("frailty-repeat")});
    loop {
        let page = impact(&s, &query, body.clone()).await;
        pages += 1;
        assert_eq!(page.get("patterns").is_some(), pages == 1, "page {pages}");
        for item in page["sessions"].as_array().unwrap() {
            seen.push(item["id"].as_str().unwrap().to_string());
        }
        match page["next"].as_str() {
            Some(next) => query = format!("?limit=3&cursor={next}"),
            None => break,
        }
    }
    assert_eq!(pages, 3);
    assert_eq!(seen.len(), ids.len() + 1);
    let mut newest_first = ids.clone();
    newest_first.reverse();
    assert_eq!(
        &seen[1..],
        &newest_first[..],
        "the list's order, the last created first"
    );
    // A cursor belongs to its filters.
    let first = impact(&s, "?limit=3", body.clone()).await;
    let next = first["next"].as_str().unwrap();
    let r = s
        .post(
            &format!("/v1/frameworks/frailty-repeat/impact?limit=3&label=room=A&cursor={next}"),
            body,
        )
        .await;
    assert_eq!(r.problem(422)["field"], "cursor");
}

#[tokio::test]
async fn bad_bodies_are_refused_naming_the_field() {
    let s = Server::start().await;
    let path = "/v1/frameworks/frailty-repeat/impact";
    let cases = [
        (json!({"from": 1, "to": 1, "bogus": true}), 422, None),
        (
            json!({"from": 1, "candidate": candidate("frailty-repeat")}),
            422,
            Some("candidate"),
        ),
        (json!({"from": 1}), 422, Some("to")),
        (json!({}), 422, Some("from")),
        (json!({"from": 1, "to": 2}), 422, Some("to")),
        (json!({"from": 7, "to": 1}), 422, Some("from")),
        (
            json!({"candidate": candidate("another")}),
            422,
            Some("candidate.id"),
        ),
    ];
    for (body, status, field) in cases {
        let r = s.post(path, body.clone()).await;
        let p = r.problem(status);
        if let Some(field) = field {
            assert_eq!(p["field"], field, "{body}");
        }
    }
    let mut broken = candidate("frailty-repeat");
    broken["relations"]
        .as_array_mut()
        .unwrap()
        .push(json!({"type": "support", "from": "nowhere", "to": "r"}));
    let r = s.post(path, json!({"candidate": broken})).await;
    let field = r.problem(422)["field"].as_str().unwrap().to_string();
    assert!(field.starts_with("candidate.relations["), "{field}");
    let r = s
        .post(
            "/v1/frameworks/no-such-framework/impact",
            json!({"from": 1, "to": 1}),
        )
        .await;
    r.problem(404);
    let r = s
        .post(&format!("{path}?label=room"), json!({"from": 1, "to": 1}))
        .await;
    assert_eq!(r.problem(422)["field"], "label");
}

/// `mupqbaf impact` with its arguments: (exit code, stdout, stderr).
fn mupqbaf_impact(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .arg("impact")
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[tokio::test]
async fn the_command_line_reports_what_the_endpoint_reports() {
    // The test keeps the database: the command reads it after the server stops.
    let db = database::TestDb::new();
    let s = Server::builder().at(db.path()).start().await;
    seed(&s).await;
    let report = impact(&s, "", json!({"candidate": candidate("frailty-repeat")})).await;
    let dir = tempfile::tempdir().unwrap();
    let (old_file, new_file) = (dir.path().join("old.json"), dir.path().join("new.json"));
    std::fs::write(&old_file, frailty().to_string()).unwrap();
    std::fs::write(&new_file, candidate("frailty-repeat").to_string()).unwrap();
    let (old_file, new_file) = (old_file.to_str().unwrap(), new_file.to_str().unwrap());
    let database = db.path().to_str().unwrap().to_string();
    // The embedded database has one process at a time.
    s.stop().await;

    // Offline, two files: the pattern table, the same counts.
    let (code, out, err) = mupqbaf_impact(&[old_file, new_file]);
    assert_eq!(code, 0, "{err}");
    let p = &report["patterns"];
    assert!(
        out.starts_with(&format!("{} of {} patterns", p["changed"], p["patterns"])),
        "{out}"
    );
    let (code, out, _) = mupqbaf_impact(&[old_file, new_file, "--json"]);
    assert_eq!(code, 0);
    let offline: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(&offline["patterns"], p);

    // With the database: the same sessions change, each printed with its sentence.
    let (code, out, err) = mupqbaf_impact(&[
        "frailty-repeat@1",
        new_file,
        "--database",
        &database,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let stored: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(stored["changed"], report["changed"]);
    assert_eq!(stored["not_carried"], report["not_carried"]);
    let (code, out, err) = mupqbaf_impact(&["frailty-repeat@1", new_file, "--database", &database]);
    assert_eq!(code, 0, "{err}");
    for id in report["changed"].as_array().unwrap() {
        let line = out
            .lines()
            .find(|l| l.contains(id.as_str().unwrap()))
            .unwrap_or_else(|| panic!("{id} in {out}"));
        assert!(line.contains("would"), "{line}");
    }
    let changed_lines = out
        .lines()
        .filter(|l| l.contains(" -> ") && l.contains('['))
        .count();
    assert_eq!(
        changed_lines,
        report["changed"].as_array().unwrap().len(),
        "{out}"
    );
    // A label filter, as the endpoint's.
    let (code, out, _) = mupqbaf_impact(&[
        "frailty-repeat@1",
        new_file,
        "--database",
        &database,
        "--label",
        "room=C",
        "--json",
    ]);
    assert_eq!(code, 0);
    let only_c: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(only_c["sessions"].as_array().unwrap().len(), 1);
    assert_eq!(only_c["not_carried"], report["not_carried"]);
    // A revision that does not exist: the problem names the argument, exit 2.
    let (code, _, err) = mupqbaf_impact(&[
        "frailty-repeat@1",
        "frailty-repeat@9",
        "--database",
        &database,
    ]);
    assert_eq!(code, 2);
    let problem: Value = serde_json::from_str(&err).unwrap();
    assert_eq!(problem["field"], "NEW");
}
