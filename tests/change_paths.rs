//! One reading of a change over HTTP (issue 20): the example, a new argument `n` that an
//! existing `a` supports, explained by `POST /v1/evaluate/change`, by what-if and by the event's
//! explanation after the PATCH, with the same sets on every path (QBAF-Py's: `{n}` when `n` is
//! added; sufficient `{a}`, `{n}` and counterfactual `{a, n}` when it is withdrawn). Runs on
//! SQLite and, through `on_postgres`, on PostgreSQL.

use std::collections::BTreeSet;

use reqwest::Method;
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::Server;

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}

fn argument(id: &str, score: f64) -> Value {
    json!({"id": id, "base_score": score, "label": format!("argument {id}")})
}

fn relations(present: &[&str]) -> Vec<Value> {
    [("a", "o2"), ("a", "n"), ("n", "o2")]
        .iter()
        .filter(|(f, t)| {
            [f, t]
                .iter()
                .all(|x| x.starts_with('o') || present.contains(x))
        })
        .map(|(f, t)| json!({"type": "support", "from": f, "to": t}))
        .collect()
}

/// A `POST /v1/evaluate` body of the state in which `present` are the active arguments.
fn body(present: &[&str]) -> Value {
    let mut arguments = vec![argument("o1", 0.8), argument("o2", 0.5)];
    for (id, s) in [("a", 0.9), ("n", 0.3)] {
        if present.contains(&id) {
            arguments.push(argument(id, s));
        }
    }
    json!({"arguments": arguments, "relations": relations(present), "options": ["o1", "o2"]})
}

/// The sufficient, counterfactual and necessary sets of a change explanation, as sets of sets.
fn sets(view: &Value) -> Value {
    let each = |key: &str| -> BTreeSet<BTreeSet<String>> {
        view[key]
            .as_array()
            .map(|l| {
                l.iter()
                    .map(|s| {
                        s.as_array()
                            .unwrap()
                            .iter()
                            .map(|a| a.as_str().unwrap().to_string())
                            .collect()
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    json!({
        "order_changed": view["order_changed"],
        "sufficient": each("sufficient"),
        "counterfactual": each("counterfactual"),
        "necessary": each("necessary"),
    })
}

fn of(list: &[&[&str]]) -> Value {
    let s: BTreeSet<BTreeSet<String>> = list
        .iter()
        .map(|s| s.iter().map(|a| a.to_string()).collect())
        .collect();
    json!(s)
}

#[tokio::test]
async fn a_change_is_explained_alike_by_evaluate_what_if_and_the_event() {
    let s = Server::start().await;
    let framework = json!({
        "id": "change-reading",
        "name": "One reading of a change",
        "options": [argument("o1", 0.8), argument("o2", 0.5)],
        "arguments": [argument("a", 0.9), argument("n", 0.3)],
        "relations": relations(&["a", "n"]),
    });
    let r = s.post("/v1/frameworks", &framework).await;
    assert_eq!(r.status, 201, "{}", r.text);
    let r = s
        .post(
            "/v1/sessions",
            &json!({"framework": "change-reading", "active": ["a"]}),
        )
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    let id = r.body["id"].as_str().unwrap().to_string();

    // (the change set, the state before, the state after, the sets QBAF-Py gives)
    let steps: [(Value, &[&str], &[&str], Value); 2] = [
        (
            json!({"activate": ["n"]}),
            &["a"],
            &["a", "n"],
            of(&[&["n"]]),
        ),
        (
            json!({"deactivate": ["n"]}),
            &["a", "n"],
            &["a"],
            of(&[&["a"], &["n"]]),
        ),
    ];
    for (version, (change, before, after, sufficient)) in (2..).zip(steps) {
        let stateless = s
            .post(
                "/v1/evaluate/change",
                &json!({"before": body(before), "after": body(after)}),
            )
            .await;
        assert_eq!(stateless.status, 200, "{}", stateless.text);
        let what_if = s
            .send(
                Method::POST,
                &format!("/v1/sessions/{id}/what-if"),
                Some(change.clone()),
            )
            .await;
        assert_eq!(what_if.status, 200, "{}", what_if.text);
        let patched = s.patch(&format!("/v1/sessions/{id}"), &change).await;
        assert_eq!(patched.status, 200, "{}", patched.text);
        let event = s
            .get(&format!("/v1/sessions/{id}/events/{version}/explanation"))
            .await;
        assert_eq!(event.status, 200, "{}", event.text);

        let expected = sets(&stateless.body);
        assert_eq!(expected["sufficient"], sufficient, "{}", stateless.text);
        assert_eq!(
            sets(&what_if.body["change"]),
            expected,
            "what-if: {}",
            what_if.text
        );
        assert_eq!(
            sets(&event.body),
            expected,
            "event {version}: {}",
            event.text
        );
        // What-if tried the change that the event records: the same sets, in the conditional.
        let (tried, happened) = (
            what_if.body["change"]["sentence"].as_str().unwrap_or(""),
            event.body["sentence"].as_str().unwrap_or(""),
        );
        assert!(tried.starts_with("The robot would "), "what-if: {tried}");
        assert!(!happened.contains(" would change"), "event: {happened}");
        assert!(
            what_if.body["explanation"]["summary"]
                .as_str()
                .is_some_and(|s| s.starts_with("The robot would choose ")),
            "{}",
            what_if.text
        );
    }
    // The withdrawal's counterfactual needs both: n and a's support of it.
    let event = s
        .get(&format!("/v1/sessions/{id}/events/3/explanation"))
        .await;
    assert_eq!(sets(&event.body)["counterfactual"], of(&[&["a", "n"]]));
}
