//! Response conformance: checks an HTTP response against the committed `openapi/openapi.json`.
//!
//! Use it with `use crate::support::openapi;`; tests/support/server.rs's `Reply` checks every
//! response it reads with it.
//!
//! [`validate`] finds the operation whose path template (`/v1/sessions/{id}/decision`) matches the
//! concrete path, the response documented for the status (or `default`), checks the content type is
//! one documented for it, and validates the body against that response's schema with the
//! `jsonschema` crate (JSON Schema 2020-12, which OpenAPI 3.1 uses). A status the operation does not
//! document is a failure in itself.
//!
//! References: the whole document is registered once, as a JSON Schema 2020-12 resource under
//! [`DOCUMENT_URI`], in a `jsonschema::Registry`; the validator for a response is built from the
//! wrapper `{"$ref": "<DOCUMENT_URI>#<pointer to the response's schema>"}`, so the schema is
//! evaluated in place and every `#/components/...` reference in it resolves within the document.
//! Nothing is ever fetched (the validators are built `offline`). Compiled validators are cached per
//! schema location.
//!
//! Strictness, beyond plain JSON Schema validation:
//! - formats assert (`date-time`, `uuid`, ... and OpenAPI's `int32`/`int64`);
//! - closed world: a member the schema does not declare (by `properties`, `patternProperties`,
//!   `additionalProperties` or `unevaluatedProperties`) is a mismatch, in every object of the body
//!   whose schema declares any; objects described as free-form (`{"type": "object"}`) are not
//!   checked;
//! - media types: same type/subtype, every parameter the document gives present and equal, no
//!   parameter other than `charset` added (`text/plain` documents `text/plain; charset=utf-8`);
//! - a documented body must be there, and a body must be documented (except on 304).
//!
//! Responses that belong to no operation, all answered by the server outside the handlers:
//! - a path no template matches must be answered 404 with a `Problem`
//!   (`#/components/schemas/Problem`) as `application/problem+json`;
//! - a method the path does not document must be answered 405 the same way, except a CORS preflight
//!   (`OPTIONS` answered 2xx with an empty body by the CORS layer);
//! - the Swagger UI under `/docs` and the session viewer under `/ui` (HTML pages, deliberately left
//!   out of the document; `tests/ui.rs` checks them) are not part of the API and are not checked.
//!
//! Failures name the JSON pointer of the offending value in the response body and of the failing
//! keyword in the document.
//!
//! Setting `OPENAPI_CONFORMANCE_LOG=<file>` makes [`conformance`] (and so [`assert_conforms`])
//! append each failure to that file as a JSON line instead of failing, so one run lists every
//! mismatch (the document's work list); it also records which declared properties each object had,
//! to find fields that are always sent but not `required`. Without it every mismatch fails the test.
#![allow(dead_code)]

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::{Arc, Mutex, OnceLock};

use jsonschema::error::ValidationErrorKind;
use jsonschema::{Draft, Registry, ValidationError, Validator};
use serde_json::{Value, json};

/// The base URI the document is registered under (never fetched).
pub const DOCUMENT_URI: &str = "urn:mupqbaf:openapi";

/// The parsed document, its registry and the compiled validators.
pub struct Contract {
    document: Value,
    registry: Registry<'static>,
    validators: Mutex<HashMap<String, Arc<Validator>>>,
}

/// One mismatch between a response and the document.
#[derive(Debug, Clone)]
pub struct Failure {
    /// `GET /v1/sessions/{id}` (the path template), or the concrete path when no template matches.
    pub operation: String,
    pub operation_id: Option<String>,
    pub status: u16,
    pub content_type: String,
    /// JSON pointer of the offending value in the response body (empty: the whole body, or not
    /// about the body).
    pub instance: String,
    /// JSON pointer of the failing keyword in `openapi/openapi.json` (or of the response object).
    pub schema: String,
    pub message: String,
    /// The message with the instance's value masked (stable across runs, for de-duplication).
    pub masked: String,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} -> {}", self.operation, self.status)?;
        if let Some(id) = &self.operation_id {
            write!(f, " (operationId {id})")?;
        }
        if !self.content_type.is_empty() {
            write!(f, " [{}]", self.content_type)?;
        }
        write!(
            f,
            ": at body pointer {:?}, schema #{}: {}",
            self.instance, self.schema, self.message
        )
    }
}

/// The committed document, parsed and registered once per test binary.
pub fn contract() -> &'static Contract {
    static CONTRACT: OnceLock<Contract> = OnceLock::new();
    CONTRACT.get_or_init(|| {
        let text = include_str!("../../openapi/openapi.json");
        let document: Value = serde_json::from_str(text).expect("openapi/openapi.json is JSON");
        let registry = Registry::new()
            .draft(Draft::Draft202012)
            .add(
                DOCUMENT_URI,
                Draft::Draft202012.create_resource(document.clone()),
            )
            .and_then(|b| b.prepare())
            .expect("the OpenAPI document registers as a JSON Schema 2020-12 resource");
        Contract {
            document,
            registry,
            validators: Mutex::new(HashMap::new()),
        }
    })
}

/// The committed document.
pub fn document() -> &'static Value {
    &contract().document
}

/// Checks one response; `Err` lists every mismatch, one a line.
///
/// `concrete_path` may carry a query string (ignored). `content_type` is the response's
/// `Content-Type` (empty when it has none). `body` is the parsed JSON body, or for a non-JSON
/// content type the text as a JSON string; pass `Value::Null` with an empty content type for a
/// response without a body (see [`validate_response`] for that case spelled out).
pub fn validate(
    method: &str,
    concrete_path: &str,
    status: u16,
    content_type: &str,
    body: &Value,
) -> Result<(), String> {
    let body = if content_type.is_empty() && body.is_null() {
        None
    } else {
        Some(body)
    };
    validate_response(method, concrete_path, status, content_type, body)
}

/// As [`validate`], with `None` for a response without a body (204, 304, an empty preflight).
pub fn validate_response(
    method: &str,
    concrete_path: &str,
    status: u16,
    content_type: &str,
    body: Option<&Value>,
) -> Result<(), String> {
    let failures = contract().check(method, concrete_path, status, content_type, body);
    if failures.is_empty() {
        return Ok(());
    }
    let mut msg = format!(
        "{method} {concrete_path} answered {status} not as openapi/openapi.json documents:\n"
    );
    for f in &failures {
        let _ = writeln!(msg, "  {f}");
    }
    Err(msg)
}

/// Checks a raw response as an HTTP test receives it: the body text is parsed as JSON for a JSON
/// content type (`application/json`, `*+json`) and taken as a string otherwise; an empty body is no
/// body. `Err` describes every mismatch and shows the body. With `OPENAPI_CONFORMANCE_LOG` set, the
/// mismatches are appended to that file instead and the result is `Ok`.
pub fn conformance(
    method: &str,
    concrete_path: &str,
    status: u16,
    content_type: &str,
    text: &str,
) -> Result<(), String> {
    let c = contract();
    let failures = if text.is_empty() {
        c.check(method, concrete_path, status, content_type, None)
    } else if is_json(content_type) {
        match serde_json::from_str::<Value>(text) {
            Ok(body) => c.check(method, concrete_path, status, content_type, Some(&body)),
            Err(e) => {
                let (operation, operation_id) = c.describe(method, concrete_path);
                vec![Failure {
                    operation,
                    operation_id,
                    status,
                    content_type: content_type.to_string(),
                    instance: String::new(),
                    schema: String::new(),
                    message: format!("the body is not JSON ({e}): {}", clip(text, 200)),
                    masked: "the body is not JSON".to_string(),
                }]
            }
        }
    } else {
        let body = Value::String(text.to_string());
        c.check(method, concrete_path, status, content_type, Some(&body))
    };
    if failures.is_empty() {
        return Ok(());
    }
    if let Some(log) = std::env::var_os("OPENAPI_CONFORMANCE_LOG") {
        log_failures(&log, method, concrete_path, &failures);
        return Ok(());
    }
    let mut msg = format!(
        "{method} {concrete_path} answered {status} not as openapi/openapi.json documents:\n"
    );
    for f in &failures {
        let _ = writeln!(msg, "  {f}");
    }
    let _ = write!(msg, "  body: {}", clip(text, 2000));
    Err(msg)
}

/// [`conformance`], panicking on a mismatch.
#[track_caller]
pub fn assert_conforms(
    method: &str,
    concrete_path: &str,
    status: u16,
    content_type: &str,
    text: &str,
) {
    if let Err(msg) = conformance(method, concrete_path, status, content_type, text) {
        panic!("{msg}");
    }
}

fn log_failures(log: &std::ffi::OsStr, method: &str, concrete_path: &str, failures: &[Failure]) {
    static LOCK: Mutex<()> = Mutex::new(());
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
        .expect("OPENAPI_CONFORMANCE_LOG opens");
    let test = std::thread::current().name().unwrap_or("?").to_string();
    for f in failures {
        let line = json!({
            "test": test,
            "request": format!("{method} {concrete_path}"),
            "operation": f.operation,
            "operation_id": f.operation_id,
            "status": f.status,
            "content_type": f.content_type,
            "instance": f.instance,
            "schema": f.schema,
            "message": f.message,
            "masked": f.masked,
        });
        let _ = writeln!(file, "{line}");
    }
}

/// `application/json` and `application/<something>+json`.
pub fn is_json(content_type: &str) -> bool {
    let (essence, _) = media_type(content_type);
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// The lower-cased `type/subtype` and the parameters (lower-cased names, unquoted values).
fn media_type(value: &str) -> (String, Vec<(String, String)>) {
    let mut parts = value.split(';');
    let essence = parts.next().unwrap_or("").trim().to_ascii_lowercase();
    let params = parts
        .filter_map(|p| {
            let (k, v) = p.split_once('=')?;
            Some((
                k.trim().to_ascii_lowercase(),
                v.trim().trim_matches('"').to_string(),
            ))
        })
        .collect();
    (essence, params)
}

/// Whether a response's content type is the documented media type `key`: same type and subtype,
/// every parameter of the key present with the same value, and no other parameter than `charset`.
fn media_type_matches(key: &str, actual: &str) -> bool {
    let (k, kp) = media_type(key);
    let (a, ap) = media_type(actual);
    if k != a {
        return false;
    }
    let documented = |name: &str| kp.iter().any(|(n, _)| n == name);
    kp.iter().all(|(n, v)| {
        ap.iter()
            .any(|(an, av)| an == n && (av == v || (n == "charset" && av.eq_ignore_ascii_case(v))))
    }) && ap.iter().all(|(n, _)| documented(n) || n == "charset")
}

/// RFC 6901 escaping of one reference token.
fn escape_token(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// Percent-encodes a JSON pointer for a URI fragment (RFC 6901 section 6).
fn fragment(pointer: &str) -> String {
    let mut out = String::with_capacity(pointer.len());
    for b in pointer.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let cut: String = s.chars().take(max).collect();
        format!("{cut}…")
    }
}

/// Matches a concrete path (no query) against a template, segment by segment; `{name}` matches
/// any one non-empty segment. Returns the number of literal segments (more is more specific).
fn template_matches(template: &str, path: &str) -> Option<usize> {
    let t: Vec<&str> = template.split('/').collect();
    let p: Vec<&str> = path.split('/').collect();
    if t.len() != p.len() {
        return None;
    }
    let mut literal = 0;
    for (ts, ps) in t.iter().zip(&p) {
        if ts.starts_with('{') && ts.ends_with('}') {
            if ps.is_empty() {
                return None;
            }
        } else if ts == ps {
            literal += 1;
        } else {
            return None;
        }
    }
    Some(literal)
}

impl Contract {
    /// The path template matching `path` (the most specific one when several do).
    pub fn template_for(&self, path: &str) -> Option<&str> {
        let path = path.split('?').next().unwrap_or(path);
        self.document["paths"]
            .as_object()?
            .keys()
            .filter_map(|t| template_matches(t, path).map(|n| (n, t)))
            .max_by_key(|(n, _)| *n)
            .map(|(_, t)| t.as_str())
    }

    /// `METHOD /template` and the operation id, for messages.
    fn describe(&self, method: &str, path: &str) -> (String, Option<String>) {
        let method = method.to_ascii_uppercase();
        match self.template_for(path) {
            Some(t) => (
                format!("{method} {t}"),
                self.document["paths"][t][method.to_ascii_lowercase()]["operationId"]
                    .as_str()
                    .map(str::to_string),
            ),
            None => (format!("{method} {path}"), None),
        }
    }

    /// Follows a `$ref` to a place in this document (response objects may be references to
    /// `#/components/responses/...`). Returns the object and its pointer.
    fn deref<'a>(
        &'a self,
        mut value: &'a Value,
        mut pointer: String,
    ) -> Result<(&'a Value, String), String> {
        for _ in 0..16 {
            let Some(r) = value.get("$ref").and_then(Value::as_str) else {
                return Ok((value, pointer));
            };
            let Some(p) = r.strip_prefix('#') else {
                return Err(format!("{pointer}: $ref {r:?} leaves the document"));
            };
            value = self
                .document
                .pointer(p)
                .ok_or_else(|| format!("{pointer}: $ref {r:?} resolves to nothing"))?;
            pointer = p.to_string();
        }
        Err(format!("{pointer}: $ref chain too long"))
    }

    /// The compiled validator for the schema at `pointer` in the document (cached).
    fn validator(&self, pointer: &str) -> Result<Arc<Validator>, String> {
        let mut cache = self.validators.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(v) = cache.get(pointer) {
            return Ok(v.clone());
        }
        let wrapper = json!({"$ref": format!("{DOCUMENT_URI}#{}", fragment(pointer))});
        let validator = jsonschema::options()
            .with_draft(Draft::Draft202012)
            .with_registry(&self.registry)
            .offline()
            .should_validate_formats(true)
            .with_number_format("int32", |n: &serde_json::Number| {
                n.as_i64().is_some_and(|v| i32::try_from(v).is_ok())
            })
            .with_number_format("int64", |n: &serde_json::Number| n.as_i64().is_some())
            .with_number_format("uint32", |n: &serde_json::Number| {
                n.as_u64().is_some_and(|v| u32::try_from(v).is_ok())
            })
            .with_number_format("uint64", |n: &serde_json::Number| n.as_u64().is_some())
            .with_number_format("float", |_: &serde_json::Number| true)
            .with_number_format("double", |_: &serde_json::Number| true)
            .build(&wrapper)
            .map_err(|e| format!("the schema at #{pointer} does not compile: {e}"))?;
        let validator = Arc::new(validator);
        cache.insert(pointer.to_string(), validator.clone());
        Ok(validator)
    }

    /// Every mismatch between the response and the document (empty: it conforms).
    pub fn check(
        &self,
        method: &str,
        concrete_path: &str,
        status: u16,
        content_type: &str,
        body: Option<&Value>,
    ) -> Vec<Failure> {
        let path = concrete_path.split('?').next().unwrap_or(concrete_path);
        let (operation, operation_id) = self.describe(method, path);
        let fail = |schema: String, message: String| Failure {
            operation: operation.clone(),
            operation_id: operation_id.clone(),
            status,
            content_type: content_type.to_string(),
            instance: String::new(),
            schema,
            masked: message.clone(),
            message,
        };
        if ["/docs", "/ui"]
            .iter()
            .any(|p| path == *p || path.starts_with(&format!("{p}/")))
        {
            return Vec::new();
        }
        let method_lc = method.to_ascii_lowercase();
        let Some(template) = self.template_for(path) else {
            if status != 404 {
                return vec![fail(
                    "/paths".into(),
                    format!(
                        "no documented path matches {path}, so only 404 is expected, not {status}"
                    ),
                )];
            }
            return self.check_problem(fail, status, content_type, body);
        };
        let path_pointer = format!("/paths/{}", escape_token(template));
        let Some(op) = self.document["paths"][template].get(&method_lc) else {
            if method_lc == "options" && (200..300).contains(&status) && body.is_none() {
                return Vec::new(); // a CORS preflight, answered before routing
            }
            if status != 405 {
                return vec![fail(
                    path_pointer,
                    format!(
                        "{template} documents no {} operation, so only 405 is expected, not {status}",
                        method.to_ascii_uppercase()
                    ),
                )];
            }
            return self.check_problem(fail, status, content_type, body);
        };
        let op_pointer = format!("{path_pointer}/{method_lc}");
        let responses = &op["responses"];
        let code = status.to_string();
        let range = format!("{}XX", status / 100);
        let key = [code.as_str(), range.as_str(), "default"]
            .into_iter()
            .find(|k| responses.get(*k).is_some());
        let Some(key) = key else {
            let documented: Vec<&str> = responses
                .as_object()
                .map(|m| m.keys().map(String::as_str).collect())
                .unwrap_or_default();
            return vec![fail(
                format!("{op_pointer}/responses"),
                format!(
                    "status {status} is not documented (documented: {})",
                    documented.join(", ")
                ),
            )];
        };
        let (response, response_pointer) = match self.deref(
            &responses[key],
            format!("{op_pointer}/responses/{}", escape_token(key)),
        ) {
            Ok(r) => r,
            Err(e) => return vec![fail(format!("{op_pointer}/responses/{key}"), e)],
        };
        let content = response.get("content").and_then(Value::as_object);
        let Some(body) = body else {
            // No body: right when the response documents none, and always for 304 (RFC 9110).
            if status == 304 || content.is_none_or(|c| c.is_empty()) {
                return Vec::new();
            }
            return vec![fail(
                format!("{response_pointer}/content"),
                "the response has no body, but the document gives it content".into(),
            )];
        };
        let Some(content) = content.filter(|c| !c.is_empty()) else {
            return vec![fail(
                response_pointer,
                format!(
                    "the response has a body ({content_type}), but the document gives it no content"
                ),
            )];
        };
        // The most specific documented media type that matches (most parameters).
        let media = content
            .keys()
            .filter(|k| media_type_matches(k, content_type))
            .max_by_key(|k| media_type(k).1.len());
        let Some(media) = media else {
            let documented: Vec<&str> = content.keys().map(String::as_str).collect();
            return vec![fail(
                format!("{response_pointer}/content"),
                format!(
                    "content type {content_type:?} is not documented (documented: {})",
                    documented.join(", ")
                ),
            )];
        };
        let media_pointer = format!("{response_pointer}/content/{}", escape_token(media));
        if content[media].get("schema").is_none() {
            return Vec::new();
        }
        self.check_schema(fail, &format!("{media_pointer}/schema"), body)
    }

    /// A response outside every operation (unknown route, unsupported method): a problem document.
    fn check_problem(
        &self,
        fail: impl Fn(String, String) -> Failure,
        status: u16,
        content_type: &str,
        body: Option<&Value>,
    ) -> Vec<Failure> {
        let pointer = "/components/schemas/Problem";
        if self.document.pointer(pointer).is_none() {
            return vec![fail(
                pointer.into(),
                "the document has no Problem schema".into(),
            )];
        }
        if !media_type_matches("application/problem+json", content_type) {
            return vec![fail(
                pointer.into(),
                format!(
                    "a {status} outside the documented operations must be application/problem+json, not {content_type:?}"
                ),
            )];
        }
        match body {
            Some(body) => self.check_schema(fail, pointer, body),
            None => vec![fail(
                pointer.into(),
                format!("a {status} must carry a problem document"),
            )],
        }
    }

    fn check_schema(
        &self,
        fail: impl Fn(String, String) -> Failure,
        pointer: &str,
        body: &Value,
    ) -> Vec<Failure> {
        let validator = match self.validator(pointer) {
            Ok(v) => v,
            Err(e) => return vec![fail(pointer.to_string(), e)],
        };
        let failures: Vec<Failure> = validator
            .iter_errors(body)
            .map(|e| {
                let mut f = fail(keyword_location(&e, pointer), String::new());
                f.instance = e.instance_path().to_string();
                f.message = clip(&e.to_string(), 300);
                f.masked = e.masked().to_string();
                let mut detail = String::new();
                branches(&e, 1, &mut detail);
                f.message.push_str(&detail);
                f.masked.push_str(&detail);
                f
            })
            .collect();
        if !failures.is_empty() {
            return failures;
        }
        undeclared_properties(&validator, body, &fail)
    }
}

/// The closed-world check on a valid body: every member of every object in the body must be one
/// the schema evaluated there (`properties`, `patternProperties`, `additionalProperties`,
/// `unevaluatedProperties`, as the evaluation's annotations record them). An object the schema says
/// nothing about (no such keyword applies to it, e.g. `{"type": "object"}`) is free-form and not
/// checked. JSON Schema allows undeclared members by default; a truthful document declares every
/// field the server sends.
fn undeclared_properties(
    validator: &Validator,
    body: &Value,
    fail: &impl Fn(String, String) -> Failure,
) -> Vec<Failure> {
    let evaluation = validator.evaluate(body);
    // instance location -> (evaluated member names, the keywords' locations)
    let mut evaluated: HashMap<String, (Vec<String>, Vec<String>)> = HashMap::new();
    let log = std::env::var_os("OPENAPI_CONFORMANCE_LOG");
    for a in evaluation.iter_annotations() {
        let location = match a.absolute_keyword_location {
            Some(uri) => uri
                .as_str()
                .split_once('#')
                .map_or_else(|| uri.as_str().to_string(), |(_, f)| percent_decode(f)),
            None => a.schema_location.to_string(),
        };
        let keyword = location.rsplit('/').next().unwrap_or("");
        if !matches!(
            keyword,
            "properties" | "patternProperties" | "additionalProperties" | "unevaluatedProperties"
        ) {
            continue;
        }
        let names: Vec<String> = a
            .annotations
            .value()
            .as_array()
            .map(|l| {
                l.iter()
                    .filter_map(|n| n.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default();
        if keyword == "properties" {
            if let Some(log) = &log {
                observe(log, &location, &names);
            }
        }
        let entry = evaluated
            .entry(a.instance_location.to_string())
            .or_default();
        entry.0.extend(names);
        entry.1.push(location);
    }
    let mut out = Vec::new();
    walk(body, String::new(), &mut |at, object| {
        let Some((names, keywords)) = evaluated.get(at) else {
            return;
        };
        for key in object.keys() {
            if !names.contains(key) {
                let mut f = fail(
                    keywords[0].clone(),
                    format!("property {key:?} is sent but not declared by the schema"),
                );
                f.instance = format!("{at}/{}", escape_token(key));
                f.masked = f.message.clone();
                out.push(f);
            }
        }
    });
    out
}

/// Calls `visit` with the pointer of every object in `value`.
fn walk(value: &Value, at: String, visit: &mut impl FnMut(&str, &serde_json::Map<String, Value>)) {
    match value {
        Value::Object(map) => {
            visit(&at, map);
            for (k, v) in map {
                walk(v, format!("{at}/{}", escape_token(k)), visit);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                walk(v, format!("{at}/{i}"), visit);
            }
        }
        _ => {}
    }
}

/// With `OPENAPI_CONFORMANCE_LOG`, records which declared properties an object had (to find
/// fields that are always sent but not `required`).
fn observe(log: &std::ffi::OsStr, properties_keyword: &str, present: &[String]) {
    static LOCK: Mutex<()> = Mutex::new(());
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    if let Ok(mut file) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    {
        let line = json!({"observed": properties_keyword, "present": present});
        let _ = writeln!(file, "{line}");
    }
}

/// The failing keyword's place in the document: its absolute keyword location (in the registered
/// document) when known, else the evaluation path below the response's schema.
fn keyword_location(e: &ValidationError<'_>, pointer: &str) -> String {
    if let Some(uri) = e.absolute_keyword_location() {
        if let Some((_, frag)) = uri.as_str().split_once('#') {
            return percent_decode(frag);
        }
    }
    let evaluation = e.evaluation_path().to_string();
    let below = evaluation.strip_prefix("/$ref").unwrap_or(&evaluation);
    format!("{pointer} -> {below}")
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
            Some(b) if bytes[i] == b'%' => {
                out.push(b);
                i += 3;
            }
            _ => {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// For a failed `oneOf`/`anyOf`, why each branch failed (nested, indented).
fn branches(e: &ValidationError<'_>, depth: usize, out: &mut String) {
    let context = match e.kind() {
        ValidationErrorKind::OneOfNotValid { context } | ValidationErrorKind::AnyOf { context } => {
            context
        }
        _ => return,
    };
    if depth > 3 {
        return;
    }
    let indent = "    ".repeat(depth + 1);
    for (i, branch) in context.iter().enumerate() {
        for b in branch.iter().take(8) {
            let _ = write!(
                out,
                "\n{indent}branch {i}: at {:?}, schema #{}: {}",
                b.instance_path().to_string(),
                keyword_location(b, "?"),
                clip(&b.masked().to_string(), 200)
            );
            branches(b, depth + 1, out);
        }
    }
}
