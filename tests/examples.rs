//! The committed OpenAPI document's examples run: every request body example
//! (`requestBody.content["application/json"].example` or `.examples`, else the body schema's
//! `example`, which is what Swagger UI fills in) is sent to a fresh server
//! (`mupqbaf::http::serve` on 127.0.0.1:0 with a fresh database on the run's backend, tests/support/server.rs),
//! after creating what its path refers to, and must be answered 2xx with a response that conforms to
//! the document (tests/support/openapi.rs). Operations without a body run too, with their path
//! parameters filled in.
//!
//! What a path refers to is made from the document's own examples: a session (`/v1/sessions/{id}…`)
//! from the `POST /v1/sessions` example (a decision, `/v1/decisions/{decision_id}`, is its first), a framework (`/v1/frameworks/{id}`) from the
//! `POST /v1/frameworks` example (which therefore needs an id no fresh server has). Any other path
//! parameter, and every required query parameter, takes its documented `example`.
//!
//! `every_request_body_has_an_example` lists what has no example yet (and what cannot run for it).

use crate::support::openapi;
use crate::support::server::{Reply, Server};

use crate::support::database;

use std::fmt::Write as _;

use reqwest::Method;
use serde_json::{Value, json};

const METHODS: [&str; 5] = ["get", "put", "post", "patch", "delete"];

/// Sends one request without failing on a mismatch with the document (the caller reports it).
async fn exchange(s: &Server, method: &str, path: &str, body: Option<&Value>) -> Reply {
    let method = Method::from_bytes(method.to_ascii_uppercase().as_bytes()).unwrap();
    let mut req = s.request(method, path);
    if let Some(b) = body {
        req = req.json(b);
    }
    Reply::read(req).await
}

/// One request the document's examples make possible.
struct Call {
    /// `POST /v1/sessions (createSession), example "x"`.
    label: String,
    method: String,
    template: String,
    body: Option<Value>,
    query: String,
    needs: Option<Needs>,
}

/// What the path refers to, created first.
#[derive(Clone, Copy)]
enum Needs {
    Session,
    Framework,
    /// A decision: the one a session made from the `POST /v1/sessions` example took.
    Decision,
    /// An interaction, made from the `POST /v1/interactions` example.
    Interaction,
}

/// The calls, and what keeps other operations from running (no example).
struct Plan {
    calls: Vec<Call>,
    missing: Vec<String>,
}

/// Follows a local `$ref` (`#/components/examples/...`, `#/components/parameters/...`).
fn deref<'a>(doc: &'a Value, mut v: &'a Value) -> &'a Value {
    for _ in 0..16 {
        match v.get("$ref").and_then(Value::as_str) {
            Some(r) => match r.strip_prefix('#').and_then(|p| doc.pointer(p)) {
                Some(target) => v = target,
                None => return v,
            },
            None => return v,
        }
    }
    v
}

/// The request body examples of an operation, by name (`example` is named "example").
fn body_examples(doc: &Value, op: &Value) -> Option<Vec<(String, Value)>> {
    let body = deref(doc, op.get("requestBody")?);
    let media = body.get("content")?.get("application/json")?;
    let mut out = Vec::new();
    if let Some(e) = media.get("example") {
        out.push(("example".to_string(), e.clone()));
    }
    if let Some(map) = media.get("examples").and_then(Value::as_object) {
        for (name, e) in map {
            if let Some(v) = deref(doc, e).get("value") {
                out.push((name.clone(), v.clone()));
            }
        }
    }
    // Without a media-type example, Swagger UI and generators use the body schema's own.
    if out.is_empty()
        && let Some(schema) = media.get("schema")
    {
        let schema = deref(doc, schema);
        if let Some(e) = schema.get("example") {
            out.push(("schema example".to_string(), e.clone()));
        } else if let Some(first) = schema.get("examples").and_then(|e| e.get(0)) {
            out.push(("schema example".to_string(), first.clone()));
        }
    }
    Some(out)
}

fn operation_label(method: &str, template: &str, op: &Value) -> String {
    match op["operationId"].as_str() {
        Some(id) => format!("{} {template} ({id})", method.to_ascii_uppercase()),
        None => format!("{} {template}", method.to_ascii_uppercase()),
    }
}

/// The first request body example of `POST template`, if any.
fn creation_example(doc: &Value, template: &str) -> Option<Value> {
    body_examples(doc, &doc["paths"][template]["post"])?
        .into_iter()
        .next()
        .map(|(_, v)| v)
}

fn plan(doc: &Value) -> Plan {
    let mut calls = Vec::new();
    let mut missing = Vec::new();
    let has_session_example = creation_example(doc, "/v1/sessions").is_some();
    let has_framework_example = creation_example(doc, "/v1/frameworks").is_some();
    let has_interaction_example = creation_example(doc, "/v1/interactions").is_some();
    for (template, item) in doc["paths"].as_object().expect("paths") {
        for method in METHODS {
            let Some(op) = item.get(method) else { continue };
            let label = operation_label(method, template, op);
            let mut blocked = Vec::new();

            // Path parameters.
            let needs = if template.starts_with("/v1/sessions/{id}")
                || template.starts_with("/v1/decisions/{decision_id}")
            {
                if !has_session_example {
                    blocked.push(
                        "{id} needs a session, made from the POST /v1/sessions example, which is \
                         missing"
                            .to_string(),
                    );
                }
                Some(if template.starts_with("/v1/decisions") {
                    Needs::Decision
                } else {
                    Needs::Session
                })
            } else if template.starts_with("/v1/frameworks/{id}") {
                if !has_framework_example {
                    blocked.push(
                        "{id} needs a framework, made from the POST /v1/frameworks example, which \
                         is missing"
                            .to_string(),
                    );
                }
                Some(Needs::Framework)
            } else if template.starts_with("/v1/interactions/{id}") {
                if !has_interaction_example {
                    blocked.push(
                        "{id} needs an interaction, made from the POST /v1/interactions example, \
                         which is missing"
                            .to_string(),
                    );
                }
                Some(Needs::Interaction)
            } else {
                None
            };
            let mut path = template.clone();
            let mut query = Vec::new();
            let params = item["parameters"]
                .as_array()
                .into_iter()
                .chain(op["parameters"].as_array())
                .flatten()
                .map(|p| deref(doc, p));
            for p in params {
                let name = p["name"].as_str().unwrap_or("?");
                let example = p.get("example").or_else(|| p["schema"].get("example"));
                match p["in"].as_str() {
                    Some("path") if needs.is_some() && (name == "id" || name == "decision_id") => {}
                    Some("path") => match example {
                        Some(e) => {
                            let v = e.as_str().map_or_else(|| e.to_string(), str::to_string);
                            path = path.replace(&format!("{{{name}}}"), &v);
                        }
                        None => blocked.push(format!("path parameter {name} has no example")),
                    },
                    Some("query") if p["required"] == true => match example {
                        Some(e) => {
                            let v = e.as_str().map_or_else(|| e.to_string(), str::to_string);
                            query.push(format!("{name}={v}"));
                        }
                        None => blocked.push(format!("query parameter {name} has no example")),
                    },
                    _ => {}
                }
            }
            let query = if query.is_empty() {
                String::new()
            } else {
                format!("?{}", query.join("&"))
            };

            // The body.
            let bodies: Vec<(Option<String>, Option<Value>)> = match body_examples(doc, op) {
                None if op.get("requestBody").is_some() => {
                    blocked.push("the request body has no application/json content".into());
                    Vec::new()
                }
                None => vec![(None, None)],
                Some(examples) if examples.is_empty() => {
                    blocked.push("the request body has no example".into());
                    Vec::new()
                }
                Some(examples) => examples
                    .into_iter()
                    .map(|(n, v)| (Some(n), Some(v)))
                    .collect(),
            };
            if !blocked.is_empty() {
                missing.push(format!("{label}: {}", blocked.join("; ")));
                continue;
            }
            for (name, body) in bodies {
                calls.push(Call {
                    label: match &name {
                        Some(n) => format!("{label}, example {n:?}"),
                        None => label.clone(),
                    },
                    method: method.to_string(),
                    template: path.clone(),
                    body,
                    query: query.clone(),
                    needs,
                });
            }
        }
    }
    Plan { calls, missing }
}

/// Runs one call on a fresh server; `Err` says what went wrong.
async fn run(doc: &Value, call: &Call) -> Result<(), String> {
    let s = Server::start().await;
    let mut path = call.template.clone();
    let setup = match call.needs {
        None => Ok(()),
        Some(needs) => {
            let (collection, what) = match needs {
                Needs::Session | Needs::Decision => ("/v1/sessions", "session"),
                Needs::Framework => ("/v1/frameworks", "framework"),
                Needs::Interaction => ("/v1/interactions", "interaction"),
            };
            let body = creation_example(doc, collection).expect("planned with an example");
            let created = exchange(&s, "post", collection, Some(&body)).await;
            match (created.status.as_u16(), created.body["id"].as_str()) {
                (201, Some(id)) => {
                    path = path.replace("{id}", id);
                    if let Some(d) = created.body["decision"]["decision_id"].as_str() {
                        path = path.replace("{decision_id}", d);
                    }
                    created
                        .conformance()
                        .map_err(|e| format!("creating the {what}: {e}"))
                }
                _ => Err(format!(
                    "creating the {what} from the POST {collection} example answered {}: {}",
                    created.status.as_u16(),
                    created.text
                )),
            }
        }
    };
    let result = match setup {
        Err(e) => Err(e),
        Ok(()) => {
            let a = exchange(
                &s,
                &call.method,
                &format!("{path}{}", call.query),
                call.body.as_ref(),
            )
            .await;
            if !(200..300).contains(&a.status.as_u16()) {
                Err(format!(
                    "answered {}: {}",
                    a.status.as_u16(),
                    clip(&a.text, 600)
                ))
            } else {
                a.conformance()
            }
        }
    };
    s.stop().await;
    result
}

fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(max).collect::<String>())
    }
}

#[tokio::test]
async fn every_documented_example_answers_2xx_and_conforms() {
    let doc = openapi::document();
    let plan = plan(doc);
    assert!(!plan.calls.is_empty(), "the document gives nothing to run");
    let mut failures = String::new();
    for call in &plan.calls {
        if let Err(e) = run(doc, call).await {
            let _ = writeln!(
                failures,
                "- {}:\n    {}",
                call.label,
                e.replace('\n', "\n    ")
            );
        }
    }
    assert!(
        failures.is_empty(),
        "documented examples that do not run (each on a fresh server):\n{failures}"
    );
}

#[test]
fn every_request_body_has_an_example() {
    let plan = plan(openapi::document());
    assert!(
        plan.missing.is_empty(),
        "{} operation(s) cannot run from the document's examples (give each request body an \
         `example` in openapi/openapi.json):\n- {}",
        plan.missing.len(),
        plan.missing.join("\n- ")
    );
}

/// The conformance check itself, on made-up responses: it passes what the document allows and
/// names the JSON pointers of what it does not.
#[test]
fn the_conformance_check_finds_mismatches() {
    let problem = json!({
        "type": "https://mupqbaf.example/problems/not-found",
        "title": "Not found",
        "status": 404,
        "detail": "no session 0000",
        "instance": "0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b"
    });
    let pj = "application/problem+json";
    openapi::validate("GET", "/v1/sessions/0000", 404, pj, &problem).unwrap();
    // A query string is not part of the path.
    openapi::validate(
        "GET",
        "/v1/sessions/0000/decision?explain=true",
        404,
        pj,
        &problem,
    )
    .unwrap();
    // No body where none is documented, and on 304.
    openapi::validate_response("GET", "/v1/sessions/x", 304, "", None).unwrap();
    // Unknown routes and unsupported methods: problem documents.
    openapi::validate("GET", "/v2/nothing", 404, pj, &problem).unwrap();
    openapi::validate("PUT", "/v1/sessions", 405, pj, &problem).unwrap();

    // The offending value and keyword, by JSON pointer (in the body and in the document).
    let mut bad = problem.clone();
    bad["status"] = json!("404");
    bad.as_object_mut().unwrap().remove("title");
    let e = openapi::validate("GET", "/v1/sessions/0000", 404, pj, &bad).unwrap_err();
    assert!(e.contains("body pointer \"/status\""), "{e}");
    assert!(
        e.contains("schema #/components/schemas/Problem/properties/status/type"),
        "{e}"
    );
    assert!(
        e.contains("schema #/components/schemas/Problem/required"),
        "{e}"
    );
    assert!(e.contains("\"title\" is a required property"), "{e}");
    // An undocumented status, content type or path.
    let e = openapi::validate("GET", "/v1/sessions/0000", 418, pj, &problem).unwrap_err();
    assert!(e.contains("status 418 is not documented"), "{e}");
    let e = openapi::validate(
        "GET",
        "/v1/sessions/0000",
        404,
        "application/json",
        &problem,
    )
    .unwrap_err();
    assert!(
        e.contains("content type \"application/json\" is not documented"),
        "{e}"
    );
    let e =
        openapi::validate("GET", "/v2/nothing", 200, "application/json", &json!({})).unwrap_err();
    assert!(e.contains("no documented path matches"), "{e}");
    let e =
        openapi::validate("PUT", "/v1/sessions", 200, "application/json", &json!({})).unwrap_err();
    assert!(e.contains("only 405 is expected"), "{e}");
    // A body where the document has none, and none where it has one.
    let e = openapi::validate("GET", "/v1/sessions/x", 304, pj, &problem).unwrap_err();
    assert!(e.contains("gives it no content"), "{e}");
    let e = openapi::validate_response("GET", "/v1/sessions/x", 200, "", None).unwrap_err();
    assert!(e.contains("has no body"), "{e}");
    // Closed world: a member the schema does not declare is a mismatch, wherever it is.
    let mut extra = problem.clone();
    extra["bogus"] = json!(1);
    let e = openapi::validate("GET", "/v1/sessions/0000", 404, pj, &extra).unwrap_err();
    assert!(e.contains("body pointer \"/bogus\""), "{e}");
    assert!(
        e.contains("schema #/components/schemas/Problem/properties"),
        "{e}"
    );
    assert!(e.contains("\"bogus\" is sent but not declared"), "{e}");
}

/// The document itself: operation ids present and unique, every `$ref` resolves inside it, every
/// path parameter declared, every schema a valid JSON Schema 2020-12 that compiles. (A structural
/// check in `cargo test`; it is not a full OpenAPI 3.1 validator.)
#[test]
fn the_document_is_well_formed() {
    let doc = openapi::document();
    let mut problems = Vec::new();
    let mut ids: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for (template, item) in doc["paths"].as_object().expect("paths") {
        for method in METHODS {
            let Some(op) = item.get(method) else { continue };
            let name = format!("{} {template}", method.to_ascii_uppercase());
            match op["operationId"].as_str() {
                Some(id) => ids.entry(id.to_string()).or_default().push(name.clone()),
                None => problems.push(format!("{name}: no operationId")),
            }
            let declared: Vec<&str> = item["parameters"]
                .as_array()
                .into_iter()
                .chain(op["parameters"].as_array())
                .flatten()
                .map(|p| deref(doc, p))
                .filter(|p| p["in"] == "path")
                .filter_map(|p| p["name"].as_str())
                .collect();
            for segment in template.split('/') {
                if let Some(param) = segment.strip_prefix('{').and_then(|s| s.strip_suffix('}')) {
                    if !declared.contains(&param) {
                        problems.push(format!("{name}: path parameter {param} is not declared"));
                    }
                }
            }
        }
    }
    for (id, ops) in &ids {
        if ops.len() > 1 {
            problems.push(format!(
                "operationId {id:?} is used {} times: {}",
                ops.len(),
                ops.join(", ")
            ));
        }
    }
    // Every $ref resolves; every schema is a valid 2020-12 schema.
    fn visit(doc: &Value, v: &Value, at: String, in_schema: bool, problems: &mut Vec<String>) {
        match v {
            Value::Object(map) => {
                if let Some(r) = map.get("$ref").and_then(Value::as_str) {
                    let resolves = r
                        .strip_prefix('#')
                        .is_some_and(|p| doc.pointer(p).is_some());
                    if !resolves {
                        problems.push(format!(
                            "#{at}: $ref {r:?} does not resolve in the document"
                        ));
                    }
                }
                for (k, child) in map {
                    let child_at = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                    if k == "schema" && !in_schema {
                        if let Err(e) = jsonschema::draft202012::meta::validate(child) {
                            problems.push(format!("#{child_at}: not a JSON Schema 2020-12: {e}"));
                        }
                    }
                    visit(doc, child, child_at, in_schema || k == "schema", problems);
                }
            }
            Value::Array(items) => {
                for (i, child) in items.iter().enumerate() {
                    visit(doc, child, format!("{at}/{i}"), in_schema, problems);
                }
            }
            _ => {}
        }
    }
    visit(doc, doc, String::new(), false, &mut problems);
    for (name, schema) in doc["components"]["schemas"]
        .as_object()
        .into_iter()
        .flatten()
    {
        if let Err(e) = jsonschema::draft202012::meta::validate(schema) {
            problems.push(format!(
                "#/components/schemas/{name}: not a JSON Schema 2020-12: {e}"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "openapi/openapi.json is not well formed:\n- {}",
        problems.join("\n- ")
    );
}

#[test]
fn on_postgres() {
    database::rerun_on_postgres(module_path!());
}
