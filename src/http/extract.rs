//! Request extraction at the edge: JSON bodies with field paths in their errors, query parameters,
//! list cursors and `If-Match`.
//!
//! Every JSON body is read strictly ([`strict`]): a key repeated in one object, or a struct
//! written as an array, is a 422 naming the place, whatever the body's type.

use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{HeaderMap, header};
use serde::de::DeserializeOwned;

use super::error::ApiError;
use crate::api::Problem;
use crate::api::strict::parse_body;

/// Items per page when `limit` is absent.
pub const DEFAULT_LIMIT: u32 = 100;
/// Larger `limit`s are clamped to this.
pub const MAX_LIMIT: u32 = 1000;

/// A JSON body: wrong content type → 415, too large → 413, syntax → 400, invalid data (a repeated
/// key and a struct written as an array included) → 422 with the offending field path.
pub struct ApiJson<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        let ApiJsonBytes(value, _) = ApiJsonBytes::from_request(req, state).await?;
        Ok(ApiJson(value))
    }
}

/// [`ApiJson`] with the body's bytes (an idempotency key's fingerprint covers them).
pub struct ApiJsonBytes<T>(pub T, pub Bytes);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for ApiJsonBytes<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        if !is_json(req.headers()) {
            return Err(Problem::new(
                415,
                "unsupported-media-type",
                "Unsupported media type",
                "the body must be JSON with Content-Type: application/json",
            )
            .into());
        }
        let bytes = body_bytes(req, state).await?;
        Ok(ApiJsonBytes(parse_body(&bytes)?, bytes))
    }
}

/// The body's bytes within the body limit: too large → 413 naming the limit, unreadable → 400.
pub async fn body_bytes<S: Send + Sync>(req: Request, state: &S) -> Result<Bytes, Problem> {
    let limit = req.extensions().get::<BodyLimit>().copied();
    Bytes::from_request(req, state).await.map_err(|rejection| {
        let status = rejection.status();
        if status.as_u16() == 413 {
            return too_large(limit);
        }
        Problem::new(
            status.as_u16(),
            "unreadable-body",
            "Unreadable body",
            rejection.body_text(),
        )
    })
}

/// The configured body limit, put in every request's extensions so a 413 can name it.
#[derive(Clone, Copy, Debug)]
pub struct BodyLimit(pub usize);

/// 413, naming the limit when it is known.
pub fn too_large(limit: Option<BodyLimit>) -> Problem {
    let detail = match limit {
        Some(BodyLimit(n)) => format!(
            "the request body is larger than the server's limit of {n} bytes ({:.1} MiB; `serve --body-limit`)",
            n as f64 / (1024.0 * 1024.0)
        ),
        None => "the request body is larger than the server's limit".to_string(),
    };
    Problem::new(413, "too-large", "Payload too large", detail)
}

/// `application/json` or any `application/*+json`, parameters ignored.
fn is_json(headers: &HeaderMap) -> bool {
    let essence = media_type(headers);
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// The `Content-Type` without parameters, lower case (empty when absent).
pub fn media_type(headers: &HeaderMap) -> String {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|ct| ct.split(';').next())
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase()
}

/// Query parameters; unknown names and malformed values are a 422 (a typo such as `?explian=true`
/// should not be ignored silently). A `Vec` field takes a repeated key (`?label=a=1&label=b=2`),
/// which axum's `Query` (serde_urlencoded) cannot; a repeated key of any other field is a 422.
pub struct ApiQuery<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequestParts<S> for ApiQuery<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        serde_html_form::from_str::<T>(parts.uri.query().unwrap_or(""))
            .map(ApiQuery)
            .map_err(|e| {
                Problem::new(
                    422,
                    "invalid-query",
                    "Invalid query parameter",
                    format!("Failed to deserialize query string: {e}"),
                )
                .with_field("query")
                .into()
            })
    }
}

/// `limit`: default 100, a positive integer; larger than 1000 is clamped to 1000 (API.md), however
/// many digits it has.
pub fn limit(raw: Option<&str>) -> Result<u32, Problem> {
    let Some(raw) = raw else {
        return Ok(DEFAULT_LIMIT);
    };
    match raw.parse::<u64>() {
        Ok(n) if n > 0 => Ok(n.min(u64::from(MAX_LIMIT)) as u32),
        // Too many digits for u64 is still a (very) large positive integer: clamp it too.
        Err(_)
            if !raw.is_empty()
                && raw.bytes().all(|b| b.is_ascii_digit())
                && raw.bytes().any(|b| b != b'0') =>
        {
            Ok(MAX_LIMIT)
        }
        _ => Err(Problem::invalid(
            "limit",
            format!("limit must be a positive integer, not {raw:?}"),
        )),
    }
}

/// A boolean query flag: `true`/`false` (or `1`/`0`). An empty value (`?explain=`) is refused, as
/// the documented boolean says, rather than guessed.
pub fn flag(raw: Option<&str>, name: &str) -> Result<bool, Problem> {
    match raw {
        None | Some("false") | Some("0") => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some(other) => Err(Problem::invalid(
            name,
            format!("{name} must be true or false, not {other:?}"),
        )),
    }
}

/// A page of at most `n` items from `items` (read with a limit of `n + 1`), and the cursor of
/// the next page (`kind` and the position of the page's last item) when there is one.
pub fn page<T>(
    mut items: Vec<T>,
    n: u32,
    kind: char,
    position: impl Fn(&T) -> String,
) -> (Vec<T>, Option<String>) {
    if items.len() <= n as usize {
        return (items, None);
    }
    items.truncate(n as usize);
    let next = items
        .last()
        .map(|last| encode_cursor(kind, &position(last)));
    (items, next)
}

/// Cursors are opaque to clients: a kind tag and a position, hex-encoded.
pub fn encode_cursor(kind: char, position: &str) -> String {
    let mut out = String::with_capacity(2 * (position.len() + 2));
    for b in format!("{kind}:{position}").bytes() {
        out.push_str(&format!("{b:02x}"));
    }
    out
}

/// A short fingerprint (16 hex digits of SHA-256) of a list's filters in canonical JSON, which a
/// cursor carries so that only the list that made it reads it.
pub fn filter_fingerprint(canonical: &serde_json::Value) -> String {
    use sha2::{Digest, Sha256};
    let hash = Sha256::digest(canonical.to_string().as_bytes());
    hash[..8].iter().map(|b| format!("{b:02x}")).collect()
}

/// A cursor whose fingerprint names other filters: a 422 on `cursor`.
pub fn foreign_cursor() -> Problem {
    Problem::invalid(
        "cursor",
        "the cursor belongs to a list with another order or other filters: repeat the parameters \
         of the request that returned it",
    )
}

/// The position inside a cursor of `kind`; anything else is a 422 on `cursor`.
pub fn decode_cursor(kind: char, cursor: &str) -> Result<String, Problem> {
    let invalid = || Problem::invalid("cursor", "cursor is not one this list returned as `next`");
    if cursor.len() % 2 != 0 || !cursor.is_ascii() {
        return Err(invalid());
    }
    let bytes = (0..cursor.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&cursor[i..i + 2], 16))
        .collect::<Result<Vec<u8>, _>>()
        .map_err(|_| invalid())?;
    let text = String::from_utf8(bytes).map_err(|_| invalid())?;
    let mut prefix = [0u8; 4];
    text.strip_prefix(kind.encode_utf8(&mut prefix) as &str)
        .and_then(|rest| rest.strip_prefix(':'))
        .map(str::to_string)
        .ok_or_else(invalid)
}

/// The ETag of a session version: the version, quoted (a strong validator).
pub fn etag(version: i64) -> String {
    format!("\"{version}\"")
}

/// Checks that every `If-Match` entry is an entity tag (`"3"`, `W/"3"`) or `*`: a bare `3` is a
/// client bug that would otherwise read as "does not match" (RFC 9110 §8.8.3: ETags are quoted).
pub fn check_if_match(headers: &HeaderMap) -> Result<(), Problem> {
    for value in headers.get_all(header::IF_MATCH) {
        let text = value.to_str().unwrap_or("");
        if let Err(tag) = entity_tags(text) {
            let hint = format!("\"{}\"", tag.trim_matches('"'));
            // 400: the header is malformed (it breaks the documented pattern), which is not a
            // failed precondition; the detail shows the quoted form.
            return Err(Problem::new(
                400,
                "invalid-if-match",
                "Invalid If-Match",
                format!(
                    "If-Match holds entity tags, which are quoted: send If-Match: {hint} (the ETag header exactly as received), not {tag}"
                ),
            )
            .with_field("If-Match"));
        }
    }
    Ok(())
}

/// The entity tags of an `If-Match` list (RFC 9110 §8.8.3: `*`, or `"opaque"` / `W/"opaque"`
/// separated by commas; an opaque tag may itself hold commas), or the first token that is none.
fn entity_tags(text: &str) -> Result<Vec<&str>, &str> {
    let mut tags = Vec::new();
    let mut rest = text;
    loop {
        rest = rest.trim_start_matches([' ', '\t', ',']);
        if rest.is_empty() {
            return if tags.is_empty() {
                Err(text.trim())
            } else {
                Ok(tags)
            };
        }
        if let Some(after) = rest.strip_prefix('*') {
            tags.push("*");
            rest = after;
            continue;
        }
        let body = rest.strip_prefix("W/").unwrap_or(rest);
        let closed = body
            .strip_prefix('"')
            .and_then(|inner| inner.find('"'))
            .map(|end| rest.len() - body.len() + end + 2);
        match closed {
            Some(len) => {
                tags.push(&rest[..len]);
                rest = &rest[len..];
                // A tag ends at a separator or the end.
                if !(rest.is_empty() || rest.starts_with([' ', '\t', ','])) {
                    return Err(rest.split(',').next().unwrap_or(rest).trim());
                }
            }
            None => return Err(rest.split(',').next().unwrap_or(rest).trim()),
        }
    }
}

/// Whether `If-Match` (absent = unconditional) allows changing a resource at `version`. Strong
/// comparison (RFC 9110 §13.1.1): weak tags never match; `*` matches any existing version.
pub fn if_match_allows(headers: &HeaderMap, version: i64) -> bool {
    let values: Vec<&str> = headers
        .get_all(header::IF_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect();
    if values.is_empty() {
        return true;
    }
    let current = etag(version);
    values
        .iter()
        .filter_map(|v| entity_tags(v).ok())
        .flatten()
        .any(|tag| tag == "*" || tag == current)
}

/// Whether `If-None-Match` names the current version, so a cached copy is still fresh (304). Weak
/// comparison (RFC 9110 §13.1.2): `W/"3"` matches `"3"`.
pub fn not_modified(headers: &HeaderMap, version: i64) -> bool {
    let current = etag(version);
    headers
        .get_all(header::IF_NONE_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(|t| t.trim())
        .any(|t| t == "*" || t.trim_start_matches("W/") == current)
}

/// A session version given by a client (an event-log bound, `Last-Event-ID`): a non-negative
/// integer; otherwise 422 naming `name`.
pub fn version_bound(raw: Option<&str>, name: &str) -> Result<Option<i64>, Problem> {
    raw.map(|r| {
        r.parse::<i64>().ok().filter(|v| *v >= 0).ok_or_else(|| {
            Problem::invalid(
                name,
                format!("{name} must be a non-negative integer, not {r:?}"),
            )
        })
    })
    .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    #[test]
    fn flags_are_true_false_1_or_0_and_nothing_else() {
        assert_eq!(flag(None, "explain"), Ok(false));
        for (raw, want) in [("true", true), ("1", true), ("false", false), ("0", false)] {
            assert_eq!(flag(Some(raw), "explain"), Ok(want), "{raw}");
        }
        for raw in ["", "yes", "TRUE", " true"] {
            let p = flag(Some(raw), "explain").expect_err(raw);
            assert_eq!(p.field.as_deref(), Some("explain"), "{raw}");
        }
    }

    #[test]
    fn if_match_lists_are_read_as_entity_tags_with_commas_inside_quotes() {
        assert_eq!(entity_tags(r#""3""#), Ok(vec![r#""3""#]));
        assert_eq!(
            entity_tags(" W/\"a,b\" ,\t\"3\", * "),
            Ok(vec![r#"W/"a,b""#, r#""3""#, "*"])
        );
        assert_eq!(entity_tags("3"), Err("3"));
        assert_eq!(entity_tags(r#""3"x"#), Err("x"));
        assert_eq!(entity_tags(r#""unclosed"#), Err(r#""unclosed"#));
        assert_eq!(entity_tags(""), Err(""));
        let mut h = HeaderMap::new();
        h.insert(
            header::IF_MATCH,
            HeaderValue::from_static(r#"W/"3", "x,y", "3""#),
        );
        assert!(check_if_match(&h).is_ok());
        assert!(if_match_allows(&h, 3));
        assert!(!if_match_allows(&h, 4));
    }

    #[test]
    fn cursors_round_trip_and_reject_foreign_ones() {
        let c = encode_cursor('s', "1700000000000.0193-abc");
        assert_eq!(decode_cursor('s', &c).unwrap(), "1700000000000.0193-abc");
        assert!(decode_cursor('e', &c).is_err());
        assert!(decode_cursor('s', "zz").is_err());
        assert!(decode_cursor('s', "abc").is_err());
    }

    #[test]
    fn limits_default_clamp_and_reject() {
        assert_eq!(limit(None).unwrap(), 100);
        assert_eq!(limit(Some("5000")).unwrap(), 1000);
        assert_eq!(limit(Some("7")).unwrap(), 7);
        assert_eq!(
            limit(Some("0")).unwrap_err().field.as_deref(),
            Some("limit")
        );
        assert!(limit(Some("-1")).is_err());
        assert_eq!(limit(Some("9223372036854775808")).unwrap(), 1000);
        assert_eq!(limit(Some("99999999999999999999999")).unwrap(), 1000);
        assert!(limit(Some("000")).is_err());
        assert!(limit(Some("1e3")).is_err());
    }

    #[test]
    fn if_match_uses_strong_comparison() {
        let mut h = HeaderMap::new();
        assert!(if_match_allows(&h, 3));
        h.insert(header::IF_MATCH, HeaderValue::from_static("\"2\", \"3\""));
        assert!(if_match_allows(&h, 3));
        assert!(!if_match_allows(&h, 4));
        h.insert(header::IF_MATCH, HeaderValue::from_static("W/\"3\""));
        assert!(!if_match_allows(&h, 3));
        h.insert(header::IF_MATCH, HeaderValue::from_static("*"));
        assert!(if_match_allows(&h, 9));
    }

    #[test]
    fn if_none_match_uses_weak_comparison() {
        let mut h = HeaderMap::new();
        assert!(!not_modified(&h, 3));
        h.insert(header::IF_NONE_MATCH, HeaderValue::from_static("W/\"3\""));
        assert!(not_modified(&h, 3));
        assert!(!not_modified(&h, 4));
    }
}
