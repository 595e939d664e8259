//! Reading rows into records, shared by both backends: the two schemas name and type their
//! columns alike, so only the row type differs. Each backend's SQL stays its own.

use std::collections::BTreeMap;

use sqlx::Row;

use super::format;
use crate::app::session::{Event, SessionMeta};
use crate::app::store::{
    Erasing, ErasureRecord, FrameworkRecord, IdempotencyKey, InteractionEvent, InteractionRecord,
    LogEntry, Remembered, SessionAt, StoreError, StoredResponse,
};

/// A column, by name or by position (a `UNION`'s columns are read by position).
#[derive(Clone, Copy)]
pub(super) enum Col<'a> {
    Name(&'a str),
    At(usize),
}

impl<'a> From<&'a str> for Col<'a> {
    fn from(name: &'a str) -> Self {
        Col::Name(name)
    }
}

impl From<usize> for Col<'_> {
    fn from(i: usize) -> Self {
        Col::At(i)
    }
}

/// A row of either backend, in the types both schemas store.
pub(super) trait Columns {
    fn text<'a>(&self, col: impl Into<Col<'a>>) -> Result<String, sqlx::Error>;
    fn maybe_text<'a>(&self, col: impl Into<Col<'a>>) -> Result<Option<String>, sqlx::Error>;
    fn int<'a>(&self, col: impl Into<Col<'a>>) -> Result<i64, sqlx::Error>;
    fn maybe_int<'a>(&self, col: impl Into<Col<'a>>) -> Result<Option<i64>, sqlx::Error>;
    fn flag<'a>(&self, col: impl Into<Col<'a>>) -> Result<bool, sqlx::Error>;
    fn bytes<'a>(&self, col: impl Into<Col<'a>>) -> Result<Vec<u8>, sqlx::Error>;
}

macro_rules! columns {
    ($row:ty; $($method:ident -> $t:ty),*) => {
        impl Columns for $row {
            $(fn $method<'a>(&self, col: impl Into<Col<'a>>) -> Result<$t, sqlx::Error> {
                match col.into() {
                    Col::Name(name) => self.try_get(name),
                    Col::At(i) => self.try_get(i),
                }
            })*
        }
    };
    ($row:ty) => {
        columns!($row; text -> String, maybe_text -> Option<String>, int -> i64,
            maybe_int -> Option<i64>, flag -> bool, bytes -> Vec<u8>);
    };
}

columns!(sqlx::sqlite::SqliteRow);
columns!(sqlx::postgres::PgRow);

/// A `frameworks` row.
/// The columns [`framework_record`] reads: `f` a `frameworks` row, `r` one of its
/// `framework_revisions`.
pub(super) const FRAMEWORK_COLUMNS: &str =
    "f.id, r.spec, f.builtin, r.created_at, r.revision, r.tests, r.actor, r.note";

pub(super) fn framework_record(r: &impl Columns) -> Result<FrameworkRecord, StoreError> {
    let id = r.text("id")?;
    Ok(FrameworkRecord {
        def: format::decode_framework(&id, &r.text("spec")?)?,
        builtin: r.flag("builtin")?,
        created_at: r.text("created_at")?,
        revision: r.int("revision")?,
        tests: r.maybe_text("tests")?,
        actor: r.maybe_text("actor")?,
        note: r.maybe_text("note")?,
    })
}

/// The identity and clock columns of a `sessions` row.
pub(super) fn session_meta(r: &impl Columns) -> Result<SessionMeta, StoreError> {
    Ok(SessionMeta {
        id: r.text("id")?,
        framework: r.text("framework")?,
        framework_revision: r.int("framework_revision")?,
        version: r.int("version")?,
        created_at: r.text("created_at")?,
        created_ms: r.int("created_ms")?,
        updated_at: r.text("updated_at")?,
        updated_ms: r.int("updated_ms")?,
    })
}

/// An `events` row (`version, time, actor, change, decision`) of session `id`.
pub(super) fn event(id: &str, r: &impl Columns) -> Result<Event, StoreError> {
    format::decode_event(
        id,
        r.int("version")?,
        r.text("time")?,
        r.maybe_text("actor")?,
        &r.text("change")?,
        &r.text("decision")?,
    )
}

/// An `erasures` row.
pub(super) fn erasure_record(r: &impl Columns) -> Result<ErasureRecord, StoreError> {
    let seq = r.int("seq")?;
    let label_keys =
        serde_json::from_str(&r.text("label_keys")?).map_err(|source| StoreError::Format {
            what: "erasure record",
            id: seq.to_string(),
            source,
        })?;
    Ok(ErasureRecord {
        seq,
        session_id: r.text("session_id")?,
        framework: r.text("framework")?,
        label_keys,
        events: r.int("events")?,
        by: Erasing {
            actor: r.maybe_text("actor")?,
            on_behalf_of: r.maybe_text("on_behalf_of")?,
            at: r.text("erased_at")?,
        },
        interaction: r.maybe_text("interaction_id")?,
    })
}

/// An `idempotency` row remembered under `key`.
pub(super) fn remembered(key: &IdempotencyKey, r: &impl Columns) -> Result<Remembered, StoreError> {
    let headers =
        serde_json::from_str(&r.text("headers")?).map_err(|source| StoreError::Format {
            what: "idempotency record",
            id: key.key.clone(),
            source,
        })?;
    Ok(Remembered {
        key: key.clone(),
        fingerprint: r.text("fingerprint")?,
        response: StoredResponse {
            status: u16::try_from(r.int("status")?).unwrap_or(500),
            headers,
            body: r.bytes("body")?,
            // No session_id: the answer is about the session that scopes the key.
            body_from: match r.maybe_int("body_version")? {
                Some(version) => Some(SessionAt {
                    session: r
                        .maybe_text("session_id")?
                        .unwrap_or_else(|| key.scope.clone()),
                    version,
                }),
                None => None,
            },
        },
        created_ms: r.int("created_ms")?,
    })
}

/// A row of the global log (`log_seq, session_id, framework, version, time, actor, change,
/// decision`): a change, or an erasure where `version` is null.
pub(super) fn log_entry(r: &impl Columns) -> Result<LogEntry, StoreError> {
    let (seq, session_id, framework) = (r.int(0)?, r.text(1)?, r.text(2)?);
    let time = r.text(4)?;
    Ok(match r.maybe_int(3)? {
        None => LogEntry::Erased {
            seq,
            session_id,
            framework,
            at: time,
        },
        Some(version) => {
            let event = format::decode_event(
                &session_id,
                version,
                time,
                r.maybe_text(5)?,
                &r.text(6)?,
                &r.text(7)?,
            )?;
            LogEntry::Change {
                seq,
                session_id,
                framework,
                event: Box::new(event),
            }
        }
    })
}

/// An `interactions` row with its `features` (a JSON object of feature → session id).
pub(super) fn interaction_record(r: &impl Columns) -> Result<InteractionRecord, StoreError> {
    let id = r.text("id")?;
    let features: BTreeMap<String, String> = match r.maybe_text("features")? {
        Some(json) => serde_json::from_str(&json).map_err(|source| StoreError::Format {
            what: "interaction features",
            id: id.clone(),
            source,
        })?,
        None => BTreeMap::new(),
    };
    Ok(InteractionRecord {
        version: r.int("version")?,
        created_at: r.text("created_at")?,
        created_ms: r.int("created_ms")?,
        updated_at: r.text("updated_at")?,
        updated_ms: r.int("updated_ms")?,
        labels: format::decode_labels(&id, &r.text("labels")?)?,
        features,
        id,
    })
}

/// An `interaction_events` row of interaction `id`.
pub(super) fn interaction_event(
    id: &str,
    r: &impl Columns,
) -> Result<InteractionEvent, StoreError> {
    format::decode_interaction_event(
        id,
        r.int("version")?,
        r.text("time")?,
        r.maybe_text("actor")?,
        &r.text("change")?,
        &r.text("sessions")?,
    )
}
