//! The session use cases: create, get, apply a change (conditional on a version; through the rule
//! chain in [`rules`], see [`change`]), delete, and the decision (optionally explained). They return
//! domain values and [`AppError`]s; front ends (HTTP, CLI) map them. The audit trail is
//! `app::history`, the framework catalogue `app::frameworks`, idempotency `app::idempotency`.

use std::collections::BTreeMap;
use std::sync::Arc;

use tracing::Instrument;

use super::cache::{Entry, Explain, SinceCheckpoint};
use super::compute::explain_estimate;
use super::error::AppError;
use super::live::Notice;
use super::rejection::Rejection;
use super::session::{
    Change, Event, RevisionSwitch, Session, SessionDecision, SessionMeta, Template,
};
use super::store::{Append, Commit, Delete, Erasing, LogEntry, PastDecision, SessionRecord};
use super::work::Cost;
use crate::explain::cost as units;
use crate::explain::{ExplainOptions, Explanation, explain_decision};

mod change;
mod interactions;
pub mod membership;
pub mod rules;

pub use crate::app::idempotency::{Begin, Claim, Committing, Idempotent, Outcome, Write};
pub use crate::app::service::Service;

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
#[derive(Debug)]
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

/// At most this many events follow a session's checkpoint: loading a session replays at most
/// this many changes (each copies the session's state vectors, a memcpy of ~10 bytes per argument:
/// ~0.1 s for 1024 events on a 90,000-argument session, paid only when a session is not cached).
pub const MAX_REPLAY: u32 = 1024;

/// A change that adds arguments or relations weighs, beside its items, this fraction of the
/// session: replaying it rebuilds the framework (work of the session's size), so at most this many
/// additions follow a checkpoint.
const ADDITIONS_PER_CHECKPOINT: u64 = 16;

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

/// Sessions up to this many arguments plus relations are decided on the request's own task.
const INLINE_EVALUATION_SIZE: usize = 500;

impl Service {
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
        let now = self.clock.now();
        let (record, event, entry) = self.new_session(template, resolved, &now).await?;
        let remember = self
            .idempotency
            .hand_over(&write, &entry, Some(&entry.meta.id), now.ms);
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
            (Append::Duplicate, Some(i)) => self.idempotency.replayed(&i).await,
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
            framework_revision: template.revision,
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
        let mut change = resolved.change;
        // A replay from the creation starts on the revision it names (1 when absent).
        if template.revision != 1 {
            change.revision = Some(RevisionSwitch {
                from: None,
                to: template.revision,
                deactivated: Vec::new(),
            });
        }
        let event = Event {
            version: 1,
            time: now.text.clone(),
            actor: resolved.actor,
            on_behalf_of: resolved.on_behalf_of,
            change,
            decision: decision.clone(),
        };
        let entry = Arc::new(Entry::new(meta, Arc::new(resolved.next), decision));
        Ok((record, event, entry))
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
            .frameworks
            .template_at(&record.meta.framework, record.meta.framework_revision)
            .await?;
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
            commit.remember = self.idempotency.hand_over(&write, &entry, Some(id), now.ms);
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
                    Some(i) => return self.idempotency.replayed(i).await,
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
            let entry = entry.clone();
            self.compute_estimated(
                move || {
                    let estimate = explain_estimate(&entry.session, explain);
                    Ok((entry, estimate))
                },
                move |entry| Ok(entry_result(&entry, explain)),
            )
            .await?
        };
        let rendered = Arc::new(render(&result));
        entry.remember(explain, rendered.clone());
        Ok(rendered)
    }

    /// Like [`Service::decision`], with `render` given the session too and run on the worker
    /// that computed the explanation (a drawing of a large session is work of its size, kept off
    /// the async workers); memoised with the entry in the same way.
    ///
    /// `drawing` estimates the rendering's own cost from the session (e.g. the picture's size);
    /// with the explanation's it decides where the work runs, or refuses it at once.
    pub async fn decision_drawn<R: Send + Sync + 'static>(
        &self,
        entry: &Arc<Entry>,
        explain: Explain,
        drawing: impl FnOnce(&Session) -> units::Cost + Send + 'static,
        render: impl FnOnce(&Session, &DecisionResult) -> R + Send + 'static,
    ) -> Result<Arc<R>, AppError> {
        if let Some(done) = entry.memo::<R>(explain) {
            return Ok(done);
        }
        let job = entry.clone();
        let rendered = self
            .compute_estimated(
                move || {
                    let estimate =
                        explain_estimate(&job.session, explain).plus(drawing(&job.session));
                    Ok((job, estimate))
                },
                move |job| Ok(Arc::new(render(&job.session, &entry_result(&job, explain)))),
            )
            .await?;
        entry.remember(explain, rendered.clone());
        Ok(rendered)
    }
}

/// The templates, by revision, that a replay of a base and the changes after it needs: the
/// base's revision (a checkpoint's, or the creation's) and every revision a change moves the
/// session onto.
#[derive(Clone, Debug)]
pub(crate) struct Revisions {
    /// The revision the replay starts on.
    pub start: i64,
    pub templates: std::collections::BTreeMap<i64, Arc<Template>>,
}

impl Revisions {
    /// The template the replay starts on.
    pub fn first(&self) -> &Template {
        // `for_replay` always fetches the start revision.
        &self.templates[&self.start]
    }
}

impl Service {
    /// The [`Revisions`] replaying `past` needs, read from the catalogue.
    pub(crate) async fn revisions_for(&self, past: &PastDecision) -> Result<Revisions, AppError> {
        let start = match &past.base {
            Some(snapshot) => snapshot.framework_revision,
            // From the creation: the revision it names (1 when absent).
            None => past
                .changes
                .first()
                .and_then(|c| c.revision.as_ref())
                .map_or(1, |r| r.to),
        };
        let wanted = std::iter::once(start).chain(
            past.changes
                .iter()
                .filter_map(|c| c.revision.as_ref().map(|r| r.to)),
        );
        let mut templates = std::collections::BTreeMap::new();
        for revision in wanted {
            if let std::collections::btree_map::Entry::Vacant(slot) = templates.entry(revision) {
                slot.insert(
                    self.frameworks
                        .template_at(&past.framework, revision)
                        .await?,
                );
            }
        }
        Ok(Revisions { start, templates })
    }
}

/// The session of a past decision's version: its base (checkpoint or the template's initial
/// state) and the changes after it, through the same [`Session::apply`] that made them; a
/// change that moves the session onto another revision carries it there first
/// ([`super::revise::carry`], the reading migration made).
pub(crate) fn rebuild(revisions: &Revisions, past: &PastDecision) -> Result<Session, AppError> {
    let restore = |source| AppError::Restore {
        id: past.session_id.clone(),
        source,
    };
    let mut session = match &past.base {
        Some(snapshot) => Session::restore(revisions.first(), snapshot).map_err(restore)?,
        None => Session::new(revisions.first()),
    };
    for change in &past.changes {
        session = session.apply(change).map_err(restore)?;
    }
    Ok(session)
}

/// The session version of a change entry (0 for an erasure).
pub(crate) fn entry_version(entry: &LogEntry) -> i64 {
    match entry {
        LogEntry::Change { event, .. } => event.version,
        LogEntry::Erased { .. } => 0,
    }
}

pub(crate) fn not_found(id: &str) -> AppError {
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
pub(crate) fn decision_result(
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
