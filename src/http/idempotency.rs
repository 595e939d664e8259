//! `Idempotency-Key` (IETF httpapi draft "The Idempotency-Key HTTP Header Field") on the writes
//! that create or change sessions and create frameworks: a retry with the same key and the same request answers the
//! first outcome again (with `Idempotent-Replayed: true`) and writes nothing; the same key with
//! another request is a 422, and while the first request is still in flight a 409. Only successful
//! (2xx) outcomes are remembered, in the transaction of the change they answer, for
//! `--idempotency-ttl` (default 24 h): a refusal (412, 422, 404 ...) is not, so a retry after
//! fixing the cause is applied.

use axum::Extension;
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::auth::Principal;
use super::error::ApiError;
use crate::api::Problem;
use crate::app::sessions::Claim;
use crate::app::store::{IdempotencyKey, Remembered, SessionAt, StoredResponse};
use crate::app::{Begin, Committing, Entry, Idempotent, Service, Write};

/// The request header.
pub const IDEMPOTENCY_KEY: HeaderName = HeaderName::from_static("idempotency-key");
/// Set (`true`) on a response that repeats the remembered outcome of an earlier request.
pub const IDEMPOTENT_REPLAYED: HeaderName = HeaderName::from_static("idempotent-replayed");

/// Longest key, in characters.
pub const MAX_KEY_LEN: usize = 255;

/// The request headers that make two requests with one body different requests.
const FINGERPRINTED: [HeaderName; 1] = [header::IF_MATCH];

/// A request's key with the fingerprint a retry must match.
pub struct Keyed {
    pub key: IdempotencyKey,
    pub fingerprint: String,
}

/// The `Idempotency-Key` of a request, if it has one: an sf-string (`"abc"`), or leniently a
/// bare token, of 1-255 visible ASCII characters; anything else is a 400 naming the header.
/// `scope` is the session a change set applies to, or the collection a create adds to; the key
/// is the caller's own (`principal`, when API keys are on).
pub fn keyed(
    headers: &HeaderMap,
    scope: &str,
    principal: Option<&Principal>,
    route: &str,
    body: &[u8],
) -> Result<Option<Keyed>, Problem> {
    let mut values = headers.get_all(&IDEMPOTENCY_KEY).iter();
    let Some(value) = values.next() else {
        return Ok(None);
    };
    if values.next().is_some() {
        return Err(invalid("send one Idempotency-Key header, not several"));
    }
    let key = parse_key(value.as_bytes())?;
    let mut h = Sha256::new();
    for part in [route.as_bytes(), scope.as_bytes()] {
        h.update((part.len() as u64).to_be_bytes());
        h.update(part);
    }
    for name in &FINGERPRINTED {
        let joined: Vec<&[u8]> = headers.get_all(name).iter().map(|v| v.as_bytes()).collect();
        let joined = joined.join(&b","[..]);
        h.update((joined.len() as u64).to_be_bytes());
        h.update(&joined);
    }
    h.update(body);
    let fingerprint = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Ok(Some(Keyed {
        key: IdempotencyKey {
            scope: scope.to_string(),
            principal: principal.map(|p| p.name.clone()).unwrap_or_default(),
            key,
        },
        fingerprint,
    }))
}

fn invalid(detail: &str) -> Problem {
    Problem::new(
        400,
        "invalid-idempotency-key",
        "Invalid Idempotency-Key",
        format!(
            "{detail}: Idempotency-Key is a quoted string (Structured Field sf-string) of 1-{MAX_KEY_LEN} \
             visible ASCII characters, e.g. Idempotency-Key: \"8e03978e-40d5-43e8-bc93-6894a57f9324\""
        ),
    )
    .with_field("Idempotency-Key")
}

fn trim_ows(mut s: &[u8]) -> &[u8] {
    while let [b' ' | b'\t', rest @ ..] = s {
        s = rest;
    }
    while let [rest @ .., b' ' | b'\t'] = s {
        s = rest;
    }
    s
}

fn parse_key(raw: &[u8]) -> Result<String, Problem> {
    // Optional whitespace around a field value is spaces and tabs (RFC 9110 OWS).
    let raw = trim_ows(raw);
    let key = if let Some(inner) = raw.strip_prefix(b"\"") {
        let Some(inner) = inner.strip_suffix(b"\"") else {
            return Err(invalid("the quoted string is not closed"));
        };
        let mut key = String::with_capacity(inner.len());
        let mut chars = inner.iter();
        while let Some(&c) = chars.next() {
            match c {
                b'\\' => match chars.next() {
                    Some(&e @ (b'"' | b'\\')) => key.push(char::from(e)),
                    _ => return Err(invalid("only \\\" and \\\\ may be escaped")),
                },
                b'"' => return Err(invalid("a quote inside the key must be escaped")),
                0x20..=0x7e => key.push(char::from(c)),
                _ => return Err(invalid("the key has a character that is not visible ASCII")),
            }
        }
        key
    } else {
        if !raw.iter().all(|c| (0x21..=0x7e).contains(c) && *c != b'"') {
            return Err(invalid("the key has a character that is not visible ASCII"));
        }
        String::from_utf8_lossy(raw).into_owned()
    };
    if key.is_empty() || key.len() > MAX_KEY_LEN {
        return Err(invalid(&format!("the key has {} characters", key.len())));
    }
    Ok(key)
}

/// The headers a retry must see again, as they are remembered (with the JSON content type).
fn kept(headers: &HeaderMap) -> Vec<(String, String)> {
    let mut kept: Vec<(String, String)> = headers
        .iter()
        .filter_map(|(n, v)| Some((n.as_str().to_string(), v.to_str().ok()?.to_string())))
        .collect();
    kept.push((
        header::CONTENT_TYPE.as_str().to_string(),
        "application/json".to_string(),
    ));
    kept
}

/// A successful response as it is remembered: status, the headers a retry must see again, body.
pub fn stored(status: StatusCode, headers: &HeaderMap, body: &impl Serialize) -> StoredResponse {
    StoredResponse {
        status: status.as_u16(),
        headers: kept(headers),
        // Views of plain strings, numbers and maps always serialise.
        body: serde_json::to_vec(body).unwrap_or_default(),
        body_from: None,
    }
}

/// A successful response about a session, remembered without its body and headers: its status
/// and the version it is about, from which [`replay_session`] rebuilds both (a session's view
/// grows with the session; the record then stays the size of the request).
pub fn stored_from_log(status: StatusCode, at: &Entry) -> StoredResponse {
    StoredResponse {
        status: status.as_u16(),
        headers: Vec::new(),
        body: Vec::new(),
        body_from: Some(SessionAt {
            session: at.meta.id.clone(),
            version: at.meta.version,
        }),
    }
}

/// The remembered response about a session, marked as a replay: rebuilt from the log through
/// `answer` (what the first answer was made of: status, headers and view of the session at that
/// version, so the bytes are the same) when it was not stored, or as stored by an earlier
/// release.
pub async fn replay_session(
    app: &Service,
    mut record: Remembered,
    answer: impl Fn(&Entry) -> StoredResponse,
) -> Result<Response, ApiError> {
    if let Some(at) = record.response.body_from.take() {
        let entry = app.entry_at(&at.session, at.version).await?;
        record.response = answer(&entry);
    }
    Ok(replay(record))
}

/// The remembered response, marked as a replay.
pub fn replay(record: Remembered) -> Response {
    let r = record.response;
    let status = StatusCode::from_u16(r.status).unwrap_or(StatusCode::OK);
    let mut res = (status, r.body).into_response();
    let headers = res.headers_mut();
    for (name, value) in &r.headers {
        if let (Ok(n), Ok(v)) = (
            HeaderName::from_bytes(name.as_bytes()),
            HeaderValue::from_str(value),
        ) {
            headers.insert(n, v);
        }
    }
    headers.insert(IDEMPOTENT_REPLAYED, HeaderValue::from_static("true"));
    res
}

/// The `Idempotency-Key` parameter of the writes that take one.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Header)]
pub struct IdempotencyKeyHeader {
    /// Makes the request safe to retry (IETF httpapi draft): a repeat with this key and the same
    /// request answers the first successful outcome again, with `Idempotent-Replayed: true`, and
    /// writes nothing; another request with the key is a 422, and one while the first is still in
    /// flight a 409. A quoted string of 1-255 visible ASCII characters (a bare token is accepted
    /// too); keys are the caller's own (per API key) and kept for `--idempotency-ttl` (24 h).
    #[param(
        rename = "Idempotency-Key",
        nullable = false,
        pattern = r#"^[ \t]*("([\x20-\x21\x23-\x5b\x5d-\x7e]|\\["\\]){1,255}"|[\x21\x23-\x7e]{1,255})[ \t]*$"#
    )]
    #[serde(rename = "Idempotency-Key")]
    pub idempotency_key: Option<String>,
}

/// How a keyed request starts: the replay of its first outcome, or the claim on its key.
pub async fn start<'a>(
    app: &'a Service,
    keyed: &Option<Keyed>,
) -> Result<Result<Option<Claim<'a>>, Response>, ApiError> {
    Ok(match begin(app, keyed).await? {
        Ok(claim) => Ok(claim),
        Err(record) => Err(replay(record)),
    })
}

/// [`start`] for a write answering about a session: a replay rebuilds its answer through
/// `answer` ([`replay_session`]).
pub async fn start_session<'a>(
    app: &'a Service,
    keyed: &Option<Keyed>,
    answer: impl Fn(&Entry) -> StoredResponse,
) -> Result<Result<Option<Claim<'a>>, Response>, ApiError> {
    Ok(match begin(app, keyed).await? {
        Ok(claim) => Ok(claim),
        Err(record) => Err(replay_session(app, record, answer).await?),
    })
}

/// The claim on a request's key, or the record it replays.
async fn begin<'a>(
    app: &'a Service,
    keyed: &Option<Keyed>,
) -> Result<Result<Option<Claim<'a>>, Remembered>, ApiError> {
    let Some(k) = keyed else { return Ok(Ok(None)) };
    Ok(
        match app.idempotency().begin(&k.key, &k.fingerprint).await? {
            Begin::Replay(record) => Err(record),
            Begin::Claimed(claim) => Ok(Some(claim)),
        },
    )
}

/// The write options of a request.
pub fn write<'a, T>(
    keyed: Option<Keyed>,
    respond: &'a (dyn Fn(&T) -> StoredResponse + Send + Sync),
    committing: Option<Extension<Committing>>,
) -> Write<'a, T> {
    Write {
        idempotent: keyed.map(|k| Idempotent {
            key: k.key,
            fingerprint: k.fingerprint,
            respond,
        }),
        committing: committing.map(|Extension(c)| c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(raw: &str) -> Result<String, u16> {
        parse_key(raw.as_bytes()).map_err(|p| p.status)
    }

    #[test]
    fn keys_are_sf_strings_or_bare_tokens_of_visible_ascii() {
        assert_eq!(key(r#""abc-1""#).as_deref(), Ok("abc-1"));
        assert_eq!(key(r#" "a b\"c\\" "#).as_deref(), Ok(r#"a b"c\"#));
        assert_eq!(key("abc:1/2").as_deref(), Ok("abc:1/2"));
        assert_eq!(key(r#""""#), Err(400));
        assert_eq!(key(r#""abc"#), Err(400));
        assert_eq!(key(r#""a\n""#), Err(400));
        assert_eq!(key("a b"), Err(400));
        assert_eq!(key(&"x".repeat(255)).map(|k| k.len()), Ok(255));
        assert_eq!(key(&"x".repeat(256)), Err(400));
    }

    #[test]
    fn the_fingerprint_covers_route_scope_if_match_and_body() {
        let mut h = HeaderMap::new();
        h.insert(IDEMPOTENCY_KEY, HeaderValue::from_static("\"k\""));
        let fp = |h: &HeaderMap, scope: &str, body: &[u8]| {
            keyed(h, scope, None, "PATCH /v1/sessions/{id}", body)
                .unwrap()
                .unwrap()
                .fingerprint
        };
        let a = fp(&h, "s1", b"{}");
        assert_eq!(a, fp(&h, "s1", b"{}"));
        assert_ne!(a, fp(&h, "s2", b"{}"));
        assert_ne!(a, fp(&h, "s1", b"{ }"));
        let mut conditional = h.clone();
        conditional.insert(header::IF_MATCH, HeaderValue::from_static("\"3\""));
        assert_ne!(a, fp(&conditional, "s1", b"{}"));
    }
}
