//! The session use cases: create, get, list, apply a change (conditional on a version), delete,
//! the decision (optionally explained) and the event log; plus the framework templates sessions
//! are made from. The service owns the clock, the decision ids and the caches, and returns domain
//! values and [`AppError`]s; front ends (HTTP, CLI) map them.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::Duration;

use tracing::Instrument;

use super::cache::{Entry, Explain, SessionCache, SinceCheckpoint};
use super::clock::{Clock, SystemClock};
use super::describe::{Names, Scores, describe};
use super::error::AppError;
use super::live::{Live, Notice};
use super::rejection::Rejection;
use super::session::{
    Change, Event, FrameworkDef, Session, SessionDecision, SessionMeta, Template,
};
use super::store::{
    Append, Commit, Delete, Erasing, ErasureRecord, EventWindow, FrameworkRecord, IdempotencyKey,
    Insert, ListCursor, LogEntry, LogFilter, PastDecision, Remember, Remembered, SessionFilter,
    SessionRecord, SessionStore, SessionSummaryRecord, StoredResponse,
};
use super::work::{Cost, WorkLimits, Workers};
use crate::explain::{ExplainOptions, Explanation, explain_decision};

mod interactions;
pub mod membership;
pub mod rules;

pub use interactions::{InteractionState, NewFeature, ResolvedInteraction};
pub use membership::Membership;
pub use rules::{DirectChange, SessionLimits};

/// How long a change set is re-resolved after losing races it did not ask to detect (no
/// precondition) before the service gives up (`contended`). Within one process the write lock
/// makes changes take turns; another process (a replica) with a queue of its own can win many
/// races in a row, so the bound is a time, not a count (16 attempts refused ~1% of the changes of
/// 8 writers on one session across two replicas).
const CONTENDED_AFTER: std::time::Duration = std::time::Duration::from_secs(5);

/// Tracks the races a change set lost: a short, varying pause after the second loss, so two
/// processes do not keep colliding in step, and the end of the budget.
struct Retries {
    start: std::time::Instant,
    lost: u32,
}

impl Retries {
    fn new() -> Self {
        Self {
            start: std::time::Instant::now(),
            lost: 0,
        }
    }

    /// After a lost race: false once [`CONTENDED_AFTER`] has passed, else true after the pause.
    async fn again(&mut self) -> bool {
        self.lost += 1;
        if self.start.elapsed() >= CONTENDED_AFTER {
            return false;
        }
        if self.lost >= 2 {
            // 0 to 4 ms, from the clock's low bits (no randomness source needed for this).
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos());
            tokio::time::sleep(std::time::Duration::from_micros(u64::from(nanos % 4_000))).await;
        }
        true
    }
}

/// A change set resolved by the edge against the session it applies to.
pub struct Resolved {
    /// What is recorded in the event log.
    pub change: Change,
    /// Who made the change.
    pub actor: Option<String>,
    /// Whom the actor acted for (see [`Event::on_behalf_of`]).
    pub on_behalf_of: Option<String>,
    /// The session after the change.
    pub next: Session,
}

impl Resolved {
    /// Attributes the change to an authenticated caller: `name` becomes the actor, and the actor
    /// the request named is kept as whom it acted for.
    pub fn by(mut self, name: Option<&str>) -> Self {
        if let Some(name) = name {
            self.on_behalf_of = self.actor.take();
            self.actor = Some(name.to_string());
        }
        self
    }
}

/// A session's decision with every active argument's strength, and the explanation asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct DecisionResult {
    pub version: i64,
    pub decision: SessionDecision,
    /// σ of every active argument, options included.
    pub strengths: BTreeMap<String, f64>,
    pub explanation: Option<Explanation>,
}

/// A condition on the session's current version (`If-Match`).
pub type Precondition<'a> = &'a (dyn Fn(i64) -> bool + Send + Sync);

/// Stripes of the per-session write locks (a session's stripe is a hash of its id).
const WRITE_STRIPES: usize = 1024;

/// At most this many events follow a session's checkpoint: loading a session replays at most
/// this many changes (each copies the session's state vectors, a memcpy of ~10 bytes per argument:
/// ~0.1 s for 1024 events on a 90,000-argument session, paid only when a session is not cached).
pub const MAX_REPLAY: u32 = 1024;

/// A change that adds arguments or relations weighs, beside its items, this fraction of the
/// session: replaying it rebuilds the framework (work of the session's size), so at most this many
/// additions follow a checkpoint.
const ADDITIONS_PER_CHECKPOINT: u64 = 16;

/// How long a response stays remembered under its idempotency key, by default.
pub const DEFAULT_IDEMPOTENCY_TTL: Duration = Duration::from_secs(24 * 60 * 60);

/// What replaying `change` (which made `next`) costs, in the unit of [`Session::weight`].
fn replay_weight(change: &Change, next: &Session) -> u64 {
    let adds = change.add_arguments.as_ref().is_some_and(|a| !a.is_empty())
        || change.add_relations.as_ref().is_some_and(|r| !r.is_empty());
    change.weight()
        + if adds {
            next.weight() / ADDITIONS_PER_CHECKPOINT
        } else {
            0
        }
}

/// The events since the last checkpoint once `change` (which made `next`) is one of them, or
/// `None` when this change should write a checkpoint (the full snapshot) instead: when the changes
/// since the last one, this one included, weigh as much as the state itself (so checkpoint bytes
/// per change stay within the change's own size, amortised), or when [`MAX_REPLAY`] events would
/// otherwise follow it.
fn after(since: SinceCheckpoint, change: &Change, next: &Session) -> Option<SinceCheckpoint> {
    let next_since = SinceCheckpoint {
        events: since.events + 1,
        weight: since.weight + replay_weight(change, next),
    };
    (next_since.events < MAX_REPLAY && next_since.weight < next.weight()).then_some(next_since)
}

/// Set once a request's change has been handed to the store: from then on the change may be
/// committed whatever happens to the request, so the front end must wait for its real outcome
/// instead of abandoning it (a timeout answered then would be a lie).
#[derive(Clone, Debug, Default)]
pub struct Committing(Arc<AtomicBool>);

impl Committing {
    pub fn mark(&self) {
        self.0.store(true, Ordering::Release);
    }

    pub fn is_marked(&self) -> bool {
        self.0.load(Ordering::Acquire)
    }
}

/// A write made with an idempotency key: what the service needs to remember its response to
/// a `T` (a session [`Entry`], a [`FrameworkRecord`]).
pub struct Idempotent<'a, T = Entry> {
    pub key: IdempotencyKey,
    /// Hex SHA-256 of the request; a retry must match it.
    pub fingerprint: String,
    /// The response to a successful outcome, rendered before the commit so it is stored with it.
    pub respond: &'a (dyn Fn(&T) -> StoredResponse + Send + Sync),
}

/// How a write is made (all optional).
pub struct Write<'a, T = Entry> {
    pub idempotent: Option<Idempotent<'a, T>>,
    /// Marked when the change is handed to the store.
    pub committing: Option<Committing>,
}

impl<T> Default for Write<'_, T> {
    fn default() -> Self {
        Self {
            idempotent: None,
            committing: None,
        }
    }
}

/// The outcome of a write.
#[derive(Debug)]
pub enum Outcome<T = Arc<Entry>> {
    Done(T),
    /// The key's response remembered by an earlier request with it (nothing was written).
    Replayed(Remembered),
}

/// How an idempotent request starts.
pub enum Begin<'a> {
    /// An earlier request with the key and the same fingerprint: answer its response.
    Replay(Remembered),
    /// The key is this request's until the claim is dropped.
    Claimed(Claim<'a>),
}

/// A key held by a request in flight (in this process); released on drop.
pub struct Claim<'a> {
    keys: &'a Mutex<HashSet<IdempotencyKey>>,
    key: IdempotencyKey,
}

impl Drop for Claim<'_> {
    fn drop(&mut self) {
        self.keys
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&self.key);
    }
}

/// The application service over one store.
pub struct Service {
    store: Arc<dyn SessionStore>,
    clock: Arc<dyn Clock>,
    /// Compiled templates: frameworks never change once created.
    templates: RwLock<HashMap<String, Arc<Template>>>,
    sessions: Arc<SessionCache>,
    /// Changes of one session in this process take turns (read, resolve, append), so they chain
    /// instead of racing for the same version; different sessions still share group commits.
    writers: Vec<tokio::sync::Mutex<()>>,
    /// Where computations run (see [`super::work`]).
    work: Workers,
    /// Notices of accepted changes, for live streams.
    live: Live,
    /// How long responses stay remembered under their idempotency keys.
    idempotency_ttl: Duration,
    /// Idempotency keys of requests in flight in this process.
    claimed: Mutex<HashSet<IdempotencyKey>>,
    /// Growth limits of sessions and the session cap (the rule chain's numbers).
    limits: SessionLimits,
}

use super::compute::explain_cost;

/// Sessions up to this many arguments plus relations are decided on the request's own task.
const INLINE_EVALUATION_SIZE: usize = 500;

impl Service {
    /// `cache` = sessions kept compiled in memory (0 = none).
    pub fn new(store: Arc<dyn SessionStore>, cache: usize) -> Self {
        Self::with_clock(store, cache, Arc::new(SystemClock))
    }

    pub fn with_clock(store: Arc<dyn SessionStore>, cache: usize, clock: Arc<dyn Clock>) -> Self {
        let live = Live::default();
        // Other processes' commits (a shared database) wake this process's streams too.
        let feed = live.sender();
        store.follow(Arc::new(move |id: &str, version| {
            let _ = feed.send(Notice {
                session_id: id.into(),
                version,
            });
        }));
        Self {
            store,
            clock,
            templates: RwLock::new(HashMap::new()),
            sessions: Arc::new(SessionCache::new(cache)),
            writers: (0..WRITE_STRIPES)
                .map(|_| tokio::sync::Mutex::new(()))
                .collect(),
            work: Workers::new(WorkLimits::default()),
            live,
            idempotency_ttl: DEFAULT_IDEMPOTENCY_TTL,
            claimed: Mutex::new(HashSet::new()),
            limits: SessionLimits::default(),
        }
    }

    /// Sets the growth limits of sessions and the session cap.
    pub fn with_session_limits(mut self, limits: SessionLimits) -> Self {
        self.limits = limits;
        self
    }

    /// The growth limits and the session cap in force.
    pub fn session_limits(&self) -> &SessionLimits {
        &self.limits
    }

    /// Sets how long responses stay remembered under their idempotency keys.
    pub fn with_idempotency_ttl(mut self, ttl: Duration) -> Self {
        self.idempotency_ttl = ttl;
        self
    }

    /// Records created before this instant (ms since the epoch) have expired.
    fn expired_before_ms(&self, now_ms: i64) -> i64 {
        let ttl = i64::try_from(self.idempotency_ttl.as_millis()).unwrap_or(i64::MAX);
        now_ms.saturating_sub(ttl)
    }

    /// Starts a request made with an idempotency key: [`AppError::KeyInFlight`] while another
    /// request with it runs here, the remembered response when an earlier one with the same
    /// fingerprint succeeded, [`AppError::KeyReused`] when that one was another request, and a
    /// claim on the key otherwise.
    pub async fn begin_idempotent(
        &self,
        key: &IdempotencyKey,
        fingerprint: &str,
    ) -> Result<Begin<'_>, AppError> {
        let claim = {
            let mut claimed = self.claimed.lock().unwrap_or_else(|e| e.into_inner());
            if !claimed.insert(key.clone()) {
                return Err(AppError::KeyInFlight);
            }
            Claim {
                keys: &self.claimed,
                key: key.clone(),
            }
        };
        match self.recall(key, fingerprint).await? {
            Some(record) => Ok(Begin::Replay(record)),
            None => Ok(Begin::Claimed(claim)),
        }
    }

    /// The live response remembered under `key`, if the request matches its fingerprint.
    async fn recall(
        &self,
        key: &IdempotencyKey,
        fingerprint: &str,
    ) -> Result<Option<Remembered>, AppError> {
        let before = self.expired_before_ms(self.clock.now().ms);
        match self.store.recall(key, before).await? {
            Some(r) if r.fingerprint != fingerprint => Err(AppError::KeyReused),
            other => Ok(other),
        }
    }

    /// Marks the request as committing (from here on its write goes to the store and runs to its
    /// end) and makes the record to store with the outcome, which is about `session`.
    fn hand_over<T>(
        &self,
        write: &Write<'_, T>,
        value: &T,
        session: Option<&str>,
        now_ms: i64,
    ) -> Option<Remember> {
        if let Some(c) = &write.committing {
            c.mark();
        }
        write
            .idempotent
            .as_ref()
            .map(|i| self.remember(i, value, session, now_ms))
    }

    /// The record to store with a write's outcome.
    fn remember<T>(
        &self,
        idempotent: &Idempotent<'_, T>,
        entry: &T,
        session: Option<&str>,
        now_ms: i64,
    ) -> Remember {
        Remember {
            record: Remembered {
                key: idempotent.key.clone(),
                fingerprint: idempotent.fingerprint.clone(),
                response: (idempotent.respond)(entry),
                created_ms: now_ms,
            },
            expired_before_ms: self.expired_before_ms(now_ms),
            session: session.map(str::to_string),
        }
    }

    /// The decision of a resolved change: inline for a ward-sized session (a linear pass of a
    /// microsecond or so), off the async workers for a large one.
    async fn decide(
        &self,
        resolved: Resolved,
    ) -> Result<(Resolved, crate::mup::Decision), AppError> {
        let qbaf = resolved.next.framework().qbaf();
        if qbaf.len() + qbaf.relations().len() <= INLINE_EVALUATION_SIZE {
            let decision = resolved.next.evaluate().decision;
            return Ok((resolved, decision));
        }
        let decided = self.work.run(Cost::Light, move || {
            let decision = resolved.next.evaluate().decision;
            (resolved, decision)
        });
        Ok(decided.await?)
    }

    /// Replaces the default heavy-work pool, queue and deadline.
    pub fn with_work_limits(mut self, limits: WorkLimits) -> Self {
        self.work = Workers::new(limits);
        self
    }

    /// Runs computations off the async workers, bounded (see [`super::work`]).
    pub fn workers(&self) -> &Workers {
        &self.work
    }

    /// Notices of accepted changes (see [`super::live`]).
    pub fn live(&self) -> &Live {
        &self.live
    }

    /// Bounds the session cache by estimated bytes (`--session-cache-bytes`) as well as by count.
    pub fn with_cache_bytes(mut self, bytes: usize) -> Self {
        self.sessions = Arc::new(SessionCache::with_budget(self.sessions.capacity(), bytes));
        self
    }

    /// Sessions cached and their estimated bytes (memoised results included).
    pub fn cache_usage(&self) -> (usize, usize) {
        (self.sessions.len(), self.sessions.bytes())
    }

    fn writer(&self, id: &str) -> &tokio::sync::Mutex<()> {
        &self.writers[self.stripe(id)]
    }

    /// The stripe of `id`'s write lock.
    fn stripe(&self, id: &str) -> usize {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        id.hash(&mut h);
        (h.finish() as usize) % self.writers.len()
    }

    pub fn store(&self) -> &dyn SessionStore {
        self.store.as_ref()
    }

    fn decision_id() -> String {
        uuid::Uuid::now_v7().to_string()
    }

    // --- frameworks -------------------------------------------------------------------------

    /// Makes sure the built-in frameworks exist (on every start).
    pub async fn ensure_frameworks(&self, defs: Vec<FrameworkDef>) -> Result<(), AppError> {
        let created_at = self.clock.now().text;
        let records: Vec<FrameworkRecord> = defs
            .into_iter()
            .map(|def| FrameworkRecord {
                def,
                builtin: true,
                created_at: created_at.clone(),
            })
            .collect();
        self.store.ensure_frameworks(&records).await?;
        // A database where a client made a framework under a built-in's id before it shipped
        // keeps the client's (stored data is never rewritten): say so once at start.
        for record in &records {
            let id = &record.def.id;
            if let Some(stored) = self.store.framework(id).await?
                && !stored.builtin
            {
                tracing::warn!(
                    framework = %id,
                    "a framework created through the API holds the id of a built-in; it is kept, \
                     and the built-in is not installed"
                );
            }
        }
        Ok(())
    }

    /// Stores a validated template; [`AppError::Exists`] when the id is taken.
    pub async fn create_framework(&self, template: Template) -> Result<FrameworkRecord, AppError> {
        match self
            .create_framework_with(template, Write::default())
            .await?
        {
            Outcome::Done(record) => Ok(record),
            // Only a write with an idempotency key can be a replay.
            Outcome::Replayed(_) => Err(AppError::KeyReused),
        }
    }

    /// [`Service::create_framework`], made as `write` says.
    pub async fn create_framework_with(
        &self,
        template: Template,
        write: Write<'_, FrameworkRecord>,
    ) -> Result<Outcome<FrameworkRecord>, AppError> {
        let now = self.clock.now();
        let record = FrameworkRecord {
            def: template.def.clone(),
            builtin: false,
            created_at: now.text,
        };
        let remember = self.hand_over(&write, &record, None, now.ms);
        let (store, stored) = (self.store.clone(), record.clone());
        let outcome = tokio::spawn(
            async move { store.insert_framework(&stored, remember.as_ref()).await }
                .instrument(tracing::Span::current()),
        )
        .await
        .map_err(AppError::Task)??;
        match (outcome, &write.idempotent) {
            (Insert::Done, _) => {
                self.write_templates()
                    .insert(template.def.id.clone(), Arc::new(template));
                Ok(Outcome::Done(record))
            }
            (Insert::Duplicate, Some(i)) => self.replayed(i).await,
            (Insert::Exists | Insert::Duplicate, _) => Err(AppError::Exists(record.def.id)),
        }
    }

    pub async fn framework(&self, id: &str) -> Result<FrameworkRecord, AppError> {
        self.store
            .framework(id)
            .await?
            .ok_or_else(|| AppError::NotFound {
                what: "framework",
                id: id.to_string(),
            })
    }

    pub async fn frameworks(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, AppError> {
        Ok(self.store.frameworks(after, limit).await?)
    }

    /// The compiled framework `id`, or `None` when there is none.
    pub async fn template(&self, id: &str) -> Result<Option<Arc<Template>>, AppError> {
        if let Some(t) = self.read_templates().get(id) {
            return Ok(Some(t.clone()));
        }
        let Some(record) = self.store.framework(id).await? else {
            return Ok(None);
        };
        let template =
            Arc::new(
                Template::compile(record.def).map_err(|source| AppError::Compile {
                    id: id.to_string(),
                    source,
                })?,
            );
        self.write_templates()
            .insert(id.to_string(), template.clone());
        Ok(Some(template))
    }

    fn read_templates(&self) -> std::sync::RwLockReadGuard<'_, HashMap<String, Arc<Template>>> {
        self.templates.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write_templates(&self) -> std::sync::RwLockWriteGuard<'_, HashMap<String, Arc<Template>>> {
        self.templates.write().unwrap_or_else(|e| e.into_inner())
    }

    // --- sessions ---------------------------------------------------------------------------

    /// Starts a session of `template` in the resolved initial state; recorded as version 1.
    pub async fn create(
        &self,
        template: &Template,
        resolved: Resolved,
    ) -> Result<Arc<Entry>, AppError> {
        match self
            .create_with(template, resolved, Write::default())
            .await?
        {
            Outcome::Done(entry) => Ok(entry),
            // Only a write with an idempotency key can be a replay.
            Outcome::Replayed(_) => Err(AppError::KeyReused),
        }
    }

    /// [`Service::create`], made as `write` says. Once handed to the store, the creation runs to
    /// its end even if the caller goes away.
    pub async fn create_with(
        &self,
        template: &Template,
        resolved: Resolved,
        write: Write<'_>,
    ) -> Result<Outcome, AppError> {
        self.check_session_cap(1).await?;
        let now = self.clock.now();
        let (record, event, entry) = self.new_session(template, resolved, &now).await?;
        let remember = self.hand_over(&write, &entry, Some(&entry.meta.id), now.ms);
        let (store, cache, done) = (self.store.clone(), self.sessions.clone(), entry.clone());
        let live = self.live.sender();
        let outcome = tokio::spawn(
            async move {
                let outcome = store.create(&record, &event, remember.as_ref()).await;
                if let Ok(Append::Done) = outcome {
                    let _ = live.send(Notice {
                        session_id: done.meta.id.as_str().into(),
                        version: done.meta.version,
                    });
                    cache.put(done);
                }
                outcome
            }
            .instrument(tracing::Span::current()),
        )
        .await
        .map_err(AppError::Task)??;
        match (outcome, write.idempotent) {
            (Append::Duplicate, Some(i)) => self.replayed(&i).await,
            _ => Ok(Outcome::Done(entry)),
        }
    }

    /// A new session of `template` in the resolved state at `now`: what its creation stores
    /// (the record and the creation event) and its cache entry.
    async fn new_session(
        &self,
        template: &Template,
        resolved: Resolved,
        now: &super::clock::Timestamp,
    ) -> Result<(SessionRecord, Event, Arc<Entry>), AppError> {
        let (resolved, decision) = self.decide(resolved).await?;
        let decision = SessionDecision {
            decision_id: Self::decision_id(),
            decision,
        };
        let meta = SessionMeta {
            id: uuid::Uuid::now_v7().to_string(),
            framework: template.id().to_string(),
            version: 1,
            created_at: now.text.clone(),
            created_ms: now.ms,
            updated_at: now.text.clone(),
            updated_ms: now.ms,
        };
        let record = SessionRecord {
            meta: meta.clone(),
            snapshot: resolved.next.snapshot(),
            since: Vec::new(),
            decision: decision.clone(),
        };
        let event = Event {
            version: 1,
            time: now.text.clone(),
            actor: resolved.actor,
            on_behalf_of: resolved.on_behalf_of,
            change: resolved.change,
            decision: decision.clone(),
        };
        let entry = Arc::new(Entry::new(meta, Arc::new(resolved.next), decision));
        Ok((record, event, entry))
    }

    /// The answer to a write whose key another request committed first.
    async fn replayed<T, D>(&self, idempotent: &Idempotent<'_, T>) -> Result<Outcome<D>, AppError> {
        match self
            .recall(&idempotent.key, &idempotent.fingerprint)
            .await?
        {
            Some(record) => Ok(Outcome::Replayed(record)),
            // It expired in between: the key is free, but this request was not applied.
            None => Err(AppError::KeyInFlight),
        }
    }

    /// A session at its current version.
    pub async fn get(&self, id: &str) -> Result<Arc<Entry>, AppError> {
        if let Some(entry) = self.sessions.get(id) {
            // A shared database may have moved on without this process: ask for the version.
            if self.store.exclusive() || self.store.version(id).await? == Some(entry.meta.version) {
                return Ok(entry);
            }
        }
        let ticket = self.sessions.ticket();
        let record = self.store.load(id).await?.ok_or_else(|| not_found(id))?;
        let template = self
            .template(&record.meta.framework)
            .await?
            .ok_or_else(|| AppError::MissingFramework(record.meta.framework.clone()))?;
        // The last checkpoint, then the events after it: the same pure `apply` that made them.
        // Up to a thousand replayed events of a large session take milliseconds: off the async
        // workers, under the request's deadline.
        let owned_id = id.to_string();
        let replayed = self
            .work
            .run(Cost::Light, move || {
                let restore = |source| AppError::Restore {
                    id: owned_id.clone(),
                    source,
                };
                let mut session = Session::restore(&template, &record.snapshot).map_err(restore)?;
                let mut since = SinceCheckpoint::default();
                for change in &record.since {
                    session = session.apply(change).map_err(restore)?;
                    since.events += 1;
                    since.weight += replay_weight(change, &session);
                }
                Ok::<_, AppError>((record.meta, record.decision, session, since))
            })
            .await??;
        let (meta, decision, session, since) = replayed;
        let entry = Arc::new(Entry::new(meta, Arc::new(session), decision).with_since(since));
        self.sessions.fill(ticket, entry.clone());
        Ok(entry)
    }

    /// Applies one change set atomically and records it as one event. `resolve` turns the request
    /// into a [`Resolved`] change against the current session. Changes of one session made through
    /// this process take turns; one that still loses the race to another process is resolved again
    /// against the new version (unless `precondition` is given: then that race is
    /// [`AppError::Stale`]).
    pub async fn apply(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        resolve: impl Fn(&Session) -> Result<Resolved, Rejection>,
    ) -> Result<Arc<Entry>, AppError> {
        match self
            .apply_with(id, precondition, resolve, Write::default())
            .await?
        {
            Outcome::Done(entry) => Ok(entry),
            // Only a write with an idempotency key can be a replay.
            Outcome::Replayed(_) => Err(AppError::KeyReused),
        }
    }

    /// [`Service::apply`], made as `write` says. Once a change is handed to the store, its commit
    /// and the cache update run to their end even if the caller goes away.
    pub async fn apply_with(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        resolve: impl Fn(&Session) -> Result<Resolved, Rejection>,
        write: Write<'_>,
    ) -> Result<Outcome, AppError> {
        let _turn = self.writer(id).lock().await;
        let mut retries = Retries::new();
        loop {
            let current = self.get(id).await?;
            let version = current.meta.version;
            if let Some(allows) = precondition
                && !allows(version)
            {
                return Err(AppError::Stale { current: version });
            }
            let resolved = resolve(&current.session)?;
            let now = self.clock.now();
            let (entry, mut commit) = self.next_version(&current, resolved, &now).await?;
            commit.remember = self.hand_over(&write, &entry, Some(id), now.ms);
            let (store, cache, done) = (self.store.clone(), self.sessions.clone(), entry.clone());
            let key = id.to_string();
            let live = self.live.sender();
            let outcome = tokio::spawn(
                async move {
                    let outcome = store.append(&key, version, commit).await;
                    match outcome {
                        Ok(Append::Done) => {
                            let _ = live.send(Notice {
                                session_id: key.as_str().into(),
                                version: done.meta.version,
                            });
                            cache.put(done);
                        }
                        Ok(Append::Stale { .. } | Append::NotFound) => cache.remove(&key),
                        _ => {}
                    }
                    outcome
                }
                .instrument(tracing::Span::current()),
            )
            .await
            .map_err(AppError::Task)??;
            match outcome {
                Append::Done => return Ok(Outcome::Done(entry)),
                Append::Duplicate => match &write.idempotent {
                    Some(i) => return self.replayed(i).await,
                    None => return Err(AppError::KeyReused),
                },
                Append::Stale { current } => {
                    if precondition.is_some() {
                        return Err(AppError::Stale { current });
                    }
                }
                Append::NotFound => return Err(not_found(id)),
            }
            if !retries.again().await {
                return Err(AppError::Contended {
                    what: "session",
                    id: id.to_string(),
                });
            }
        }
    }

    /// The entry and the commit (without a remembered response) of `resolved` applied to
    /// `current` at `now`: version + 1, a new decision, a checkpoint when one is due.
    async fn next_version(
        &self,
        current: &Entry,
        resolved: Resolved,
        now: &super::clock::Timestamp,
    ) -> Result<(Arc<Entry>, Commit), AppError> {
        let version = current.meta.version;
        let (resolved, decision) = self.decide(resolved).await?;
        let decision = SessionDecision {
            decision_id: Self::decision_id(),
            decision,
        };
        let since = after(current.since, &resolved.change, &resolved.next);
        let checkpoint = since.is_none();
        let since = since.unwrap_or_default();
        let meta = SessionMeta {
            version: version + 1,
            updated_at: now.text.clone(),
            updated_ms: now.ms,
            ..current.meta.clone()
        };
        // The list shows labels and preferences from columns of their own: rewritten only
        // when the change touches them.
        let labels = resolved
            .change
            .labels
            .as_ref()
            .is_some_and(|l| !l.is_empty())
            .then(|| resolved.next.labels().clone());
        let preferences = resolved
            .change
            .preferences
            .as_ref()
            .is_some_and(|p| !p.is_empty())
            .then(|| resolved.next.preferences());
        let entry =
            Arc::new(Entry::new(meta, Arc::new(resolved.next), decision.clone()).with_since(since));
        let commit = Commit {
            checkpoint: checkpoint.then(|| entry.session.snapshot()),
            updated_at: now.text.clone(),
            updated_ms: now.ms,
            labels,
            preferences,
            event: Event {
                version: version + 1,
                time: now.text.clone(),
                actor: resolved.actor,
                on_behalf_of: resolved.on_behalf_of,
                change: resolved.change,
                decision,
            },
            remember: None,
        };
        Ok((entry, commit))
    }

    /// Deletes a session and its event log; with a precondition, only at a version it allows.
    pub async fn delete(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
    ) -> Result<(), AppError> {
        self.delete_by(id, precondition, None, None).await
    }

    /// [`Service::delete`], recording who erased the session (`actor`, and whom they acted for)
    /// in the erasure record written with the deletion.
    pub async fn delete_by(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        actor: Option<String>,
        on_behalf_of: Option<String>,
    ) -> Result<(), AppError> {
        if let Some(m) = self.membership(id).await? {
            return Err(AppError::Rejected(m.erasure_refused()));
        }
        let expected = match precondition {
            None => None,
            Some(allows) => {
                let version = self.store.version(id).await?.ok_or_else(|| not_found(id))?;
                if !allows(version) {
                    return Err(AppError::Stale { current: version });
                }
                Some(version)
            }
        };
        let by = Erasing {
            actor,
            on_behalf_of,
            at: self.clock.now().text,
        };
        let outcome = self.store.delete(id, expected, &by).await?;
        self.sessions.remove(id);
        match outcome {
            Delete::Done => {
                self.live.publish_erased(id);
                Ok(())
            }
            Delete::Stale { current } => Err(AppError::Stale { current }),
            Delete::NotFound => Err(not_found(id)),
        }
    }

    /// How many sessions the store holds (for `--max-sessions`).
    pub async fn session_count(&self) -> Result<u64, AppError> {
        Ok(self.store.count().await?)
    }

    /// Refuses creating `new` sessions beyond `--max-sessions`.
    pub(crate) async fn check_session_cap(&self, new: u64) -> Result<(), AppError> {
        if let Some(max) = self.limits.max_sessions
            && self.session_count().await?.saturating_add(new) > max
        {
            return Err(SessionLimits::too_many_sessions(max).into());
        }
        Ok(())
    }

    /// Applies a direct change of the session `id` (a `PATCH`) through the rule chain
    /// ([`rules::direct`]), made as `write` says; `by` is the caller's name (the actor, with API
    /// keys on).
    pub async fn change(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        change: &dyn DirectChange,
        by: Option<&str>,
        write: Write<'_>,
    ) -> Result<Outcome, AppError> {
        let membership = self.membership(id).await?;
        let limits = self.limits;
        self.apply_with(
            id,
            precondition,
            |session| {
                rules::direct(session, change, membership.as_ref(), &limits).map(|r| r.by(by))
            },
            write,
        )
        .await
    }

    /// What a direct change of `id` would lead to, through the same rule chain as
    /// [`Service::change`], without writing anything: `render(current, next, version)` runs on a
    /// worker (light for ward-sized sessions, the heavy-work queue beyond, as an explained
    /// decision read).
    pub async fn what_if<R: Send + 'static>(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        change: &dyn DirectChange,
        render: impl FnOnce(&Session, &Session, i64) -> R + Send + 'static,
    ) -> Result<R, AppError> {
        let entry = self.get(id).await?;
        let version = entry.meta.version;
        if let Some(allows) = precondition
            && !allows(version)
        {
            return Err(AppError::Stale { current: version });
        }
        let membership = self.membership(id).await?;
        let resolved = rules::direct(&entry.session, change, membership.as_ref(), &self.limits)?;
        let relations = resolved.next.framework().qbaf().relations().len();
        let cost = explain_cost(Explain::Relations, relations);
        Ok(self
            .work
            .run(cost, move || {
                render(&entry.session, &resolved.next, version)
            })
            .await?)
    }

    /// Erasure records newest first, strictly before the record `before`.
    pub async fn erasures(
        &self,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<ErasureRecord>, AppError> {
        Ok(self.store.erasures(before, limit).await?)
    }

    /// Sessions matching `filter`, newest first in its order.
    pub async fn list(
        &self,
        filter: &SessionFilter,
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<SessionSummaryRecord>, AppError> {
        Ok(self.store.list(filter, after, limit).await?)
    }

    /// A session's events in ascending version after `after_version`.
    pub async fn events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Vec<Event>, AppError> {
        let window = EventWindow {
            after: after_version,
            ..EventWindow::default()
        };
        self.events_in(id, window, limit).await
    }

    /// A session's events in `window`, at most `limit`.
    pub async fn events_in(
        &self,
        id: &str,
        window: EventWindow,
        limit: u32,
    ) -> Result<Vec<Event>, AppError> {
        self.store
            .events_in(id, window, limit)
            .await?
            .ok_or_else(|| not_found(id))
    }

    /// [`Service::events_in`], each event with its line in words ([`super::describe`]): labels
    /// from the session's framework and the arguments it added, and the base scores before each
    /// change. Those come from the log: when the page changes a base score, the changes before
    /// the page are folded too (reading the log's earlier change documents).
    pub async fn described_events(
        &self,
        id: &str,
        window: EventWindow,
        limit: u32,
    ) -> Result<Vec<(Event, String)>, AppError> {
        let entry = self.get(id).await?;
        let events = self.events_in(id, window, limit).await?;
        self.describe(&entry, events).await
    }

    /// Each of `events` (of the session of `entry`) with its line in words.
    async fn describe(
        &self,
        entry: &Entry,
        events: Vec<Event>,
    ) -> Result<Vec<(Event, String)>, AppError> {
        let id = entry.meta.id.as_str();
        let template = self
            .template(&entry.meta.framework)
            .await?
            .ok_or_else(|| AppError::MissingFramework(entry.meta.framework.clone()))?;
        let names = Names::new(&template.def, entry.session.added_arguments());
        let mut scores = Scores::new(&names);
        let first = events.iter().map(|e| e.version).min().unwrap_or(0);
        let scored = events.iter().any(|e| e.change.base_scores.is_some());
        if scored && first > 1 {
            let mut after = 0;
            loop {
                let earlier = EventWindow {
                    after,
                    before: Some(first),
                    descending: false,
                };
                let page = self.events_in(id, earlier, 1000).await?;
                for e in &page {
                    scores.apply(&e.change);
                }
                match page.last() {
                    Some(last) if page.len() == 1000 => after = last.version,
                    _ => break,
                }
            }
        }
        let mut order: Vec<usize> = (0..events.len()).collect();
        order.sort_by_key(|&i| events[i].version);
        let mut lines = vec![String::new(); events.len()];
        for i in order {
            lines[i] = describe(&events[i], &names, &scores);
            scores.apply(&events[i].change);
        }
        Ok(events.into_iter().zip(lines).collect())
    }

    /// The last number of the whole log's sequence (where a ward's stream starts by default).
    pub async fn last_seq(&self) -> Result<i64, AppError> {
        Ok(self.store.last_seq().await?)
    }

    /// The whole log's entries matching `filter` after `after` in sequence order, at most
    /// `limit`, each change with its line in words (as [`Service::described_events`]), and the
    /// sequence number read up to (`after` when nothing was). A change of a session erased
    /// since the read is left out: its erasure follows in the sequence.
    pub async fn described_log(
        &self,
        after: i64,
        filter: &LogFilter,
        limit: u32,
    ) -> Result<(Vec<(LogEntry, Option<String>)>, i64), AppError> {
        let entries = self.store.log_after(after, filter, limit).await?;
        let read = entries.last().map_or(after, LogEntry::seq);
        let mut out = Vec::with_capacity(entries.len());
        let mut rest = entries.into_iter().peekable();
        while let Some(entry) = rest.next() {
            let LogEntry::Change { session_id, .. } = &entry else {
                out.push((entry, None));
                continue;
            };
            // Consecutive versions of one session are described together (one read of its
            // state and of the base scores before them); a gap (a filter left versions out)
            // starts a new run, so every line folds exactly the changes before it.
            let session_id = session_id.clone();
            let mut last = entry_version(&entry);
            let mut run = vec![entry];
            while let Some(next) = rest.peek() {
                match next {
                    LogEntry::Change {
                        session_id: s,
                        event,
                        ..
                    } if *s == session_id && event.version == last + 1 => {
                        last = event.version;
                        run.extend(rest.next());
                    }
                    _ => break,
                }
            }
            let session = match self.get(&session_id).await {
                Ok(session) => session,
                Err(AppError::NotFound { .. }) => continue,
                Err(e) => return Err(e),
            };
            let mut heads = Vec::with_capacity(run.len());
            let mut events = Vec::with_capacity(run.len());
            for entry in run {
                if let LogEntry::Change {
                    seq,
                    session_id,
                    framework,
                    event,
                } = entry
                {
                    heads.push((seq, session_id, framework));
                    events.push(*event);
                }
            }
            let described = match self.describe(&session, events).await {
                Ok(described) => described,
                Err(AppError::NotFound { .. }) => continue,
                Err(e) => return Err(e),
            };
            for ((seq, session_id, framework), (event, line)) in heads.into_iter().zip(described) {
                let entry = LogEntry::Change {
                    seq,
                    session_id,
                    framework,
                    event: Box::new(event),
                };
                out.push((entry, Some(line)));
            }
        }
        Ok((out, read))
    }

    /// A past decision by its id, with its version's state rebuilt from the log (the
    /// checkpoint at or before it, or the template's initial state, and the events up to it,
    /// through the same [`Session::apply`] that made them) and explained as asked: the numbers
    /// the current-state decision gave at that version.
    pub async fn past_decision(
        &self,
        decision_id: &str,
        explain: Explain,
    ) -> Result<(PastDecision, DecisionResult), AppError> {
        self.past_decision_with(decision_id, |_| explain, |_, result| result)
            .await
    }

    /// [`Service::past_decision`] with the explanation chosen by the number of relations at that
    /// version (`explain`), passing the rebuilt session and its result through `render` on the
    /// worker that rebuilt it (e.g. to draw it).
    pub async fn past_decision_with<R: Send + 'static>(
        &self,
        decision_id: &str,
        explain: impl FnOnce(usize) -> Explain,
        render: impl FnOnce(&Session, DecisionResult) -> R + Send + 'static,
    ) -> Result<(PastDecision, R), AppError> {
        let past = self
            .store
            .past_decision(decision_id)
            .await?
            .ok_or_else(|| AppError::NotFound {
                what: "decision",
                id: decision_id.to_string(),
            })?;
        let template = self
            .template(&past.framework)
            .await?
            .ok_or_else(|| AppError::MissingFramework(past.framework.clone()))?;
        let relations = template.framework.qbaf().relations().len()
            + past
                .changes
                .iter()
                .filter_map(|c| c.add_relations.as_ref())
                .map(Vec::len)
                .sum::<usize>()
            + past.base.as_ref().map_or(0, |b| b.added_relations.len());
        let explain = explain(relations);
        let cost = explain_cost(explain, relations);
        let job = past.clone();
        let result = self
            .work
            .run(cost, move || {
                let session = rebuild(&template, &job)?;
                let result = decision_result(&session, job.version, &job.decision, explain);
                Ok::<_, AppError>(render(&session, result))
            })
            .await??;
        Ok((past, result))
    }

    /// The session at `version − 1` and at `version`, each rebuilt from the log as for a past
    /// decision, passed through `render` on a worker (a change explanation). Version 1 (the
    /// creation) is explained against the framework's initial state (nothing explicitly active,
    /// the framework's base scores and preferences). 404 when the session has no event at
    /// `version`.
    pub async fn change_at<R: Send + 'static>(
        &self,
        id: &str,
        version: i64,
        render: impl FnOnce(&Session, &Session) -> R + Send + 'static,
    ) -> Result<R, AppError> {
        let missing = || AppError::NotFound {
            what: "change at version",
            id: format!("{id}/events/{version}"),
        };
        if version < 1 {
            self.get(id).await?;
            return Err(missing());
        }
        let window = EventWindow {
            after: (version - 2).max(0),
            before: Some(version.saturating_add(1)), // a client-given number: no overflow
            descending: false,
        };
        let events = self.events_in(id, window, 2).await?;
        let wanted = if version == 1 { 1 } else { 2 };
        if events.len() != wanted || events.last().map(|e| e.version) != Some(version) {
            return Err(missing());
        }
        let mut pasts = Vec::with_capacity(2);
        for e in &events {
            let past = self
                .store
                .past_decision(&e.decision.decision_id)
                .await?
                .ok_or_else(missing)?;
            pasts.push(past);
        }
        let framework = pasts[0].framework.clone();
        let template = self
            .template(&framework)
            .await?
            .ok_or(AppError::MissingFramework(framework))?;
        let relations = template.framework.qbaf().relations().len();
        self.work
            .run(explain_cost(Explain::Relations, relations), move || {
                let after = rebuild(&template, &pasts[pasts.len() - 1])?;
                let before = match pasts.len() {
                    1 => Session::new(&template),
                    _ => rebuild(&template, &pasts[0])?,
                };
                Ok::<_, AppError>(render(&before, &after))
            })
            .await?
    }

    /// The decision of `entry`'s version, with the explanation asked for, passed through `render`
    /// (e.g. serialisation). The rendered value is memoised with the entry, so a repeated read of
    /// an unchanged session costs a lookup. Explanations run on the blocking pool: exact Shapley
    /// values are exponential in the reaching relations.
    pub async fn decision<R: Send + Sync + 'static>(
        &self,
        entry: &Arc<Entry>,
        explain: Explain,
        render: impl FnOnce(&DecisionResult) -> R,
    ) -> Result<Arc<R>, AppError> {
        if let Some(done) = entry.memo::<R>(explain) {
            return Ok(done);
        }
        let result = if explain == Explain::None {
            entry_result(entry, explain)
        } else {
            let relations = entry.session.framework().qbaf().relations().len();
            let cost = explain_cost(explain, relations);
            let entry = entry.clone();
            self.work
                .run(cost, move || entry_result(&entry, explain))
                .await?
        };
        let rendered = Arc::new(render(&result));
        entry.remember(explain, rendered.clone());
        Ok(rendered)
    }
    /// Like [`Service::decision`], with `render` given the session too and run on the worker
    /// that computed the explanation (a drawing of a large session is work of its size, kept off
    /// the async workers); memoised with the entry in the same way.
    pub async fn decision_drawn<R: Send + Sync + 'static>(
        &self,
        entry: &Arc<Entry>,
        explain: Explain,
        render: impl FnOnce(&Session, &DecisionResult) -> R + Send + 'static,
    ) -> Result<Arc<R>, AppError> {
        if let Some(done) = entry.memo::<R>(explain) {
            return Ok(done);
        }
        let relations = entry.session.framework().qbaf().relations().len();
        let cost = explain_cost(explain, relations);
        let job = entry.clone();
        let rendered = self
            .work
            .run(cost, move || {
                Arc::new(render(&job.session, &entry_result(&job, explain)))
            })
            .await?;
        entry.remember(explain, rendered.clone());
        Ok(rendered)
    }
}

/// The session of a past decision's version: its base (checkpoint or the template's initial
/// state) and the changes after it, through the same [`Session::apply`] that made them.
fn rebuild(template: &Template, past: &PastDecision) -> Result<Session, AppError> {
    let restore = |source| AppError::Restore {
        id: past.session_id.clone(),
        source,
    };
    let mut session = match &past.base {
        Some(snapshot) => Session::restore(template, snapshot).map_err(restore)?,
        None => Session::new(template),
    };
    for change in &past.changes {
        session = session.apply(change).map_err(restore)?;
    }
    Ok(session)
}

/// The session version of a change entry (0 for an erasure).
fn entry_version(entry: &LogEntry) -> i64 {
    match entry {
        LogEntry::Change { event, .. } => event.version,
        LogEntry::Erased { .. } => 0,
    }
}

fn not_found(id: &str) -> AppError {
    AppError::NotFound {
        what: "session",
        id: id.to_string(),
    }
}

fn entry_result(entry: &Entry, explain: Explain) -> DecisionResult {
    decision_result(&entry.session, entry.meta.version, &entry.decision, explain)
}

/// The decision of `session` at `version` (as recorded), its strengths and the explanation asked
/// for: one function for the current and the past decisions, so both give the same numbers.
fn decision_result(
    session: &Session,
    version: i64,
    decision: &SessionDecision,
    explain: Explain,
) -> DecisionResult {
    let evaluation = session.evaluate();
    let explanation = (explain != Explain::None).then(|| {
        let opts = ExplainOptions {
            counterfactuals: explain == Explain::WithCounterfactuals,
            ..ExplainOptions::default()
        };
        let f = session.framework();
        explain_decision(f, session.state(), &evaluation, f.options(), &opts)
    });
    DecisionResult {
        version,
        decision: decision.clone(),
        strengths: session.active_strengths(&evaluation),
        explanation,
    }
}
