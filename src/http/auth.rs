//! API keys with roles (`--api-keys PATH`). The file is a JSON array of
//! `{"name": "robot-7", "role": "robot", "key_sha256": "<hex SHA-256 of the key>"}`; keys are
//! never stored or logged in clear, and a presented key is hashed and compared with every entry in
//! constant time. Clients send `Authorization: Bearer <key>`.
//!
//! Roles: `robot` may create and change sessions, read sessions and decisions, evaluate and run
//! analyses (past decisions included); `clinician` may do the same and read event logs and lists;
//! `admin` may do everything, including creating frameworks, deleting sessions, reading the erasure
//! log and `/metrics`. `HEAD` needs what `GET` needs. `/healthz`, `/readyz`,
//! the documentation (`/docs`, `/openapi.json`: no data), the viewer's pages (`/ui/`: static, they
//! read data through the API with the key the user enters) and CORS preflights stay open.
//!
//! A key ends when a reload (SIGHUP) removes it or gives its digest another name or role: its
//! requests in flight are answered 401 at once (their computations stop with their futures), and
//! its open streams send a last event `revoked` and end. A keys file with no keys is refused at
//! start and on reload unless `--allow-no-keys` says it is meant: it would lock every client out.
//! Requests with unknown keys are counted in `/metrics`; their warning is rate-limited, so a
//! client cannot flood the log.

use std::future::Future;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::extract::{MatchedPath, Request, State};
use axum::http::{HeaderValue, Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use tokio::sync::watch;

use super::conn::RateLimited;
use super::error::problem_response;
use super::metrics::Metrics;
use crate::api::Problem;

/// What a key may do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Robot,
    Clinician,
    Admin,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Robot => "robot",
            Role::Clinician => "clinician",
            Role::Admin => "admin",
        }
    }
}

/// Who made the request: the key's name and role (in the request's extensions when keys are on).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Principal {
    pub name: String,
    pub role: Role,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyEntry {
    name: String,
    role: Role,
    key_sha256: String,
}

/// The loaded keys: names, roles and SHA-256 digests.
#[derive(Clone, Debug, Default)]
pub struct Keys {
    entries: Vec<(Principal, [u8; 32])>,
}

/// Why a keys file was refused.
#[derive(Debug, thiserror::Error)]
pub enum KeysError {
    #[error("cannot read the API keys file {path}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("the API keys file {path} is not a JSON array of {{name, role, key_sha256}}")]
    Parse {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error(
        "the API keys file {path} holds no keys, which would refuse every request; \
         start with --allow-no-keys if that is meant"
    )]
    Empty { path: PathBuf },
    #[error("API key {index} ({name}): {reason}")]
    Entry {
        index: usize,
        name: String,
        reason: String,
    },
}

impl Keys {
    /// Reads and checks a keys file (names 1-64 characters, distinct; digests 64 hex digits).
    pub fn load(path: &Path) -> Result<Self, KeysError> {
        let text = std::fs::read_to_string(path).map_err(|source| KeysError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let entries: Vec<KeyEntry> =
            serde_json::from_str(&text).map_err(|source| KeysError::Parse {
                path: path.to_path_buf(),
                source,
            })?;
        let mut keys = Keys::default();
        for (index, e) in entries.into_iter().enumerate() {
            let fail = |reason: &str| KeysError::Entry {
                index,
                name: e.name.clone(),
                reason: reason.to_string(),
            };
            if e.name.is_empty()
                || e.name.chars().count() > 64
                || e.name.chars().any(char::is_control)
            {
                return Err(fail(
                    "the name must be 1-64 characters without control characters",
                ));
            }
            if keys.entries.iter().any(|(p, _)| p.name == e.name) {
                return Err(fail("the name is used twice"));
            }
            let digest = parse_hex(&e.key_sha256)
                .ok_or_else(|| fail("key_sha256 must be 64 hexadecimal digits"))?;
            keys.entries.push((
                Principal {
                    name: e.name.clone(),
                    role: e.role,
                },
                digest,
            ));
        }
        Ok(keys)
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The key's principal. Every entry is compared, each in constant time, so the time taken
    /// says nothing about which digest (or how much of one) matched.
    pub fn identify(&self, key: &str) -> Option<Principal> {
        self.identify_digest(&Sha256::digest(key.as_bytes()).into())
    }

    fn identify_digest(&self, digest: &[u8; 32]) -> Option<Principal> {
        let mut found = None;
        for (principal, stored) in &self.entries {
            let diff = stored
                .iter()
                .zip(digest)
                .fold(0u8, |acc, (a, b)| acc | (a ^ b));
            if diff == 0 && found.is_none() {
                found = Some(principal.clone());
            }
        }
        found
    }
}

fn parse_hex(s: &str) -> Option<[u8; 32]> {
    let s = s.trim();
    if s.len() != 64 || !s.is_ascii() {
        return None;
    }
    let mut out = [0u8; 32];
    for (i, byte) in out.iter_mut().enumerate() {
        *byte = u8::from_str_radix(&s[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(out)
}

/// The keys in force, replaceable at run time (SIGHUP re-reads the file). A watch channel, so
/// the requests and streams of a key learn at once that a reload ended it.
#[derive(Clone, Debug)]
pub struct KeyRing {
    path: PathBuf,
    /// `--allow-no-keys`: a file with no keys is meant (every request refused), not a mistake.
    allow_empty: bool,
    keys: Arc<watch::Sender<Arc<Keys>>>,
}

impl KeyRing {
    /// Loads the keys file; one with no keys is refused unless `allow_empty`.
    pub fn open(path: &Path, allow_empty: bool) -> Result<Self, KeysError> {
        let ring = Self {
            path: path.to_path_buf(),
            allow_empty,
            keys: Arc::new(watch::channel(Arc::new(Keys::default())).0),
        };
        ring.keys.send_replace(Arc::new(ring.load()?));
        Ok(ring)
    }

    fn load(&self) -> Result<Keys, KeysError> {
        let keys = Keys::load(&self.path)?;
        if keys.is_empty() && !self.allow_empty {
            return Err(KeysError::Empty {
                path: self.path.clone(),
            });
        }
        Ok(keys)
    }

    pub fn current(&self) -> Arc<Keys> {
        self.keys.borrow().clone()
    }

    /// Re-reads the file; on error (unreadable, malformed, or no keys without `--allow-no-keys`)
    /// the keys in force stay and the error is returned. Keys it removes or changes end their
    /// requests and streams (see [`KeyRing::revoked`]).
    pub fn reload(&self) -> Result<usize, KeysError> {
        let keys = self.load()?;
        let n = keys.len();
        self.keys.send_replace(Arc::new(keys));
        Ok(n)
    }

    /// Resolves once the keys in force no longer give `digest` this `principal` (removed, or its
    /// name or role changed); at once if that is so already.
    fn revoked(
        &self,
        digest: [u8; 32],
        principal: Principal,
    ) -> impl Future<Output = ()> + Send + 'static {
        let mut keys = self.keys.subscribe();
        async move {
            loop {
                if keys.borrow_and_update().identify_digest(&digest).as_ref() != Some(&principal) {
                    return;
                }
                if keys.changed().await.is_err() {
                    // The ring is gone with the server: nothing will revoke the key any more.
                    std::future::pending::<()>().await;
                }
            }
        }
    }
}

/// What the authentication layer needs: the keys, and the counter of unknown keys.
#[derive(Clone)]
pub struct Gate {
    ring: KeyRing,
    metrics: Arc<Metrics>,
}

impl Gate {
    pub fn new(ring: KeyRing, metrics: Arc<Metrics>) -> Self {
        Self { ring, metrics }
    }
}

static WARN_UNKNOWN_KEY: RateLimited = RateLimited::new();

/// The least role a route needs; `None` = open. The OpenAPI document's `security` follows it
/// (`contract`).
pub(crate) fn required_role(method: &Method, route: &str) -> Option<Role> {
    use Role::*;
    // A HEAD is the GET without its body: it reads the same data.
    let method = if method == Method::HEAD {
        "GET"
    } else {
        method.as_str()
    };
    match (method, route) {
        (_, "/healthz" | "/readyz" | "/openapi.json") => None,
        (_, r) if r.starts_with("/docs") => None,
        ("OPTIONS", _) => None,
        ("POST", "/v1/sessions")
        | ("GET", "/v1/sessions/{id}")
        | ("PATCH", "/v1/sessions/{id}")
        | ("GET", "/v1/sessions/{id}/decision")
        | ("GET", "/v1/sessions/{id}/framework.bag")
        | ("GET", "/v1/decisions/{decision_id}")
        | ("GET", "/v1/sessions/{id}/graph.svg" | "/v1/sessions/{id}/graph.dot")
        | (
            "GET",
            "/v1/decisions/{decision_id}/graph.svg" | "/v1/decisions/{decision_id}/graph.dot",
        )
        | ("GET", "/v1/frameworks/{id}")
        | ("POST", "/v1/evaluate")
        | ("POST", "/v1/evaluate/change")
        | ("GET", "/v1/sessions/{id}/events/{version}/explanation")
        | ("POST", "/v1/sessions/{id}/what-if")
        | ("POST", "/v1/sessions/{id}/analysis/combinations")
        | ("POST", "/v1/sessions/{id}/analysis/sweep")
        | ("POST", "/v1/interactions")
        | ("GET", "/v1/interactions/{id}")
        | ("PATCH", "/v1/interactions/{id}") => Some(Robot),
        ("GET", "/v1/sessions")
        | ("GET", "/v1/sessions/{id}/events")
        | ("GET", "/v1/sessions/{id}/stream")
        | ("GET", "/v1/stream")
        | ("GET", "/v1/frameworks")
        | ("GET", "/v1/interactions")
        | ("GET", "/v1/interactions/{id}/events")
        | ("GET", "/v1/interactions/{id}/stream") => Some(Clinician),
        _ => Some(Admin),
    }
}

fn refuse(
    status: u16,
    slug: &str,
    title: &str,
    detail: String,
    challenge: &'static str,
) -> Response {
    let mut res = problem_response(&Problem::new(status, slug, title, detail));
    res.headers_mut().insert(
        header::WWW_AUTHENTICATE,
        HeaderValue::from_static(challenge),
    );
    res
}

/// The authentication layer (only installed when keys are configured).
pub async fn authenticate(State(gate): State<Gate>, mut req: Request, next: Next) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_else(|| req.uri().path().to_string());
    let Some(needed) = required_role(req.method(), &route) else {
        return next.run(req).await;
    };
    let presented = req
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| {
            v.strip_prefix("Bearer ")
                .or_else(|| v.strip_prefix("bearer "))
        })
        .map(str::trim);
    let Some(key) = presented else {
        return refuse(
            401,
            "unauthorized",
            "Unauthorized",
            "this server requires an API key: send Authorization: Bearer <key>".into(),
            "Bearer realm=\"mupqbaf\"",
        );
    };
    let digest: [u8; 32] = Sha256::digest(key.as_bytes()).into();
    let Some(principal) = gate.ring.current().identify_digest(&digest) else {
        gate.metrics.observe_unknown_key();
        WARN_UNKNOWN_KEY.warn(
            "request with an unknown API key (counted in mupqbaf_http_unknown_api_keys_total)",
            &format_args!("route {route}"),
        );
        return refuse(
            401,
            "unauthorized",
            "Unauthorized",
            "the API key is not known to this server".into(),
            "Bearer realm=\"mupqbaf\", error=\"invalid_token\"",
        );
    };
    if principal.role < needed {
        return refuse(
            403,
            "forbidden",
            "Forbidden",
            format!(
                "{} {route} needs the {} role; key {:?} has the {} role",
                req.method(),
                needed.name(),
                principal.name,
                principal.role.name()
            ),
            "Bearer realm=\"mupqbaf\", error=\"insufficient_scope\"",
        );
    }
    // One key may hold only its share of the connections, wherever it connects from.
    if let Some(ticket) = req.extensions().get::<super::conn::ConnTicket>()
        && !ticket.claim_key(&principal.name)
    {
        gate.metrics
            .observe_connection(super::metrics::ConnEvent::RefusedPerClient);
        return super::conn::key_refusal();
    }
    req.extensions_mut().insert(principal.clone());
    // A reload that ends the key ends the request too (a long analysis stops with its future).
    let res = tokio::select! {
        res = next.run(req) => res.into_response(),
        () = gate.ring.revoked(digest, principal.clone()) => return revoked_response(),
    };
    if is_event_stream(&res) {
        return until_revoked(res, gate.ring.revoked(digest, principal));
    }
    res
}

fn revoked_response() -> Response {
    refuse(
        401,
        "unauthorized",
        "Unauthorized",
        "the API key was removed or changed while the request ran (the keys file was reloaded)"
            .into(),
        "Bearer realm=\"mupqbaf\", error=\"invalid_token\"",
    )
}

fn is_event_stream(res: &Response) -> bool {
    res.headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|ct| ct.starts_with("text/event-stream"))
}

/// The last event of a stream whose key was revoked.
const REVOKED_EVENT: &str = "event: revoked\ndata: {\"reason\":\"revoked\",\"detail\":\"the API key \
     was removed or changed when the keys file was reloaded\"}\n\n";

/// An SSE response that ends with a `revoked` event as soon as `revoked` resolves. SSE bodies
/// yield whole events, so the last event never lands inside another.
fn until_revoked(res: Response, revoked: impl Future<Output = ()> + Send + 'static) -> Response {
    let (parts, body) = res.into_parts();
    let start = Some((body.into_data_stream(), Box::pin(revoked)));
    let events = futures_util::stream::unfold(start, |state| async move {
        let (mut data, mut revoked) = state?;
        tokio::select! {
            biased;
            () = &mut revoked => Some((Ok(Bytes::from_static(REVOKED_EVENT.as_bytes())), None)),
            item = data.next() => item.map(|item| (item, Some((data, revoked)))),
        }
    });
    Response::from_parts(parts, Body::from_stream(events))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(digest: &[u8]) -> String {
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    #[test]
    fn keys_are_known_by_their_digest_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keys.json");
        let d = hex(&Sha256::digest(b"s3cret"));
        std::fs::write(
            &path,
            format!(r#"[{{"name":"robot-7","role":"robot","key_sha256":"{d}"}}]"#),
        )
        .unwrap();
        let keys = Keys::load(&path).unwrap();
        assert!(KeyRing::open(&path, false).is_ok());
        assert_eq!(
            keys.identify("s3cret"),
            Some(Principal {
                name: "robot-7".into(),
                role: Role::Robot
            })
        );
        assert_eq!(keys.identify("s3cret "), None);
        assert_eq!(keys.identify(&d), None);
        std::fs::write(&path, r#"[{"name":"x","role":"robot","key_sha256":"abc"}]"#).unwrap();
        assert!(matches!(
            Keys::load(&path),
            Err(KeysError::Entry { index: 0, .. })
        ));
        std::fs::write(&path, r#"[{"name":"x","role":"root","key_sha256":"abc"}]"#).unwrap();
        assert!(matches!(Keys::load(&path), Err(KeysError::Parse { .. })));
    }

    #[test]
    fn a_file_with_no_keys_is_refused_unless_meant_and_a_reload_to_it_keeps_the_keys() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keys.json");
        std::fs::write(&path, "[]").unwrap();
        assert!(matches!(
            KeyRing::open(&path, false),
            Err(KeysError::Empty { .. })
        ));
        assert_eq!(KeyRing::open(&path, true).unwrap().current().len(), 0);
        let d = hex(&Sha256::digest(b"k"));
        std::fs::write(
            &path,
            format!(r#"[{{"name":"a","role":"admin","key_sha256":"{d}"}}]"#),
        )
        .unwrap();
        let ring = KeyRing::open(&path, false).unwrap();
        std::fs::write(&path, " [ ] ").unwrap();
        assert!(matches!(ring.reload(), Err(KeysError::Empty { .. })));
        assert_eq!(
            ring.current().identify("k").map(|p| p.role),
            Some(Role::Admin)
        );
    }

    #[tokio::test]
    async fn a_reload_revokes_removed_and_changed_keys_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keys.json");
        let entry = |name: &str, role: &str, key: &str| {
            let d = hex(&Sha256::digest(key.as_bytes()));
            format!(r#"{{"name":"{name}","role":"{role}","key_sha256":"{d}"}}"#)
        };
        let write = |entries: &[String]| {
            std::fs::write(&path, format!("[{}]", entries.join(","))).unwrap();
        };
        write(&[entry("a", "robot", "ka"), entry("b", "robot", "kb")]);
        let ring = KeyRing::open(&path, false).unwrap();
        let digest = |key: &str| -> [u8; 32] { Sha256::digest(key.as_bytes()).into() };
        let a = ring.current().identify("ka").unwrap();
        let b = ring.current().identify("kb").unwrap();
        let ends_a = tokio::spawn(ring.revoked(digest("ka"), a));
        let ends_b = tokio::spawn(ring.revoked(digest("kb"), b.clone()));
        // b's role changes, a stays as it was.
        write(&[entry("a", "robot", "ka"), entry("b", "admin", "kb")]);
        ring.reload().unwrap();
        tokio::time::timeout(std::time::Duration::from_secs(1), ends_b)
            .await
            .expect("the changed key is revoked at once")
            .unwrap();
        tokio::task::yield_now().await;
        assert!(!ends_a.is_finished(), "an unchanged key stays valid");
        ends_a.abort();
        // A future made after the change resolves at once.
        tokio::time::timeout(
            std::time::Duration::from_millis(100),
            ring.revoked(digest("kb"), b),
        )
        .await
        .expect("already revoked");
    }

    #[test]
    fn roles_nest_and_probes_stay_open() {
        assert_eq!(required_role(&Method::GET, "/healthz"), None);
        // HEAD reads what GET reads.
        for route in [
            "/v1/sessions/{id}",
            "/v1/sessions/{id}/decision",
            "/v1/sessions",
        ] {
            assert_eq!(
                required_role(&Method::HEAD, route),
                required_role(&Method::GET, route),
                "{route}"
            );
        }
        assert_eq!(
            required_role(&Method::HEAD, "/v1/sessions/{id}"),
            Some(Role::Robot)
        );
        assert_eq!(required_role(&Method::GET, "/readyz"), None);
        assert_eq!(
            required_role(&Method::PATCH, "/v1/sessions/{id}"),
            Some(Role::Robot)
        );
        assert_eq!(
            required_role(&Method::GET, "/v1/sessions/{id}/events"),
            Some(Role::Clinician)
        );
        assert_eq!(
            required_role(&Method::DELETE, "/v1/sessions/{id}"),
            Some(Role::Admin)
        );
        assert_eq!(
            required_role(&Method::POST, "/v1/frameworks"),
            Some(Role::Admin)
        );
        assert_eq!(required_role(&Method::GET, "/metrics"), Some(Role::Admin));
        assert_eq!(
            required_role(&Method::GET, "/v1/decisions/{decision_id}"),
            Some(Role::Robot)
        );
        // The .bag export is read like the session view it is made from.
        assert_eq!(
            required_role(&Method::GET, "/v1/sessions/{id}/framework.bag"),
            required_role(&Method::GET, "/v1/sessions/{id}")
        );
        assert_eq!(
            required_role(&Method::GET, "/v1/erasures"),
            Some(Role::Admin)
        );
        // Pictures are read like the session and decision they draw.
        for route in [
            "/v1/sessions/{id}/graph.svg",
            "/v1/sessions/{id}/graph.dot",
            "/v1/decisions/{decision_id}/graph.svg",
            "/v1/decisions/{decision_id}/graph.dot",
        ] {
            assert_eq!(required_role(&Method::GET, route), Some(Role::Robot));
        }
        // Change explanations: the robot must answer "why did you change your mind?", and a
        // what-if writes nothing, like the analyses.
        for (method, route) in [
            (Method::POST, "/v1/evaluate/change"),
            (
                Method::GET,
                "/v1/sessions/{id}/events/{version}/explanation",
            ),
            (Method::POST, "/v1/sessions/{id}/what-if"),
        ] {
            assert_eq!(required_role(&method, route), Some(Role::Robot), "{route}");
        }
        assert!(Role::Robot < Role::Clinician && Role::Clinician < Role::Admin);
    }

    #[test]
    fn interactions_are_changed_like_sessions_and_erased_by_admins() {
        // The robot creates, reads and changes its interactions, as it does its sessions.
        for (method, route) in [
            (Method::POST, "/v1/interactions"),
            (Method::GET, "/v1/interactions/{id}"),
            (Method::PATCH, "/v1/interactions/{id}"),
        ] {
            assert_eq!(required_role(&method, route), Some(Role::Robot), "{route}");
        }
        // Lists, logs and streams are a clinician's view, as for sessions.
        for route in [
            "/v1/interactions",
            "/v1/interactions/{id}/events",
            "/v1/interactions/{id}/stream",
        ] {
            assert_eq!(
                required_role(&Method::GET, route),
                Some(Role::Clinician),
                "{route}"
            );
        }
        assert_eq!(
            required_role(&Method::DELETE, "/v1/interactions/{id}"),
            required_role(&Method::DELETE, "/v1/sessions/{id}")
        );
    }
}
