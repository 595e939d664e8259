//! Uncertainpy's `.bag` format over HTTP against the real server (`mupqbaf::http::serve` on
//! 127.0.0.1:0, a fresh database on the run's backend): `POST /v1/evaluate` with a `text/plain` body, and
//! `GET /v1/sessions/{id}/framework.bag`. Every response is checked against openapi/openapi.json.

use crate::support::database;

use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::openapi;
use crate::support::server::{Reply, Server};

/// Paper Example 1 after T3 (and with it T1) became active, as a bag.
const EXAMPLE_1: &str = include_str!("../examples/example1.bag");

/// `POST /v1/evaluate{query}` with a body of this content type.
async fn evaluate_bag(s: &Server, query: &str, content_type: &str, text: &str) -> Reply {
    let req = s
        .request(Method::POST, &format!("/v1/evaluate{query}"))
        .header("content-type", content_type)
        .body(text.to_string());
    Reply::send(req).await
}

/// The JSON body of the same QBAF as [`EXAMPLE_1`].
fn example_1_json() -> Value {
    let r = |t: &str, f: &str, to: &str| json!({"type": t, "from": f, "to": to});
    let arguments = ["r", "not_r", "CG4", "CG5", "CR3", "T3", "T1"]
        .map(|id| json!({"id": id, "base_score": 0.5}));
    json!({
        "arguments": arguments,
        "relations": [
            r("support", "CG4", "r"), r("attack", "CG4", "not_r"),
            r("support", "CG5", "r"), r("attack", "CG5", "not_r"),
            r("attack", "CR3", "r"), r("support", "CR3", "not_r"),
            r("support", "T3", "T1"), r("attack", "T1", "r"), r("support", "T1", "not_r"),
        ]
    })
}

#[tokio::test]
async fn a_text_plain_bag_evaluates_as_the_json_body_of_the_same_qbaf() {
    let s = Server::start().await;
    let json_body = example_1_json();
    let from_json = s.post("/v1/evaluate", &json_body).await;
    let from_bag = evaluate_bag(&s, "", "text/plain; charset=utf-8", EXAMPLE_1).await;
    // The same request after parsing, so the same response, bit for bit.
    assert_eq!(from_bag.ok(), from_json.ok());
    // σ(r) = 0.5 − 0.5·0.01/1.01 (paper Example 1: 0.495).
    let r = from_bag.body["strengths"]["r"].as_f64().unwrap();
    assert!((r - (0.5 - 0.5 * 0.01 / 1.01)).abs() < 1e-15, "{r}");

    // ?semantics= chooses the semantics of a bag, as the JSON field does.
    let mut df = json_body.clone();
    df["semantics"] = json!("df_quad");
    let from_json = s.post("/v1/evaluate", &df).await;
    let from_bag = evaluate_bag(&s, "?semantics=df_quad", "text/plain", EXAMPLE_1).await;
    assert_eq!(from_bag.ok(), from_json.ok());
    assert_eq!(from_bag.body["semantics"], "df_quad");

    // The documented text/plain example evaluates.
    let example = openapi::document()["paths"]["/v1/evaluate"]["post"]["requestBody"]["content"]
        ["text/plain"]["example"]
        .as_str()
        .expect("a documented .bag example");
    let r = evaluate_bag(&s, "", "text/plain", example).await;
    assert_eq!(r.ok()["strengths"].as_object().unwrap().len(), 3);
    s.stop().await;
}

#[tokio::test]
async fn bag_errors_name_line_and_column_and_other_media_types_stay_415() {
    let s = Server::start().await;
    let p = evaluate_bag(&s, "", "text/plain", "arg(a, 0.5).\narg(b 0.5).\n")
        .await
        .problem_type(400, "malformed-bag")
        .clone();
    assert_eq!(
        (p["line"].as_u64(), p["column"].as_u64()),
        (Some(2), Some(7))
    );

    let p = evaluate_bag(&s, "", "text/plain", "arg(a, 0.5).\n\natt(a, ghost).\n")
        .await
        .problem_type(422, "unknown-argument")
        .clone();
    assert_eq!(
        (p["line"].as_u64(), p["column"].as_u64()),
        (Some(3), Some(8))
    );
    assert_eq!(p["field"], "relations[0].to");
    assert_eq!(p["argument"], "ghost");

    let p = evaluate_bag(&s, "", "text/plain", "arg(a, 0.5).\narg(a, 0.7).")
        .await
        .problem_type(422, "duplicate-argument")
        .clone();
    assert_eq!(
        (p["line"].as_u64(), p["column"].as_u64()),
        (Some(2), Some(5))
    );

    let p = evaluate_bag(&s, "", "text/plain", "arg(a, 1.5).")
        .await
        .problem_type(422, "invalid-value")
        .clone();
    assert_eq!(
        (p["field"].as_str(), p["column"].as_u64()),
        (Some("arguments[0].base_score"), Some(8))
    );

    // The query is for bag bodies; a JSON body names its semantics itself.
    let p = evaluate_bag(
        &s,
        "?semantics=df_quad",
        "application/json",
        &example_1_json().to_string(),
    )
    .await
    .problem_type(422, "invalid-query")
    .clone();
    assert_eq!(p["field"], "semantics");
    evaluate_bag(&s, "?semantics=nope", "text/plain", EXAMPLE_1)
        .await
        .problem_type(422, "invalid-query");
    evaluate_bag(&s, "", "text/html", EXAMPLE_1)
        .await
        .problem_type(415, "unsupported-media-type");
    s.stop().await;
}

#[tokio::test]
async fn a_sessions_bag_evaluates_to_the_sessions_strengths() {
    let s = Server::start().await;
    // Paper Example 2 (CG1 at 0.9 against CR2 at 0.7), in the non-default Euler-based semantics
    // so the export's semantics must travel in the query.
    let created = s
        .post(
            "/v1/sessions",
            &json!({
                "framework": "frailty-repeat",
                "active": ["CG1", "CR2"],
                "base_scores": {"CG1": 0.9, "CR2": 0.7},
                "semantics": "euler_based",
                "preferences": {"caregiver": {"r": "-", "not_r": "+"},
                                "care_recipient": {"r": "+", "not_r": "-"}}
            }),
        )
        .await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap().to_string();
    let changed = Reply::send(
        s.client()
            .patch(s.url(&format!("/v1/sessions/{id}")))
            .json(&json!({"activate": ["T3"], "base_scores": {"CG1": 0.6}})),
    )
    .await;
    changed.ok();

    let path = format!("/v1/sessions/{id}/framework.bag");
    let bag = s.get(&path).await;
    assert_eq!(bag.status, StatusCode::OK, "{}", bag.text);
    assert_eq!(bag.header("content-type"), "text/plain; charset=utf-8");
    assert_eq!(bag.header("etag"), "\"2\"");
    // Options and the active arguments only (T1 follows its supporter T3), current scores.
    let args: Vec<&str> = bag.text.lines().filter(|l| l.starts_with("arg(")).collect();
    assert_eq!(
        args,
        [
            "arg(r, 0.5).",
            "arg(not_r, 0.5).",
            "arg(T1, 0.5).",
            "arg(T3, 0.5).",
            "arg(CG1, 0.6).",
            "arg(CR2, 0.7)."
        ]
    );
    assert!(!bag.text.contains("T2") && !bag.text.contains('%'));

    let decision = s.get(&format!("/v1/sessions/{id}/decision")).await;
    let session_strengths = decision.ok()["strengths"].as_object().unwrap().clone();
    let evaluated = evaluate_bag(&s, "?semantics=euler_based", "text/plain", &bag.text).await;
    let strengths = evaluated.ok()["strengths"].as_object().unwrap();
    assert_eq!(
        strengths.keys().collect::<Vec<_>>(),
        session_strengths.keys().collect::<Vec<_>>()
    );
    for (a, v) in strengths {
        // The same semantics over the same active graph; the passes may visit the arguments in
        // another topological order, so allow the rounding of a few operations.
        let (x, y) = (v.as_f64().unwrap(), session_strengths[a].as_f64().unwrap());
        assert!((x - y).abs() < 1e-12, "{a}: {x} vs {y}");
    }

    // The session GETs' caching, and their 404.
    let again = Reply::send(
        s.request(Method::GET, &path)
            .header("if-none-match", "\"2\""),
    )
    .await;
    assert_eq!(again.status, StatusCode::NOT_MODIFIED);
    assert_eq!(again.header("etag"), "\"2\"");
    s.get("/v1/sessions/0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b/framework.bag")
        .await
        .problem_type(404, "not-found");
    s.stop().await;
}

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}
