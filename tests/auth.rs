//! API keys with roles against the real server (a fresh database on the run's backend, a keys
//! file): 401 without or with an unknown key, 403 for a role that may not, the key's name as the
//! event's actor, open probes, and a reload that takes effect. Every response is checked against the OpenAPI document.

use crate::support::database;

use mupqbaf::http::Config;
use reqwest::{Method, StatusCode};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use crate::support::server::{Reply, Server};

const KEYS: [(&str, &str, &str); 3] = [
    ("robot-7", "robot", "robot-key-7"),
    ("nurse-ana", "clinician", "clinician-key"),
    ("ops", "admin", "admin-key"),
];

fn keys_file(dir: &std::path::Path, keys: &[(&str, &str, &str)]) -> std::path::PathBuf {
    let list: Vec<Value> = keys
        .iter()
        .map(|(name, role, key)| {
            let digest: String = Sha256::digest(key.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            json!({"name": name, "role": role, "key_sha256": digest})
        })
        .collect();
    let path = dir.join("keys.json");
    std::fs::write(&path, serde_json::to_string(&list).unwrap()).unwrap();
    path
}

/// `method path` with the bearer `key` when given.
async fn call(
    s: &Server,
    method: Method,
    path: &str,
    key: Option<&str>,
    body: Option<Value>,
) -> Reply {
    let mut req = s.request(method, path);
    if let Some(k) = key {
        req = req.bearer_auth(k);
    }
    if let Some(b) = body {
        req = req.json(&b);
    }
    Reply::send(req).await
}

#[tokio::test]
async fn keys_and_roles_decide_who_may_do_what() {
    let db = database::TestDb::new();
    let keys = keys_file(db.dir(), &KEYS);
    let s = Server::builder()
        .at(db.path())
        .config(|c| Config {
            api_keys: Some(keys.clone()),
            ..c
        })
        .start()
        .await;
    let ring = s.keys().expect("keys configured").clone();
    let robot = Some("robot-key-7");
    let nurse = Some("clinician-key");
    let admin = Some("admin-key");

    // Probes stay open; everything else needs a key.
    assert_eq!(
        call(&s, Method::GET, "/healthz", None, None).await.status,
        200
    );
    assert_eq!(
        call(&s, Method::GET, "/readyz", None, None).await.status,
        200
    );
    let r = call(&s, Method::GET, "/v1/sessions", None, None).await;
    assert_eq!(r.status, StatusCode::UNAUTHORIZED);
    assert!(
        r.headers["www-authenticate"]
            .to_str()
            .unwrap()
            .starts_with("Bearer")
    );
    assert!(r.body["type"].as_str().unwrap().ends_with("unauthorized"));
    let r = call(&s, Method::GET, "/v1/sessions", Some("guess"), None).await;
    assert_eq!(r.status, StatusCode::UNAUTHORIZED);

    // A robot creates and changes a session; the event names the key, the request's actor is
    // kept as whom it acted for.
    let body = json!({"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}},
        "actor": "tablet"});
    let r = call(&s, Method::POST, "/v1/sessions", robot, Some(body)).await;
    assert_eq!(r.status, StatusCode::CREATED);
    let path = format!("/v1/sessions/{}", r.body["id"].as_str().unwrap());
    let change = json!({"activate": ["T3"], "actor": "carer-jo"});
    let r = call(&s, Method::PATCH, &path, robot, Some(change)).await;
    assert_eq!(r.status, StatusCode::OK);
    let r = call(&s, Method::GET, &format!("{path}/decision"), robot, None).await;
    assert_eq!(r.body["decision"]["selected"], "not_r");

    // A robot may not read the audit trail or lists, delete, or create frameworks.
    for (method, p) in [
        (Method::GET, format!("{path}/events")),
        (Method::GET, "/v1/sessions".to_string()),
        (Method::DELETE, path.clone()),
        (Method::GET, "/metrics".to_string()),
    ] {
        let r = call(&s, method.clone(), &p, robot, None).await;
        assert_eq!(r.status, StatusCode::FORBIDDEN, "{method} {p}");
        assert!(r.body["detail"].as_str().unwrap().contains("robot-7"));
        assert!(
            r.headers["www-authenticate"]
                .to_str()
                .unwrap()
                .contains("insufficient_scope")
        );
    }

    // A clinician reads the audit trail: the key's name is the actor.
    let r = call(&s, Method::GET, &format!("{path}/events"), nurse, None).await;
    assert_eq!(r.status, StatusCode::OK);
    let items = r.body["items"].as_array().unwrap();
    assert_eq!(
        (&items[0]["actor"], &items[0]["on_behalf_of"]),
        (&json!("robot-7"), &json!("tablet"))
    );
    assert_eq!(
        (&items[1]["actor"], &items[1]["on_behalf_of"]),
        (&json!("robot-7"), &json!("carer-jo"))
    );
    let r = call(&s, Method::DELETE, &path, nurse, None).await;
    assert_eq!(r.status, StatusCode::FORBIDDEN);

    // A robot may read a past decision by its id, not the erasure log; an admin's erasure is
    // recorded under the key's name, the request's actor as whom it acted for.
    let decision_id = items[1]["decision"]["decision_id"].as_str().unwrap();
    let past = format!("/v1/decisions/{decision_id}");
    let r = call(&s, Method::GET, &past, robot, None).await;
    assert_eq!((r.status, &r.body["version"]), (StatusCode::OK, &json!(2)));
    let r = call(&s, Method::GET, "/v1/erasures", nurse, None).await;
    assert_eq!(r.status, StatusCode::FORBIDDEN);
    let erase = format!("{path}?actor=ward-lead");
    let r = call(&s, Method::DELETE, &erase, admin, None).await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    let r = call(&s, Method::GET, "/v1/erasures", admin, None).await;
    let record = &r.body["items"][0];
    assert_eq!(
        (&record["actor"], &record["on_behalf_of"], &record["events"]),
        (&json!("ops"), &json!("ward-lead"), &json!(2))
    );
    let r = call(&s, Method::GET, &past, robot, None).await;
    assert_eq!(r.status, StatusCode::NOT_FOUND);
    // The session is gone: recreate one for the reload checks below.
    let body = json!({"framework": "frailty-repeat"});
    let r = call(&s, Method::POST, "/v1/sessions", robot, Some(body)).await;
    let path = format!("/v1/sessions/{}", r.body["id"].as_str().unwrap());

    // A reload replaces the keys: the robot's key stops working, a new one starts.
    keys_file(
        db.dir(),
        &[
            ("ops", "admin", "admin-key"),
            ("robot-8", "robot", "robot-key-8"),
        ],
    );
    assert_eq!(ring.reload().unwrap(), 2);
    let r = call(&s, Method::GET, &path, robot, None).await;
    assert_eq!(r.status, StatusCode::UNAUTHORIZED);
    let r = call(&s, Method::GET, &path, Some("robot-key-8"), None).await;
    assert_eq!(r.status, StatusCode::OK);
    // A file that does not load leaves the keys in force.
    std::fs::write(&keys, "not json").unwrap();
    assert!(ring.reload().is_err());
    let r = call(&s, Method::GET, &path, Some("robot-key-8"), None).await;
    assert_eq!(r.status, StatusCode::OK);

    // An admin may delete.
    let r = call(&s, Method::DELETE, &path, admin, None).await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    s.stop().await;
}

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}
