//! The OpenAPI document's global parts, applied in one pass over every operation the routes
//! describe (issue 23), so the handlers' annotations stay about their own resource:
//!
//! - how to authenticate: an HTTP bearer `securityScheme`, and `security` on every operation the
//!   key check guards (`auth::required_role` decides, so the document cannot drift from what the
//!   server enforces); the open ones (probes, this document) carry none;
//! - header parameters with plain types: an optional header is absent, never `null`, and
//!   validators (openapi-core) refuse a request whose header schema is `["string", "null"]`;
//! - every problem `type` listed in the `Problem` schema, and each problem response with an
//!   example of its own status (a 401 shows `unauthorized`, not the `line`/`column`/`limit` that
//!   Swagger UI otherwise composes from the schema's property examples);
//! - the live streams documented as streams: what a frame looks like, a `curl -N` example, and
//!   `x-stream`, since Swagger UI's Try-it-out waits for a response end that never comes.

use axum::http::Method;
use serde_json::{Value, json};
use utoipa::Modify;
use utoipa::openapi::extensions::ExtensionsBuilder;
use utoipa::openapi::path::{Operation, ParameterIn};
use utoipa::openapi::schema::{Schema, SchemaType, Type};
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme};
use utoipa::openapi::{OpenApi, RefOr};

use super::auth;

/// The name of the bearer scheme in `components.securitySchemes`.
pub const BEARER: &str = "bearer";

const PROBLEM_JSON: &str = "application/problem+json";
const EVENT_STREAM: &str = "text/event-stream";

/// The kinds of problem the `Problem` schema's description must list, with their status and
/// meaning; added when the description (kept beside the type in `api::problem`) misses one.
const MORE_KINDS: [(&str, &str); 4] = [
    (
        "not-acceptable",
        "406, `Accept` names no type the endpoint answers",
    ),
    (
        "too-many-streams",
        "503, at `--max-streams` live streams; `Retry-After`",
    ),
    ("busy", "503, the heavy-work queue is full; `Retry-After`"),
    (
        "shutting-down",
        "503, the server is stopping; retry on another replica or once it is back",
    ),
];

/// The global parts of the document (see the module's comment).
pub struct Contract;

impl Modify for Contract {
    fn modify(&self, doc: &mut OpenApi) {
        let components = doc.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            BEARER,
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key of the server's `--api-keys` file, sent as \
                         `Authorization: Bearer <key>`. Only needed when the server runs with \
                         keys; roles nest: robot < clinician < admin.",
                    ))
                    .build(),
            ),
        );
        if let Some(RefOr::T(Schema::Object(problem))) = components.schemas.get_mut("Problem") {
            let description = problem.description.get_or_insert_with(String::new);
            for (kind, meaning) in MORE_KINDS {
                if !description.contains(&format!("`{kind}`")) {
                    description.push_str(&format!(" `{kind}` ({meaning})."));
                }
            }
        }
        for (path, item) in doc.paths.paths.iter_mut() {
            let ops = [
                (Method::GET, &mut item.get),
                (Method::PUT, &mut item.put),
                (Method::POST, &mut item.post),
                (Method::DELETE, &mut item.delete),
                (Method::PATCH, &mut item.patch),
            ];
            for (method, op) in ops {
                let Some(op) = op.as_mut() else { continue };
                secure(op, &method, path);
                plain_headers(op);
                problem_examples(op);
                stream(op, path);
            }
        }
    }
}

/// `security` (and the role in words) on an operation the key check guards.
fn secure(op: &mut Operation, method: &Method, path: &str) {
    let Some(role) = auth::required_role(method, path) else {
        return;
    };
    // The bearer key, or nothing: a server runs without keys unless started with `--api-keys`
    // (an empty requirement is OpenAPI's "optional"), so a client of an open server needs none.
    op.security = Some(vec![
        SecurityRequirement::new(BEARER, Vec::<String>::new()),
        SecurityRequirement::default(),
    ]);
    let note = format!(
        "With API keys on, needs a key of role `{}` or above.",
        role.name()
    );
    op.description = Some(match op.description.take() {
        Some(d) if !d.is_empty() => format!("{d}\n\n{note}"),
        _ => note,
    });
}

/// An optional header's schema without `null`: a header is absent or a value.
fn plain_headers(op: &mut Operation) {
    for p in op.parameters.iter_mut().flatten() {
        let RefOr::T(p) = p else { continue };
        if p.parameter_in != ParameterIn::Header {
            continue;
        }
        if let Some(RefOr::T(Schema::Object(o))) = p.schema.as_mut()
            && let SchemaType::Array(types) = &o.schema_type
        {
            let mut kept: Vec<Type> = types
                .iter()
                .filter(|t| **t != Type::Null)
                .cloned()
                .collect();
            if kept.len() == 1
                && let Some(one) = kept.pop()
            {
                o.schema_type = SchemaType::Type(one);
            }
        }
    }
}

/// A problem document of each problem response's own status (the first kind its description
/// names, else the status's usual one).
fn problem_examples(op: &mut Operation) {
    for (status, response) in op.responses.responses.iter_mut() {
        let RefOr::T(response) = response else {
            continue;
        };
        let description = response.description.clone();
        if let Some(RefOr::T(content)) = response.content.get_mut(PROBLEM_JSON)
            && content.example.is_none()
            && content.examples.is_empty()
            && let Ok(code) = status.parse::<u16>()
        {
            content.example = Some(problem_example(code, &description));
        }
    }
}

/// Problem kinds whose example carries the member that names what went wrong.
fn problem_example(status: u16, description: &str) -> Value {
    let named = description
        .split('`')
        .skip(1)
        .step_by(2)
        .find_map(|word| KINDS.iter().find(|k| k.0 == word && k.1 == status));
    let (kind, _, title, detail) = named
        .or_else(|| KINDS.iter().find(|k| k.1 == status))
        .copied()
        .unwrap_or(("http-error", status, "Error", "the request failed"));
    let mut p = json!({
        "type": format!("{}{kind}", crate::api::problem::TYPE_BASE),
        "title": title,
        "status": status,
        "detail": detail,
        "instance": "0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b",
    });
    match kind {
        "invalid-value" => p["field"] = json!("base_scores.CG4"),
        "unknown-argument" => p["argument"] = json!("CG9"),
        "too-large" => p["limit"] = json!({"name": "body_limit", "value": 2_097_152}),
        "limit-exceeded" => {
            p["limit"] = json!({"name": "max_framework_arguments", "value": 10_000})
        }
        "uri-too-long" => p["limit"] = json!({"name": "max_uri_bytes", "value": 8192}),
        "headers-too-large" => p["limit"] = json!({"name": "max_header_bytes", "value": 16384}),
        "malformed-bag" => {
            p["line"] = json!(3);
            p["column"] = json!(5);
        }
        _ => {}
    }
    p
}

/// (kind, status, title, detail) of the examples; the first of a status is its usual one.
const KINDS: &[(&str, u16, &str, &str)] = &[
    (
        "malformed-json",
        400,
        "Malformed JSON",
        "expected `,` or `}` at line 1 column 42",
    ),
    (
        "invalid-if-match",
        400,
        "Invalid If-Match",
        "If-Match must be a quoted entity tag such as \"3\"",
    ),
    (
        "invalid-idempotency-key",
        400,
        "Invalid Idempotency-Key",
        "Idempotency-Key must be 1 to 255 visible ASCII characters",
    ),
    (
        "malformed-bag",
        400,
        "Malformed bag",
        "expected `arg(id, score).`, `att(a, b).` or `sup(a, b).`",
    ),
    (
        "unauthorized",
        401,
        "Unauthorized",
        "this server requires an API key: send `Authorization: Bearer <key>`",
    ),
    (
        "forbidden",
        403,
        "Forbidden",
        "the key robot-1 has role robot; this needs clinician",
    ),
    (
        "not-found",
        404,
        "Not found",
        "no session with id \"0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b\"",
    ),
    (
        "method-not-allowed",
        405,
        "Method not allowed",
        "PUT is not allowed here; see Allow",
    ),
    (
        "not-acceptable",
        406,
        "Not acceptable",
        "Accept: text/csv names no type this endpoint answers",
    ),
    (
        "contended",
        409,
        "Contended",
        "the session kept changing; retry",
    ),
    (
        "framework-exists",
        409,
        "Framework exists",
        "a framework with id \"ward-3\" exists",
    ),
    (
        "stale-version",
        412,
        "Stale version",
        "If-Match names version 3; the session is at version 4",
    ),
    (
        "too-large",
        413,
        "Payload too large",
        "the body is larger than 2097152 bytes",
    ),
    (
        "uri-too-long",
        414,
        "URI too long",
        "the request target is longer than 8192 bytes",
    ),
    (
        "unsupported-media-type",
        415,
        "Unsupported media type",
        "send the body as application/json",
    ),
    (
        "invalid-value",
        422,
        "Invalid value",
        "base score 1.5 is not in [0, 1]",
    ),
    (
        "unknown-argument",
        422,
        "Unknown argument",
        "no argument with id \"CG9\"",
    ),
    (
        "headers-too-large",
        431,
        "Headers too large",
        "the header section is larger than 16384 bytes",
    ),
    (
        "internal",
        500,
        "Internal error",
        "the server failed; see its log under this instance",
    ),
    (
        "timeout",
        503,
        "Timeout",
        "the request did not complete within 30 s",
    ),
    (
        "busy",
        503,
        "Service unavailable",
        "the server is busy with 64 heavy computations; retry after 1 s",
    ),
    (
        "storage-full",
        507,
        "Storage full",
        "the server's disk is full; nothing was written",
    ),
];

/// A live stream's operation: a frame's shape, a `curl -N` example and `x-stream`.
fn stream(op: &mut Operation, path: &str) {
    let Some(RefOr::T(ok)) = op.responses.responses.get_mut("200") else {
        return;
    };
    let Some(RefOr::T(content)) = ok.content.get_mut(EVENT_STREAM) else {
        return;
    };
    let (id, frame) = match path {
        "/v1/stream" => (
            "42",
            r#"{"seq":42,"session_id":"0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b","framework":"frailty-repeat","version":2,"kind":"changed",...}"#,
        ),
        _ => (
            "2",
            r#"{"session_id":"0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b","version":2,"kind":"changed",...}"#,
        ),
    };
    content.example = Some(json!(format!(
        ": heartbeat\n\nid: {id}\nevent: change\ndata: {frame}\n\n"
    )));
    let url = path
        .replace("{id}", "0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b")
        .replace("/v1/stream", "/v1/stream?label=room%3D3B");
    let note = format!(
        "**A stream** (Server-Sent Events, `text/event-stream`): the response stays open and \
         sends events as they happen, so Swagger UI's *Try it out* shows nothing until the stream \
         ends (it waits for the end of the response). Follow it with\n\n\
         ```\ncurl -N -H 'Accept: text/event-stream' -H \"Authorization: Bearer $KEY\" \
         http://localhost:8080{url}\n```\n\n\
         (`-N`: print each event as it arrives; leave out `Authorization` on a server without \
         keys), or with `EventSource`, or the Python client's `mupqbaf_follow`."
    );
    op.description = Some(match op.description.take() {
        Some(d) if !d.is_empty() => format!("{note}\n\n{d}"),
        _ => note,
    });
    let ext = ExtensionsBuilder::new()
        .add(
            "x-stream",
            json!({"media_type": EVENT_STREAM, "resume_header": "Last-Event-ID"}),
        )
        .build();
    match op.extensions.as_mut() {
        Some(e) => e.merge(ext),
        None => op.extensions = Some(ext),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_401_example_is_unauthorized_and_names_no_line_or_limit() {
        let p = problem_example(401, "With API keys on: no key");
        assert_eq!(p["type"], "https://mupqbaf.org/problems/unauthorized");
        assert_eq!(p["status"], 401);
        for member in ["line", "column", "limit", "field"] {
            assert!(p.get(member).is_none(), "{member} in {p}");
        }
    }

    #[test]
    fn the_kind_a_description_names_first_is_its_example() {
        let p = problem_example(
            503,
            "the heavy-work queue is full (`busy`, with `Retry-After`)",
        );
        assert_eq!(p["type"], "https://mupqbaf.org/problems/busy");
        // A kind of another status named in passing is not taken.
        let p = problem_example(400, "like `not-found`, but `malformed-bag`");
        assert_eq!(p["type"], "https://mupqbaf.org/problems/malformed-bag");
        assert_eq!(p["line"], 3);
    }
}
