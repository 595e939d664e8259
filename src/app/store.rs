//! The storage seam of the session service: what a backend must provide, in domain types. The
//! embedded SQLite backend is `crate::store::sqlite`; a backend shared by several processes
//! implements the same trait.
//!
//! # Consistency contract
//! - **Atomic appends.** [`SessionStore::append`] writes the new decision and event of a session
//!   (and a checkpoint of its state when the commit carries one, and the remembered response of
//!   an idempotency key) in one transaction, and only if the session is still at
//!   `expected_version`: versions go up by exactly one per accepted change set, and of several
//!   appends based on one version at most one succeeds (the others get [`Append::Stale`] with the version they lost to). An append
//!   that returned `Done` is durable (survives a crash or power loss once acknowledged).
//! - **Read-your-writes.** Once a create, append or delete has returned, every later read through
//!   the same store (any process sharing the database) sees it.
//! - **Monotonic versions.** [`SessionStore::version`] never answers a version older than one an
//!   earlier read returned, so a cache entry whose version equals it is current.
//! - **Events are immutable.** A session's events are never rewritten; they go only with the
//!   session ([`SessionStore::delete`]), which writes an [`ErasureRecord`] in the same
//!   transaction: no session disappears without a record of it.
//! - **Decisions are found by id.** [`SessionStore::past_decision`] finds an event by its
//!   decision's id without a scan and returns what rebuilds that version's state.
//! - **State = checkpoint + events.** [`SessionStore::load`] returns the last checkpoint written
//!   and the changes of every event after it, read in one transaction; applying them in order to
//!   the checkpoint gives the current state.
//! - **Idempotency keys.** An append or create carrying a [`Remember`] whose key holds a live
//!   response writes nothing and answers [`Append::Duplicate`]; otherwise the response is stored
//!   with the change, so a committed change never lacks its key.
//! - **Live notices.** A store shared by several processes tells each of them, through
//!   [`SessionStore::follow`], of the changes and erasures the others commit.
//! - **Exclusivity.** [`SessionStore::exclusive`] is true only when no other process can write
//!   the database (the embedded SQLite file). Then the session service may trust its own cache
//!   without asking [`SessionStore::version`] on every read; otherwise it must.

use async_trait::async_trait;

use super::session::{
    Change, Event, FrameworkDef, Labels, PreferenceRows, SessionDecision, SessionMeta, Snapshot,
};
use crate::mup::DecisionStatus;

/// A database failure: never the client's fault, answered with a 500; except
/// [`StoreError::SessionLimit`], a refusal the store makes inside the creating transaction.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The backend failed (I/O, a full disk, a lost connection, a failed migration).
    #[error("database error")]
    Backend(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A stored document that cannot be read in any known format.
    #[error("stored {what} of {id} is unreadable")]
    Format {
        what: &'static str,
        id: String,
        #[source]
        source: serde_json::Error,
    },
    /// The disk (or the database's size limit) is full: nothing was written. The store reports
    /// itself not ready ([`SessionStore::ping`]) until a write succeeds again.
    #[error("the database's disk is full")]
    Full(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The task committing appends has stopped (the server is shutting down).
    #[error("the commit task has stopped")]
    Stopped,
    /// A creation (of a session, or of an interaction's sessions) would make more sessions than
    /// the store's limit (`--max-sessions`): nothing was written. Counted in the creating
    /// transaction, so concurrent creations never pass the limit together.
    #[error("the database holds its limit of {limit} sessions")]
    SessionLimit { limit: u64 },
}

/// A stored framework template.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameworkRecord {
    pub def: FrameworkDef,
    /// Shipped with the server.
    pub builtin: bool,
    /// When this revision was made, RFC 3339.
    pub created_at: String,
    /// 1, 2, …: revisions are numbered from 1 and never change once written.
    pub revision: i64,
    /// The test cases this revision carries (a JSON array as its body gave them), if any: the
    /// application keeps them as text; the wire layer reads them.
    pub tests: Option<String>,
    /// Who made the revision (the API key's name, or the actor the request named).
    pub actor: Option<String>,
    /// A one-line note on the revision.
    pub note: Option<String>,
}

/// A session as stored: its last checkpoint and the changes made since.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionRecord {
    pub meta: SessionMeta,
    /// The state after `meta.version - since.len()` change sets (the last checkpoint).
    pub snapshot: Snapshot,
    /// The changes of the events after the checkpoint, in version order; empty when the
    /// checkpoint is current (always so for [`SessionStore::create`]).
    pub since: Vec<Change>,
    /// The decision of the current version.
    pub decision: SessionDecision,
}

/// A session in a list: identity, version, labels, current preference rows and decision (no
/// other state).
#[derive(Clone, Debug, PartialEq)]
pub struct SessionSummaryRecord {
    pub meta: SessionMeta,
    pub decision: SessionDecision,
    pub labels: Labels,
    /// p̂ of the current version: every declared user's sign for every option.
    pub preferences: PreferenceRows,
}

/// What one accepted change set writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Commit {
    /// The whole new state, when the service decided to write a checkpoint; otherwise the state
    /// stays the last checkpoint plus the events since, and the write is the size of the change.
    pub checkpoint: Option<Snapshot>,
    pub updated_at: String,
    /// `updated_at` in milliseconds since the epoch.
    pub updated_ms: i64,
    /// All the session's labels after the change, when it changed them.
    pub labels: Option<Labels>,
    /// All the preference rows after the change, when it changed them.
    pub preferences: Option<PreferenceRows>,
    /// Its `version` is `expected_version + 1`.
    pub event: Event,
    /// The response to remember under an idempotency key, written with the change.
    pub remember: Option<Remember>,
}

/// Whose idempotency key: the scope (a session id, or the collection a create adds to), the
/// authenticated caller ('' without API keys) and the key itself.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct IdempotencyKey {
    pub scope: String,
    pub principal: String,
    pub key: String,
}

/// A front end's response, stored opaque (this layer does not interpret it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StoredResponse {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    /// The body, unless `body_from` says where it is rebuilt from (then empty).
    pub body: Vec<u8>,
    /// The body is the front end's view of this session version, rebuilt from the log when
    /// replayed, so a record is sized by the request and not by the session. `None` for
    /// records whose body is stored (those of earlier releases, frameworks, interactions).
    pub body_from: Option<SessionAt>,
}

/// One version of one session.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SessionAt {
    pub session: String,
    pub version: i64,
}

/// A response remembered under a key, with the fingerprint of the request that produced it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Remembered {
    pub key: IdempotencyKey,
    /// Hex SHA-256 of the request (its first 32 characters since issue 22; the whole of it in
    /// records of earlier releases); a retry must match it.
    pub fingerprint: String,
    pub response: StoredResponse,
    pub created_ms: i64,
}

/// A response to store with a change; records created before `expired_before_ms` are expired
/// (replaced when their key comes again, and purged a few at a time by writes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Remember {
    pub record: Remembered,
    pub expired_before_ms: i64,
    /// The session the response is about (changed or created): deleting it forgets the record.
    pub session: Option<String>,
}

/// The outcome of [`SessionStore::append`] (and of [`SessionStore::create`]: `Done` or
/// `Duplicate`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Append {
    Done,
    /// The idempotency key of the commit holds a live response already (another request with it
    /// was committed first); nothing was written.
    Duplicate,
    /// The session is at another version; nothing was written.
    Stale {
        current: i64,
    },
    NotFound,
}

/// The outcome of [`SessionStore::insert_framework`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Insert {
    Done,
    /// A framework with this id exists already (a first revision was asked).
    Exists,
    /// The framework's latest revision is no longer the one before the revision asked.
    Stale {
        current: i64,
    },
    /// The idempotency key holds a live response already.
    Duplicate,
}

/// The outcome of [`SessionStore::delete`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Delete {
    Done,
    Stale { current: i64 },
    NotFound,
}

/// Where a session list starts: strictly after this `(order key, id)` in newest-first order (the
/// key is `created_ms` or `updated_ms`, as the filter's [`ListOrder`] says).
pub type ListCursor = (i64, String);

/// Which of a session's events to read: versions strictly between `after` and `before` (`None` =
/// no upper bound), ascending or newest first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EventWindow {
    pub after: i64,
    pub before: Option<i64>,
    pub descending: bool,
}

/// A past decision as the log holds it, with what rebuilds the state of its version: `base`
/// (the last checkpoint at or before that version; `None` = the template's initial state, when
/// the only checkpoint is later) followed by `changes`, the events after it up to that version.
#[derive(Clone, Debug, PartialEq)]
pub struct PastDecision {
    pub session_id: String,
    pub framework: String,
    pub version: i64,
    /// When the decision was taken (its event's time), RFC 3339.
    pub time: String,
    pub decision: SessionDecision,
    pub base: Option<Snapshot>,
    pub changes: Vec<Change>,
}

/// Who erased a session and when: what [`SessionStore::delete`] records beside what it finds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Erasing {
    /// The API key's name when keys are on, else the `actor` the request named.
    pub actor: Option<String>,
    /// With API keys on, the `actor` the request named.
    pub on_behalf_of: Option<String>,
    /// RFC 3339, UTC.
    pub at: String,
}

/// The record an erasure leaves: which session went, of which framework, the keys (never the
/// values) of its labels, who erased it, when, and how many events went with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ErasureRecord {
    /// Position in the erasure log (increasing): the list's cursor.
    pub seq: i64,
    pub session_id: String,
    pub framework: String,
    pub label_keys: Vec<String>,
    pub events: i64,
    pub by: Erasing,
    /// The interaction the session was a feature of, when it was erased with it.
    pub interaction: Option<String>,
}

/// The order of a session list: newest first by creation or by latest change (ties by id,
/// descending).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ListOrder {
    #[default]
    Created,
    Updated,
}

/// Which sessions a list shows; every condition given must hold.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SessionFilter {
    pub framework: Option<String>,
    /// Labels the session must carry with exactly these values.
    pub labels: Vec<(String, String)>,
    pub status: Option<DecisionStatus>,
    /// The current decision's selected option.
    pub selected: Option<String>,
    /// Changed strictly after this instant (ms since the epoch).
    pub updated_after_ms: Option<i64>,
    /// Changed strictly before this instant (ms since the epoch).
    pub updated_before_ms: Option<i64>,
    pub order: ListOrder,
}

/// Which entries of the whole log a ward's stream follows; every condition given must hold.
/// `status`/`selected` match the decision the change led to, `labels` the session's labels right
/// before or right after the change (so the change that moves a session out of a filter is still
/// told). Erasures match on `framework` alone: an erased session's labels are gone with it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LogFilter {
    pub framework: Option<String>,
    pub labels: Vec<(String, String)>,
    pub status: Option<DecisionStatus>,
    pub selected: Option<String>,
}

/// One entry of the whole log in sequence order ([`SessionStore::log_after`]).
#[derive(Clone, Debug, PartialEq)]
pub enum LogEntry {
    /// An accepted change (or a creation, version 1) of a session.
    Change {
        seq: i64,
        session_id: String,
        framework: String,
        event: Box<Event>,
    },
    /// A session was erased, with its whole log.
    Erased {
        seq: i64,
        session_id: String,
        framework: String,
        /// RFC 3339, UTC.
        at: String,
    },
}

impl LogEntry {
    /// Its number in the log's sequence.
    pub fn seq(&self) -> i64 {
        match self {
            LogEntry::Change { seq, .. } | LogEntry::Erased { seq, .. } => *seq,
        }
    }
}

/// An interaction as stored: one robot deciding several features at once, each feature a
/// session of its own framework (see `app::sessions` "interactions").
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InteractionRecord {
    /// UUID v7.
    pub id: String,
    /// Accepted change sets of the interaction (1 = just created).
    pub version: i64,
    /// RFC 3339, UTC.
    pub created_at: String,
    pub created_ms: i64,
    /// RFC 3339, UTC: time of the latest change set.
    pub updated_at: String,
    pub updated_ms: i64,
    pub labels: Labels,
    /// Feature name → the id of its session. Fixed at creation.
    pub features: std::collections::BTreeMap<String, String>,
}

/// One accepted change of an interaction's own log: the observations it made (applied to every
/// feature that knows them) and the session versions they produced (version 1 is the creation).
#[derive(Clone, Debug, PartialEq)]
pub struct InteractionEvent {
    pub version: i64,
    pub time: String,
    pub actor: Option<String>,
    pub on_behalf_of: Option<String>,
    /// The shared change as requested, ids checked (each feature's session records its part).
    pub change: Change,
    /// Feature → the version of its session this change produced (only the features it moved).
    pub sessions: std::collections::BTreeMap<String, i64>,
}

/// One session's part of an interaction change: [`SessionStore::append`]'s arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionAppend {
    pub id: String,
    pub expected_version: i64,
    pub commit: Commit,
}

/// The outcome of [`SessionStore::append_interaction`]; only `Done` wrote anything.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InteractionAppend {
    Done,
    /// The idempotency key holds a live response already.
    Duplicate,
    /// The interaction is at another version.
    Stale {
        current: i64,
    },
    /// One of its sessions is at another version (changed on its own) or gone.
    SessionMoved {
        session: String,
    },
    NotFound,
}

/// Where a store hands the notices of other processes' commits: session id and version
/// (`i64::MAX` for an erasure).
pub type Publish = std::sync::Arc<dyn Fn(&str, i64) + Send + Sync>;

/// Storage of frameworks, sessions and their event logs (see the module docs for the contract).
#[async_trait]
pub trait SessionStore: Send + Sync + 'static {
    /// A cheap round trip: the readiness probe. Fails while the last write found the disk full.
    async fn ping(&self) -> Result<(), StoreError>;
    /// Finishes pending writes and closes the database.
    async fn close(&self);
    /// True when no other process can write the database.
    fn exclusive(&self) -> bool;
    /// Starts handing `publish` the changes and erasures that other processes commit (a
    /// backend shared by several processes; the others have none to tell). Called once, inside
    /// a Tokio runtime.
    fn follow(&self, _publish: Publish) {}

    /// Inserts the frameworks that do not exist yet (the built-ins on every start).
    async fn ensure_frameworks(&self, frameworks: &[FrameworkRecord]) -> Result<(), StoreError>;
    /// Inserts a framework's revision (and the remembered response) atomically: `Done`;
    /// `Exists` when revision 1 was asked and the id is taken; `Stale` when revision n > 1 was
    /// asked and the latest is not n − 1 (or there is none: `current` 0); `Duplicate` when the
    /// key holds a live response. All but `Done` write nothing.
    async fn insert_framework(
        &self,
        framework: &FrameworkRecord,
        remember: Option<&Remember>,
    ) -> Result<Insert, StoreError>;
    /// The latest revision of framework `id`.
    async fn framework(&self, id: &str) -> Result<Option<FrameworkRecord>, StoreError>;
    /// Revision `revision` of framework `id`.
    async fn framework_at(
        &self,
        id: &str,
        revision: i64,
    ) -> Result<Option<FrameworkRecord>, StoreError>;
    /// Framework `id`'s revisions in order, strictly after `after`, at most `limit`.
    async fn framework_revisions(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError>;
    /// Frameworks (their latest revisions) in id order, strictly after `after`, at most `limit`.
    async fn frameworks(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError>;

    /// Creates a session at version 1 with its creation event (and the remembered response),
    /// atomically: `Done`, or `Duplicate` when the key holds a live response already; refused
    /// with [`StoreError::SessionLimit`] when the store has a session limit and holds that many.
    async fn create(
        &self,
        session: &SessionRecord,
        event: &Event,
        remember: Option<&Remember>,
    ) -> Result<Append, StoreError>;
    /// The response remembered under `key`, unless created before `expired_before_ms`.
    async fn recall(
        &self,
        key: &IdempotencyKey,
        expired_before_ms: i64,
    ) -> Result<Option<Remembered>, StoreError>;
    async fn load(&self, id: &str) -> Result<Option<SessionRecord>, StoreError>;
    /// The current version alone (cache validation).
    async fn version(&self, id: &str) -> Result<Option<i64>, StoreError>;
    /// Records one accepted change set if the session is still at `expected_version`.
    async fn append(
        &self,
        id: &str,
        expected_version: i64,
        commit: Commit,
    ) -> Result<Append, StoreError>;
    /// Deletes a session, its events and its idempotency keys, and records the erasure
    /// ([`ErasureRecord`]) in the same transaction; with `expected_version`, only at that version.
    async fn delete(
        &self,
        id: &str,
        expected_version: Option<i64>,
        by: &Erasing,
    ) -> Result<Delete, StoreError>;
    /// Erasure records newest first, strictly before `before` (a [`ErasureRecord::seq`]).
    async fn erasures(
        &self,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<ErasureRecord>, StoreError>;
    /// Sessions matching `filter`, newest first in its order (ties by descending id).
    async fn list(
        &self,
        filter: &SessionFilter,
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<SessionSummaryRecord>, StoreError>;
    /// How many sessions exist (the optional `--max-sessions` limit). The default pages through
    /// [`SessionStore::list`]; backends answer it with one query.
    async fn count(&self) -> Result<u64, StoreError> {
        let (mut n, mut after) = (0u64, None);
        loop {
            let page = self.list(&SessionFilter::default(), after, 1000).await?;
            n += page.len() as u64;
            match page.last() {
                Some(last) if page.len() == 1000 => {
                    after = Some((last.meta.created_ms, last.meta.id.clone()));
                }
                _ => return Ok(n),
            }
        }
    }
    /// A session's events in ascending version after `after_version`; `None` when the session does
    /// not exist.
    async fn events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Option<Vec<Event>>, StoreError> {
        let window = EventWindow {
            after: after_version,
            ..EventWindow::default()
        };
        self.events_in(id, window, limit).await
    }
    /// A session's events in `window`, at most `limit`; `None` when the session does not exist.
    async fn events_in(
        &self,
        id: &str,
        window: EventWindow,
        limit: u32,
    ) -> Result<Option<Vec<Event>>, StoreError>;
    /// The decision with this `decision_id` and what rebuilds its version's state, read in one
    /// transaction; `None` when no event has it (never taken, or its session was erased).
    async fn past_decision(&self, decision_id: &str) -> Result<Option<PastDecision>, StoreError>;
    /// The last number of the log's sequence given so far (0 for an empty log). Every event and
    /// every erasure takes the next number when it is written, numbers are never given twice
    /// (not even after an erasure), and an entry with a number is visible only once every entry
    /// with a lower one is.
    async fn last_seq(&self) -> Result<i64, StoreError>;
    /// The log entries that match `filter`, strictly after `after` in sequence order, at most
    /// `limit`.
    async fn log_after(
        &self,
        after: i64,
        filter: &LogFilter,
        limit: u32,
    ) -> Result<Vec<LogEntry>, StoreError>;

    /// Creates an interaction at version 1 with its sessions (each at version 1 with its
    /// creation event), its creation event and the remembered response, in one transaction:
    /// `Done`, or `Duplicate` when the key holds a live response (nothing written); refused with
    /// [`StoreError::SessionLimit`] when its sessions would pass the store's session limit.
    async fn create_interaction(
        &self,
        interaction: &InteractionRecord,
        sessions: &[(SessionRecord, Event)],
        event: &InteractionEvent,
        remember: Option<&Remember>,
    ) -> Result<Append, StoreError>;
    async fn interaction(&self, id: &str) -> Result<Option<InteractionRecord>, StoreError>;
    /// The interaction session `session_id` is a feature of, if any (an indexed read: no session
    /// is loaded, so it answers even for one whose stored state no longer restores).
    async fn interaction_of(
        &self,
        session_id: &str,
    ) -> Result<Option<InteractionRecord>, StoreError>;
    /// Records one change of an interaction in one transaction: its event, and each session's
    /// append, only if the interaction is at `expected_version` and every session at its
    /// `expected_version` (all or nothing), with the remembered response of its idempotency
    /// key. `event.version` is `expected_version + 1`.
    async fn append_interaction(
        &self,
        id: &str,
        expected_version: i64,
        event: &InteractionEvent,
        sessions: &[SessionAppend],
        remember: Option<&Remember>,
    ) -> Result<InteractionAppend, StoreError>;
    /// Interactions carrying every label of `labels`, newest first by creation (ties by
    /// descending id), strictly after `after`.
    async fn interactions(
        &self,
        labels: &[(String, String)],
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<InteractionRecord>, StoreError>;
    /// An interaction's events in ascending version after `after_version`; `None` when it
    /// does not exist.
    async fn interaction_events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Option<Vec<InteractionEvent>>, StoreError>;
    /// Deletes an interaction, its log, its idempotency keys and every session of it (each with
    /// its events, keys and an [`ErasureRecord`] naming the interaction), in one transaction; with
    /// `expected_version`, only at that version.
    async fn delete_interaction(
        &self,
        id: &str,
        expected_version: Option<i64>,
        by: &Erasing,
    ) -> Result<Delete, StoreError>;
}
