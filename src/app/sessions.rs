//! The session use cases: create, get, list, apply a change (conditional on a version), delete,
//! the decision (optionally explained) and the event log; plus the framework templates sessions
//! are made from. The service owns the clock, the decision ids and the caches, and returns domain
//! values and [`AppError`]s; front ends (HTTP, CLI) map them.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, RwLock};

use super::cache::{Entry, Explain, SessionCache};
use super::clock::{Clock, SystemClock};
use super::error::AppError;
use super::session::{
    Change, Event, FrameworkDef, Session, SessionDecision, SessionMeta, Template,
};
use super::store::{
    Append, Commit, Delete, FrameworkRecord, ListCursor, SessionRecord, SessionStore,
    SessionSummaryRecord,
};
use super::work::{Cost, WorkLimits, Workers};
use crate::explain::{ExplainOptions, Explanation, explain_decision};
use crate::service::Problem;

/// How often a change set is re-resolved after losing a race it did not ask to detect (no
/// precondition) before the service gives up.
const MAX_ATTEMPTS: usize = 16;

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

/// The application service over one store.
pub struct Service {
    store: Arc<dyn SessionStore>,
    clock: Arc<dyn Clock>,
    /// Compiled templates: frameworks never change once created.
    templates: RwLock<HashMap<String, Arc<Template>>>,
    sessions: SessionCache,
    /// Changes of one session in this process take turns (read, resolve, append), so they chain
    /// instead of racing for the same version; different sessions still share group commits.
    writers: Vec<tokio::sync::Mutex<()>>,
    /// Where computations run (see [`super::work`]).
    work: Workers,
}

/// Explanations of sessions with at most this many relations are light work (the frailty
/// framework has 30; its explained decision takes about 0.1 ms).
pub const LIGHT_EXPLAIN_RELATIONS: usize = 64;

impl Service {
    /// `cache` = sessions kept compiled in memory (0 = none).
    pub fn new(store: Arc<dyn SessionStore>, cache: usize) -> Self {
        Self::with_clock(store, cache, Arc::new(SystemClock))
    }

    pub fn with_clock(store: Arc<dyn SessionStore>, cache: usize, clock: Arc<dyn Clock>) -> Self {
        Self {
            store,
            clock,
            templates: RwLock::new(HashMap::new()),
            sessions: SessionCache::new(cache),
            writers: (0..WRITE_STRIPES)
                .map(|_| tokio::sync::Mutex::new(()))
                .collect(),
            work: Workers::new(WorkLimits::default()),
        }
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

    /// Bounds the session cache by estimated bytes (`--session-cache-bytes`) as well as by count.
    pub fn with_cache_bytes(mut self, bytes: usize) -> Self {
        self.sessions = SessionCache::with_budget(self.sessions.capacity(), bytes);
        self
    }

    /// Sessions cached and their estimated bytes (memoised results included).
    pub fn cache_usage(&self) -> (usize, usize) {
        (self.sessions.len(), self.sessions.bytes())
    }

    fn writer(&self, id: &str) -> &tokio::sync::Mutex<()> {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        id.hash(&mut h);
        &self.writers[(h.finish() as usize) % self.writers.len()]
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
        Ok(self.store.ensure_frameworks(&records).await?)
    }

    /// Stores a validated template; [`AppError::Exists`] when the id is taken.
    pub async fn create_framework(&self, template: Template) -> Result<FrameworkRecord, AppError> {
        let record = FrameworkRecord {
            def: template.def.clone(),
            builtin: false,
            created_at: self.clock.now().text,
        };
        if !self.store.insert_framework(&record).await? {
            return Err(AppError::Exists(record.def.id));
        }
        self.write_templates()
            .insert(template.def.id.clone(), Arc::new(template));
        Ok(record)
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
        let decision = SessionDecision {
            decision_id: Self::decision_id(),
            decision: resolved.next.evaluate().decision,
        };
        let now = self.clock.now();
        let meta = SessionMeta {
            id: uuid::Uuid::now_v7().to_string(),
            framework: template.id().to_string(),
            version: 1,
            created_at: now.text.clone(),
            created_ms: now.ms,
            updated_at: now.text.clone(),
        };
        let record = SessionRecord {
            meta: meta.clone(),
            snapshot: resolved.next.snapshot(),
            decision: decision.clone(),
        };
        let event = Event {
            version: 1,
            time: now.text,
            actor: resolved.actor,
            on_behalf_of: resolved.on_behalf_of,
            change: resolved.change,
            decision: decision.clone(),
        };
        self.store.create(&record, &event).await?;
        let entry = Arc::new(Entry::new(meta, Arc::new(resolved.next), decision));
        self.sessions.put(entry.clone());
        Ok(entry)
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
        let session =
            Session::restore(&template, &record.snapshot).map_err(|source| AppError::Restore {
                id: id.to_string(),
                source,
            })?;
        let entry = Arc::new(Entry::new(record.meta, Arc::new(session), record.decision));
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
        resolve: impl Fn(&Session) -> Result<Resolved, Problem>,
    ) -> Result<Arc<Entry>, AppError> {
        let _turn = self.writer(id).lock().await;
        for _ in 0..MAX_ATTEMPTS {
            let current = self.get(id).await?;
            let version = current.meta.version;
            if let Some(allows) = precondition
                && !allows(version)
            {
                return Err(AppError::Stale { current: version });
            }
            let resolved = resolve(&current.session)?;
            let decision = SessionDecision {
                decision_id: Self::decision_id(),
                decision: resolved.next.evaluate().decision,
            };
            let now = self.clock.now();
            let commit = Commit {
                snapshot: resolved.next.snapshot(),
                updated_at: now.text.clone(),
                event: Event {
                    version: version + 1,
                    time: now.text.clone(),
                    actor: resolved.actor,
                    on_behalf_of: resolved.on_behalf_of,
                    change: resolved.change,
                    decision: decision.clone(),
                },
            };
            match self.store.append(id, version, commit).await? {
                Append::Done => {
                    let meta = SessionMeta {
                        version: version + 1,
                        updated_at: now.text,
                        ..current.meta.clone()
                    };
                    let entry = Arc::new(Entry::new(meta, Arc::new(resolved.next), decision));
                    self.sessions.put(entry.clone());
                    return Ok(entry);
                }
                Append::Stale { current } => {
                    self.sessions.remove(id);
                    if precondition.is_some() {
                        return Err(AppError::Stale { current });
                    }
                }
                Append::NotFound => {
                    self.sessions.remove(id);
                    return Err(not_found(id));
                }
            }
        }
        Err(AppError::Contended(id.to_string()))
    }

    /// Deletes a session and its event log; with a precondition, only at a version it allows.
    pub async fn delete(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
    ) -> Result<(), AppError> {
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
        let outcome = self.store.delete(id, expected).await?;
        self.sessions.remove(id);
        match outcome {
            Delete::Done => Ok(()),
            Delete::Stale { current } => Err(AppError::Stale { current }),
            Delete::NotFound => Err(not_found(id)),
        }
    }

    /// Sessions newest first, optionally of one framework.
    pub async fn list(
        &self,
        framework: Option<&str>,
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<SessionSummaryRecord>, AppError> {
        Ok(self.store.list(framework, after, limit).await?)
    }

    /// A session's events in ascending version after `after_version`.
    pub async fn events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Vec<Event>, AppError> {
        self.store
            .events(id, after_version, limit)
            .await?
            .ok_or_else(|| not_found(id))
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
            decision_result(entry, explain)
        } else {
            let relations = entry.session.framework().qbaf().relations().len();
            let cost = if relations <= LIGHT_EXPLAIN_RELATIONS {
                Cost::Light
            } else {
                Cost::Heavy
            };
            let entry = entry.clone();
            self.work
                .run(cost, move || decision_result(&entry, explain))
                .await?
        };
        let rendered = Arc::new(render(&result));
        entry.remember(explain, rendered.clone());
        Ok(rendered)
    }
}

fn not_found(id: &str) -> AppError {
    AppError::NotFound {
        what: "session",
        id: id.to_string(),
    }
}

fn decision_result(entry: &Entry, explain: Explain) -> DecisionResult {
    let session = &entry.session;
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
        version: entry.meta.version,
        decision: entry.decision.clone(),
        strengths: session.active_strengths(&evaluation),
        explanation,
    }
}
