//! Upgrade from release 0.1.0: `tests/fixtures/v0.1.0/mupqbaf.db` was written by the 0.1.0 server
//! through its REST API (`tests/fixtures/make-v0.1.0.sh`), and `served.json` / `headers.json` record
//! what that server served for it. This opens a copy of that database with the current code
//! (in-process, tests/support/server.rs), checks every recorded GET answers exactly the same body and
//! headers, the deleted session stays gone, a new change set is accepted on top of the old history,
//! and both survive a restart.
//!
//! Bodies are compared as `serde_json::Value`s parsed by this test's serde_json (without
//! `float_roundtrip`). 0.1.0 itself serves a few decision strengths one ULP apart before and after a
//! restart, because it re-reads stored decisions with that same not correctly rounded float parser
//! (`meta.json` lists those paths as `differs_after_restart`). Parsing the recorded text here goes
//! through the same rounding, so those paths compare equal; a correctly rounded comparison would
//! flag them against the current code.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use reqwest::StatusCode;
use serde_json::{Map, Value, json};

use crate::support::server::Server;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/v0.1.0");

/// The session the test changes, and the argument it activates (not active in the fixture).
const PATCHED: &str = "ex1-history";
const PATCH_ACTIVATES: &str = "T5";
/// Sessions the test never changes, checked again after the restart.
const UNTOUCHED: [&str; 2] = ["speed-history", "added-arguments"];

/// What make-v0.1.0.sh recorded.
struct Fixture {
    served: Map<String, Value>,
    headers: BTreeMap<String, BTreeMap<String, String>>,
    sessions: BTreeMap<String, String>,
    deleted: Vec<String>,
}

impl Fixture {
    fn load() -> Self {
        let read = |name: &str| -> Value {
            let path = Path::new(FIXTURE).join(name);
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        };
        let served = match read("served.json") {
            Value::Object(m) => m,
            other => panic!("served.json is not an object: {other}"),
        };
        let headers = serde_json::from_value(read("headers.json")).expect("headers.json");
        let meta = read("meta.json");
        let sessions = serde_json::from_value(meta["sessions"].clone()).expect("meta.sessions");
        let deleted = serde_json::from_value(meta["deleted"].clone()).expect("meta.deleted");
        Fixture {
            served,
            headers,
            sessions,
            deleted,
        }
    }

    fn id(&self, scenario: &str) -> &str {
        self.sessions
            .get(scenario)
            .unwrap_or_else(|| panic!("no scenario {scenario} in meta.json"))
    }

    /// Recorded paths of one session (`/v1/sessions/{id}` and below).
    fn paths_of<'a>(&'a self, id: &'a str) -> impl Iterator<Item = &'a String> + 'a {
        let prefix = format!("/v1/sessions/{id}");
        self.served.keys().filter(move |p| {
            p.strip_prefix(&prefix)
                .is_some_and(|rest| rest.is_empty() || rest.starts_with(['/', '?']))
        })
    }
}

/// A copy of the fixture database in a fresh directory (the fixture itself is never opened).
fn copy_db() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("mupqbaf.db");
    std::fs::copy(Path::new(FIXTURE).join("mupqbaf.db"), &db).expect("copy the fixture database");
    (dir, db)
}

/// `v` as JSON, cut to 240 characters (explanation summaries are long).
fn short(v: &Value) -> String {
    let text = v.to_string();
    match text.char_indices().nth(240) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text,
    }
}

/// Fields added to responses since 0.1.0, served also for its data: an added field is a
/// compatible change (clients ignore what they do not know); anything else new is a difference.
/// Every JSON pointer at which `expected` and `actual` differ (at most `max`), with both values.
fn diff(expected: &Value, actual: &Value, at: &str, out: &mut Vec<String>, max: usize) {
    if out.len() >= max || expected == actual {
        return;
    }
    match (expected, actual) {
        (Value::Object(e), Value::Object(a)) => {
            for (k, ev) in e {
                let here = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                match a.get(k) {
                    Some(av) => diff(ev, av, &here, out, max),
                    None => out.push(format!("{here}: missing, 0.1.0 served {}", short(ev))),
                }
            }
            for (k, av) in a {
                if !e.contains_key(k) && !added_since_0_1_0(k, av) && out.len() < max {
                    out.push(format!(
                        "{at}/{k}: new field {}, absent in 0.1.0",
                        short(av)
                    ));
                }
            }
        }
        (Value::Array(e), Value::Array(a)) if e.len() == a.len() => {
            for (i, (ev, av)) in e.iter().zip(a).enumerate() {
                diff(ev, av, &format!("{at}/{i}"), out, max);
            }
        }
        // 0.1.0 read stored numbers back with serde_json's fast float parser, which can land one
        // ULP off the stored text; what it served from a database read carries that error. The
        // stored text is exact and is what is served now (float_roundtrip), so a recorded number
        // may differ from today's by that one ULP, and by nothing more.
        (Value::Number(e), Value::Number(a)) if one_ulp_apart(e, a) => {}
        _ => out.push(format!(
            "{}: 0.1.0 served {}, now {}",
            if at.is_empty() { "(whole body)" } else { at },
            short(expected),
            short(actual)
        )),
    }
}

/// Fields added since 0.1.0, with what a 0.1.0 session must show in them: no labels. A list
/// item's `preferences` (new there, not in the session view) are compared with the session views
/// 0.1.0 served, by `list_items_show_the_preferences_0_1_0_served`.
/// Fields answers gained after 0.1.0 (issue 11): sessions' and list items' `labels` (none for
/// 0.1.0 sessions), list items' `preferences`, events' `description` (the change in words).
fn added_since_0_1_0(key: &str, value: &Value) -> bool {
    match key {
        "labels" => value == &json!({}),
        "preferences" | "description" => true,
        // Change explanations (issue 15): the words and argument attributions of an explanation,
        // and an event's link to its change explanation.
        "summary_short" | "for_and_despite" | "arguments" | "explanation" => true,
        // A decision counterfactual in words (issue 15, "each counterfactual has a sentence").
        "sentence" => value.is_string(),
        // Framework revisions (issue 24): everything stored before them is revision 1.
        "revision" | "framework_revision" => value == &json!(1),
        _ => false,
    }
}

/// Every list item's preferences (filled by migration 0005 from the checkpoints and events) are
/// the ones 0.1.0 served in the session's view.
async fn list_items_show_the_preferences_0_1_0_served(s: &Server, fx: &Fixture) {
    let mut checked = 0;
    for path in fx
        .served
        .keys()
        .filter(|p| p.as_str() == "/v1/sessions" || p.starts_with("/v1/sessions?"))
    {
        let r = s.get(path).await;
        for item in r.body["items"].as_array().into_iter().flatten() {
            let id = item["id"].as_str().unwrap_or_default();
            if let Some(view) = fx.served.get(&format!("/v1/sessions/{id}")) {
                assert_eq!(item["preferences"], view["preferences"], "{path}: {id}");
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "no list item had a recorded session view");
}

fn one_ulp_apart(e: &serde_json::Number, a: &serde_json::Number) -> bool {
    match (e.as_f64(), a.as_f64()) {
        (Some(e), Some(a)) if e.is_finite() && a.is_finite() && e.signum() == a.signum() => {
            e.to_bits().abs_diff(a.to_bits()) <= 1
        }
        _ => false,
    }
}

/// GETs `path` and returns a description of every way it differs from `expected` (empty: identical).
async fn compare(s: &Server, path: &str, expected: &Value) -> Vec<String> {
    let r = s.get(path).await;
    if r.status != StatusCode::OK {
        return vec![format!("GET {path}: status {} ({})", r.status, r.text)];
    }
    let mut out = Vec::new();
    diff(expected, &r.body, "", &mut out, 8);
    out.into_iter()
        .map(|d| format!("GET {path}: {d}"))
        .collect()
}

/// Asserts the recorded bodies of `paths` are served unchanged, and the recorded headers.
async fn assert_served(s: &Server, fx: &Fixture, paths: &[&String]) {
    let mut mismatches = Vec::new();
    for &path in paths {
        mismatches.extend(compare(s, path, &fx.served[path]).await);
        if let Some(want) = fx.headers.get(path) {
            let r = s.get(path).await;
            for (name, value) in want {
                if r.header(name) != value {
                    mismatches.push(format!(
                        "GET {path}: header {name} was {value:?} in 0.1.0, now {:?}",
                        r.header(name)
                    ));
                }
            }
        }
    }
    if !mismatches.is_empty() {
        let mut msg = format!(
            "{} difference(s) from what 0.1.0 served (tests/fixtures/v0.1.0/served.json):\n",
            mismatches.len()
        );
        for m in &mismatches {
            let _ = writeln!(msg, "  {m}");
        }
        panic!("{msg}");
    }
}

#[tokio::test]
async fn a_0_1_0_database_is_served_unchanged_and_accepts_new_changes() {
    let fx = Fixture::load();
    assert!(
        fx.served.len() > 50,
        "served.json has {} paths",
        fx.served.len()
    );
    let (_dir, db) = copy_db();
    let s = Server::builder().at(&db).start().await;

    // 1. Every recorded GET, body and headers.
    let all: Vec<&String> = fx.served.keys().collect();
    assert_served(&s, &fx, &all).await;
    list_items_show_the_preferences_0_1_0_served(&s, &fx).await;

    // 1b. One decision, one value: the session view, its decision and the newest event now agree
    // to the bit (0.1.0 could serve them one ULP apart, see `diff`).
    for (name, id) in &fx.sessions {
        let view = s.get(&format!("/v1/sessions/{id}")).await;
        let decision = s.get(&format!("/v1/sessions/{id}/decision")).await;
        let events = s.get(&format!("/v1/sessions/{id}/events?limit=1000")).await;
        let last = events.body["items"]
            .as_array()
            .and_then(|l| l.last())
            .cloned();
        assert_eq!(view.body["decision"], decision.body["decision"], "{name}");
        assert_eq!(
            Some(&view.body["decision"]),
            last.as_ref().map(|e| &e["decision"]),
            "{name}"
        );
    }

    // 2. The deleted session stays gone.
    for id in &fx.deleted {
        for path in [
            format!("/v1/sessions/{id}"),
            format!("/v1/sessions/{id}/decision"),
            format!("/v1/sessions/{id}/events"),
        ] {
            let r = s.get(&path).await;
            assert_eq!(r.status, StatusCode::NOT_FOUND, "GET {path}: {}", r.text);
            assert_eq!(r.header("content-type"), "application/problem+json");
        }
    }

    // 3. A new change set on top of the 0.1.0 history, conditional on the recorded ETag.
    let id = fx.id(PATCHED).to_string();
    let path = format!("/v1/sessions/{id}");
    let before = &fx.served[&path];
    let etag = &fx.headers[&path]["etag"];
    let old_decision = fx.headers[&path]["x-decision-id"].clone();
    let version = before["version"].as_i64().unwrap();
    assert_eq!(etag, &format!("\"{version}\""));
    assert!(
        !before["explicit"]
            .as_array()
            .unwrap()
            .contains(&json!(PATCH_ACTIVATES)),
        "{PATCH_ACTIVATES} is already active in {PATCHED}"
    );
    let change = json!({"activate": [PATCH_ACTIVATES], "actor": "upgrade-test"});
    let patched = s.patch_if(&path, &change, etag).await;
    assert_eq!(patched.status, StatusCode::OK, "{}", patched.text);
    assert_eq!(patched.body["version"], version + 1);
    assert_eq!(patched.header("etag"), format!("\"{}\"", version + 1));
    let new_decision = patched.body["decision"]["decision_id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_ne!(new_decision, old_decision);
    assert_eq!(patched.header("x-decision-id"), new_decision);
    // Decision ids are UUID v7: sortable by time, so the new one sorts after the recorded one.
    assert!(
        new_decision > old_decision,
        "{new_decision} <= {old_decision}"
    );
    for field in ["id", "framework", "created_at", "preferences"] {
        assert_eq!(patched.body[field], before[field], "{field}");
    }
    assert!(
        patched.body["explicit"]
            .as_array()
            .unwrap()
            .contains(&json!(PATCH_ACTIVATES))
    );
    // A second change based on the recorded (now stale) version is refused.
    let stale = s.patch_if(&path, &change, etag).await;
    assert_eq!(
        stale.status,
        StatusCode::PRECONDITION_FAILED,
        "{}",
        stale.text
    );

    let events_path = format!("{path}/events");
    let old_events = fx.served[&events_path]["items"].as_array().unwrap();
    let events = s.get(&events_path).await;
    assert_eq!(events.status, StatusCode::OK, "{}", events.text);
    let items = events.body["items"].as_array().unwrap();
    assert_eq!(items.len(), old_events.len() + 1);
    // Unchanged but for the fields added since (added_since_0_1_0).
    let mut changed = Vec::new();
    diff(
        &Value::Array(old_events.clone()),
        &Value::Array(items[..old_events.len()].to_vec()),
        "",
        &mut changed,
        8,
    );
    assert!(changed.is_empty(), "earlier events changed: {changed:?}");
    // Each decision 0.1.0 took is found by its id and rebuilt at its version (the decision-id
    // column and its index date from 0001).
    for old in old_events {
        let past = s
            .get(&format!(
                "/v1/decisions/{}",
                old["decision"]["decision_id"].as_str().unwrap()
            ))
            .await;
        assert_eq!(past.status, StatusCode::OK, "{}", past.text);
        assert_eq!(past.body["version"], old["version"]);
        let mut changed = Vec::new();
        diff(
            &old["decision"],
            &past.body["decision"],
            "",
            &mut changed,
            8,
        );
        assert!(changed.is_empty(), "{changed:?}");
    }
    let last = &items[old_events.len()];
    assert_eq!(last["version"], version + 1);
    assert_eq!(last["actor"], "upgrade-test");
    assert_eq!(last["change"], change);
    assert_eq!(last["decision"], patched.body["decision"]);
    let view = s.get(&path).await;
    assert_eq!(view.body, patched.body);
    let decision = s.get(&format!("{path}/decision?explain=true")).await;
    assert_eq!(decision.status, StatusCode::OK, "{}", decision.text);
    assert_eq!(decision.body["decision"], patched.body["decision"]);
    assert_eq!(decision.body["version"], version + 1);
    let list = s.get("/v1/sessions").await;
    s.stop().await;

    // 4. Restart on the same file: the change and the untouched sessions are still there, unchanged.
    let s = Server::builder().at(&db).start().await;
    assert_eq!(s.get(&path).await.body, view.body);
    assert_eq!(s.get(&events_path).await.body, events.body);
    assert_eq!(
        s.get(&format!("{path}/decision?explain=true")).await.body,
        decision.body
    );
    assert_eq!(s.get("/v1/sessions").await.body, list.body);
    let untouched: Vec<&String> = UNTOUCHED
        .iter()
        .flat_map(|name| fx.paths_of(fx.id(name)))
        .chain(fx.served.keys().filter(|p| p.starts_with("/v1/frameworks")))
        .collect();
    assert!(untouched.len() > 10);
    assert_served(&s, &fx, &untouched).await;
    s.stop().await;
}

/// Migration 0008 numbers the 0.1.0 log: every event gets a place in the whole log's sequence
/// (1..=n, no gaps) with each session's versions in order (tests/stream.rs checks new entries
/// continue after it, across restarts and erasures).
#[tokio::test]
async fn a_0_1_0_log_is_numbered_in_order() {
    use mupqbaf::app::store::{LogEntry, LogFilter, SessionStore};
    let (_dir, db) = copy_db();
    let store = mupqbaf::store::SqliteStore::open(&db, 2)
        .await
        .expect("the 0.1.0 database opens");
    let entries = store
        .log_after(0, &LogFilter::default(), 100_000)
        .await
        .unwrap();
    let n = entries.len() as i64;
    assert!(n > 10, "the fixture has a history ({n} entries)");
    let seqs: Vec<i64> = entries.iter().map(LogEntry::seq).collect();
    assert_eq!(seqs, (1..=n).collect::<Vec<_>>());
    assert_eq!(store.last_seq().await.unwrap(), n);
    let mut versions: BTreeMap<String, i64> = BTreeMap::new();
    for e in &entries {
        let LogEntry::Change {
            session_id, event, ..
        } = e
        else {
            panic!("0.1.0 recorded no erasures: {e:?}");
        };
        let last = versions.entry(session_id.clone()).or_insert(0);
        assert_eq!(event.version, *last + 1, "{session_id} in order");
        *last = event.version;
    }
    // Every version of every live session is there.
    for (id, version) in &versions {
        assert_eq!(store.version(id).await.unwrap(), Some(*version));
    }
    store.close().await;
}
