//! Request ids: every request gets one (the client's `X-Request-Id` when it is a plausible id,
//! else a new UUID v7), a tracing span carrying it for everything the request causes (handlers,
//! the blocking pool, the commit task), the `X-Request-Id` response header, and the `instance` of
//! any problem document it is answered with.

use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderName, HeaderValue, header};
use axum::middleware::Next;
use axum::response::Response;

use super::error::PROBLEM_JSON;
use crate::api::Problem;

pub const X_REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Longest request id taken from a client.
const MAX_LEN: usize = 128;

/// The request's id, in the request's extensions.
#[derive(Clone, Debug)]
pub struct RequestId(pub String);

/// A client id is kept when it is 1-128 URI-unreserved characters, so it is safe in logs, headers
/// and as a URI reference (`instance`).
fn accept(value: &HeaderValue) -> Option<String> {
    let s = value.to_str().ok()?;
    let ok = !s.is_empty()
        && s.len() <= MAX_LEN
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~'));
    ok.then(|| s.to_string())
}

/// The outermost layer: assigns the id before the trace layer opens the request's span.
pub async fn assign(mut req: Request, next: Next) -> Response {
    let id = req
        .headers()
        .get(&X_REQUEST_ID)
        .and_then(accept)
        .unwrap_or_else(|| uuid::Uuid::now_v7().to_string());
    req.extensions_mut().insert(RequestId(id.clone()));
    let mut res = next.run(req).await;
    if is_problem(&res) {
        res = with_instance(res, &id).await;
    }
    if let Ok(v) = HeaderValue::from_str(&id) {
        res.headers_mut().insert(X_REQUEST_ID, v);
    }
    res
}

/// The span every request runs in (the trace layer's `make_span_with`).
pub fn span(req: &Request) -> tracing::Span {
    let id = req
        .extensions()
        .get::<RequestId>()
        .map(|r| r.0.as_str())
        .unwrap_or("");
    tracing::info_span!("request", id, method = %req.method(), uri = %req.uri())
}

fn is_problem(res: &Response) -> bool {
    res.headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(PROBLEM_JSON.as_bytes()))
}

/// Problem documents are small; a body that is not one is passed on unchanged.
async fn with_instance(res: Response, id: &str) -> Response {
    let (mut parts, body) = res.into_parts();
    let Ok(bytes) = axum::body::to_bytes(body, 1 << 20).await else {
        return Response::from_parts(parts, Body::empty());
    };
    let Ok(mut problem) = serde_json::from_slice::<Problem>(&bytes) else {
        return Response::from_parts(parts, Body::from(bytes));
    };
    problem.instance = Some(id.to_string());
    let body = serde_json::to_vec(&problem).unwrap_or_else(|_| bytes.to_vec());
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(body))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plausible_client_ids_are_kept() {
        let ok = |s: &str| accept(&HeaderValue::from_str(s).unwrap());
        assert_eq!(ok("robot-7.req_12~a").as_deref(), Some("robot-7.req_12~a"));
        assert_eq!(ok(""), None);
        assert_eq!(ok("a b"), None);
        assert_eq!(ok("x\"y"), None);
        assert_eq!(ok(&"a".repeat(129)), None);
        assert!(ok(&"a".repeat(128)).is_some());
    }
}
