//! API keys with roles (`--api-keys PATH`). The file is a JSON array of
//! `{"name": "robot-7", "role": "robot", "key_sha256": "<hex SHA-256 of the key>"}`; keys are
//! never stored or logged in clear, and a presented key is hashed and compared with every entry in
//! constant time. Clients send `Authorization: Bearer <key>`.
//!
//! Roles: `robot` may create and change sessions, read sessions and decisions, evaluate and run
//! analyses (past decisions included); `clinician` may do the same and read event logs and lists;
//! `admin` may do everything, including creating frameworks, deleting sessions, reading the erasure
//! log and `/metrics`. `/healthz`, `/readyz`,
//! the documentation (`/docs`, `/openapi.json`: no data), the viewer's pages (`/ui/`: static, they
//! read data through the API with the key the user enters) and CORS preflights stay open.

use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use axum::extract::{MatchedPath, Request, State};
use axum::http::{HeaderValue, Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use sha2::{Digest, Sha256};

use super::error::problem_response;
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
        let digest: [u8; 32] = Sha256::digest(key.as_bytes()).into();
        let mut found = None;
        for (principal, stored) in &self.entries {
            let diff = stored
                .iter()
                .zip(&digest)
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

/// The keys in force, replaceable at run time (SIGHUP re-reads the file).
#[derive(Clone, Debug)]
pub struct KeyRing {
    path: PathBuf,
    keys: Arc<RwLock<Arc<Keys>>>,
}

impl KeyRing {
    pub fn open(path: &Path) -> Result<Self, KeysError> {
        Ok(Self {
            path: path.to_path_buf(),
            keys: Arc::new(RwLock::new(Arc::new(Keys::load(path)?))),
        })
    }

    pub fn current(&self) -> Arc<Keys> {
        self.keys.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Re-reads the file; on error the keys in force stay (and the error is returned).
    pub fn reload(&self) -> Result<usize, KeysError> {
        let keys = Keys::load(&self.path)?;
        let n = keys.len();
        *self.keys.write().unwrap_or_else(|e| e.into_inner()) = Arc::new(keys);
        Ok(n)
    }
}

/// The least role a route needs; `None` = open. The OpenAPI document's `security` follows it
/// (`contract`).
pub(crate) fn required_role(method: &Method, route: &str) -> Option<Role> {
    use Role::*;
    match (method.as_str(), route) {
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
pub async fn authenticate(State(ring): State<KeyRing>, mut req: Request, next: Next) -> Response {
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
    let Some(principal) = ring.current().identify(key) else {
        tracing::warn!(route, "request with an unknown API key");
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
    req.extensions_mut().insert(principal);
    next.run(req).await.into_response()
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
    fn roles_nest_and_probes_stay_open() {
        assert_eq!(required_role(&Method::GET, "/healthz"), None);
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
