//! Limits on the request head, answered with problem documents: a request target longer than
//! [`MAX_URI_BYTES`] is a 414, a header section larger than [`MAX_HEADER_BYTES`] or with more than
//! [`MAX_HEADER_FIELDS`] fields a 431. hyper's read buffer (`http::conn`) is larger than these
//! limits, so such requests reach this layer instead of getting hyper's empty-bodied answers.

use axum::extract::Request;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::error::ApiError;
use crate::api::Problem;

/// Longest request target (path and query, as sent), in bytes.
pub const MAX_URI_BYTES: usize = 8 * 1024;
/// Largest header section: every field's name and value plus 4 bytes (`": "`, CRLF) each.
pub const MAX_HEADER_BYTES: usize = 16 * 1024;
/// Most header fields in one request.
pub const MAX_HEADER_FIELDS: usize = 100;

/// The middleware: refuses a request whose head exceeds a limit before anything handles it.
pub async fn check(req: Request, next: Next) -> Response {
    match refusal(&req) {
        Some(problem) => ApiError::from(problem).into_response(),
        None => next.run(req).await,
    }
}

fn refusal(req: &Request) -> Option<Problem> {
    let uri = req.uri();
    let target = uri.path_and_query().map_or(0, |p| p.as_str().len())
        + uri.authority().map_or(0, |a| a.as_str().len());
    if target > MAX_URI_BYTES {
        return Some(
            Problem::new(
                414,
                "uri-too-long",
                "URI too long",
                format!(
                    "the request target has {target} bytes; at most {MAX_URI_BYTES} are accepted \
                     (send large inputs in a request body)"
                ),
            )
            .with_limit("max_uri_bytes", MAX_URI_BYTES as u64),
        );
    }
    let headers = req.headers();
    if headers.len() > MAX_HEADER_FIELDS {
        return Some(
            Problem::new(
                431,
                "headers-too-large",
                "Request header fields too large",
                format!(
                    "the request has {} header fields; at most {MAX_HEADER_FIELDS} are accepted",
                    headers.len()
                ),
            )
            .with_limit("max_header_fields", MAX_HEADER_FIELDS as u64),
        );
    }
    let size: usize = headers
        .iter()
        .map(|(name, value)| name.as_str().len() + value.len() + 4)
        .sum();
    if size > MAX_HEADER_BYTES {
        return Some(
            Problem::new(
                431,
                "headers-too-large",
                "Request header fields too large",
                format!(
                    "the header section has {size} bytes; at most {MAX_HEADER_BYTES} are accepted"
                ),
            )
            .with_limit("max_header_bytes", MAX_HEADER_BYTES as u64),
        );
    }
    None
}
