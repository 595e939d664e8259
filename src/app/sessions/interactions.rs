//! Interactions: one robot deciding several features at once (the paper's Sec. 3 "features"),
//! each feature a full session of its own framework. A change of an interaction is resolved by
//! the edge against every feature's session and committed as one transaction: every session
//! that knows the change's arguments gets its event, and the interaction its own event naming
//! the session versions produced; or nothing is written.
//!
//! Concurrency: the interaction's changes take the write locks of all its sessions (in stripe
//! order, so two writers never wait for each other in a cycle), so they chain with each other
//! and with changes made to one of the sessions directly. A session moved by another process
//! between the read and the commit makes the store refuse the whole change, which is then
//! resolved again (or is a 412 when the client named the version it expected).

use std::collections::BTreeMap;
use std::sync::Arc;

use tracing::Instrument;

use super::membership::Membership;
use super::{Outcome, Precondition, Resolved, Retries, Service, Write};
use crate::app::cache::Entry;
use crate::app::error::AppError;
use crate::app::live::Notice;
use crate::app::rejection::Rejection;
use crate::app::session::{Change, Labels, Template};
use crate::app::store::{
    Append, Delete, Erasing, InteractionAppend, InteractionEvent, InteractionRecord, ListCursor,
    SessionAppend,
};

/// One feature of a new interaction: its name, framework and resolved initial state.
pub struct NewFeature {
    pub name: String,
    pub template: Arc<Template>,
    pub resolved: Resolved,
}

/// An interaction at its current version with each feature's session (`None` for a session
/// missing from the store; see `Service::delete_by`, which refuses to erase one on its own).
#[derive(Clone, Debug)]
pub struct InteractionState {
    pub record: InteractionRecord,
    pub features: BTreeMap<String, Option<Arc<Entry>>>,
}

/// A shared change resolved by the edge against an interaction's sessions: the change as the
/// interaction's log records it, and each moved feature's own resolved change.
pub struct ResolvedInteraction {
    pub change: Change,
    pub actor: Option<String>,
    pub on_behalf_of: Option<String>,
    pub features: BTreeMap<String, Resolved>,
}

impl ResolvedInteraction {
    /// Attributes the change to an authenticated caller (as [`Resolved::by`]).
    pub fn by(mut self, name: Option<&str>) -> Self {
        if let Some(name) = name {
            self.on_behalf_of = self.actor.take();
            self.actor = Some(name.to_string());
        }
        self.features = self
            .features
            .into_iter()
            .map(|(f, r)| (f, r.by(name)))
            .collect();
        self
    }
}

fn interaction_not_found(id: &str) -> AppError {
    AppError::NotFound {
        what: "interaction",
        id: id.to_string(),
    }
}

impl Service {
    /// A new interaction's id (UUID v7), for the labels that link its sessions to it.
    pub fn interaction_id() -> String {
        uuid::Uuid::now_v7().to_string()
    }

    /// Creates the interaction `id` with one session per feature, each at version 1, and the
    /// interaction at version 1, in one transaction, made as `write` says.
    pub async fn create_interaction(
        &self,
        id: String,
        features: Vec<NewFeature>,
        labels: Labels,
        creation: ResolvedInteraction,
        write: Write<'_, InteractionState>,
    ) -> Result<Outcome<InteractionState>, AppError> {
        let now = self.clock.now();
        let mut sessions = Vec::with_capacity(features.len());
        let mut entries = BTreeMap::new();
        for f in features {
            let (record, event, entry) = self.new_session(&f.template, f.resolved, &now).await?;
            sessions.push((record, event));
            entries.insert(f.name, entry);
        }
        let record = InteractionRecord {
            id,
            version: 1,
            created_at: now.text.clone(),
            created_ms: now.ms,
            updated_at: now.text.clone(),
            updated_ms: now.ms,
            labels,
            features: entries
                .iter()
                .map(|(f, e)| (f.clone(), e.meta.id.clone()))
                .collect(),
        };
        let event = InteractionEvent {
            version: 1,
            time: now.text,
            actor: creation.actor,
            on_behalf_of: creation.on_behalf_of,
            change: creation.change,
            sessions: entries.keys().map(|f| (f.clone(), 1)).collect(),
        };
        let state = InteractionState {
            record: record.clone(),
            features: entries
                .iter()
                .map(|(f, e)| (f.clone(), Some(e.clone())))
                .collect(),
        };
        // Once handed to the store the creation runs to its end, even if the caller goes away.
        let remember = self
            .idempotency
            .hand_over(&write, &state, Some(&record.id), now.ms);
        let (store, cache, live) = (
            self.store.clone(),
            self.sessions.clone(),
            self.live.sender(),
        );
        let done = entries;
        let outcome = tokio::spawn(
            async move {
                let outcome = store
                    .create_interaction(&record, &sessions, &event, remember.as_ref())
                    .await?;
                if outcome == Append::Done {
                    for entry in done.into_values() {
                        let _ = live.send(Notice {
                            session_id: entry.meta.id.as_str().into(),
                            version: 1,
                        });
                        cache.put(entry);
                    }
                    let _ = live.send(Notice {
                        session_id: record.id.as_str().into(),
                        version: 1,
                    });
                }
                Ok::<_, AppError>(outcome)
            }
            .instrument(tracing::Span::current()),
        )
        .await
        .map_err(AppError::Task)??;
        match (outcome, &write.idempotent) {
            (Append::Duplicate, Some(i)) => self.idempotency.replayed(i).await,
            _ => Ok(Outcome::Done(state)),
        }
    }

    /// An interaction's record alone (its version, labels and features), without its sessions.
    pub async fn interaction_record(&self, id: &str) -> Result<InteractionRecord, AppError> {
        self.store
            .interaction(id)
            .await?
            .ok_or_else(|| interaction_not_found(id))
    }

    /// An interaction at its current version with its sessions.
    pub async fn interaction(&self, id: &str) -> Result<InteractionState, AppError> {
        let record = self.interaction_record(id).await?;
        let mut features = BTreeMap::new();
        for (feature, session) in &record.features {
            let entry = match self.get(session).await {
                Ok(entry) => Some(entry),
                Err(AppError::NotFound { .. }) => None,
                Err(e) => return Err(e),
            };
            features.insert(feature.clone(), entry);
        }
        Ok(InteractionState { record, features })
    }

    /// Applies one shared change to an interaction: `resolve` turns the request into each
    /// feature's change against the current sessions; all of them and the interaction's event
    /// commit in one transaction, or none does. With `precondition` (on the interaction's
    /// version) a lost race is [`AppError::Stale`]; without, the change is resolved again.
    pub async fn apply_interaction(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        resolve: impl Fn(&InteractionState) -> Result<ResolvedInteraction, Rejection>,
        write: Write<'_, InteractionState>,
    ) -> Result<Outcome<InteractionState>, AppError> {
        let record = self.interaction_record(id).await?;
        // Features never change after creation: their sessions' locks, in stripe order.
        let mut stripes: Vec<usize> = record.features.values().map(|s| self.stripe(s)).collect();
        stripes.sort_unstable();
        stripes.dedup();
        let mut _turns = Vec::with_capacity(stripes.len());
        for stripe in stripes {
            _turns.push(self.writers[stripe].lock().await);
        }
        let mut retries = Retries::new();
        loop {
            let state = self.interaction(id).await?;
            let version = state.record.version;
            if let Some(allows) = precondition
                && !allows(version)
            {
                return Err(AppError::Stale { current: version });
            }
            let resolved = resolve(&state)?;
            let now = self.clock.now();
            let mut appends = Vec::with_capacity(resolved.features.len());
            let mut entries = BTreeMap::new();
            for (feature, change) in resolved.features {
                let Some(Some(current)) = state.features.get(&feature) else {
                    continue;
                };
                let (entry, commit) = self.next_version(current, change, &now).await?;
                appends.push(SessionAppend {
                    id: current.meta.id.clone(),
                    expected_version: current.meta.version,
                    commit,
                });
                entries.insert(feature, entry);
            }
            let event = InteractionEvent {
                version: version + 1,
                time: now.text.clone(),
                actor: resolved.actor,
                on_behalf_of: resolved.on_behalf_of,
                change: resolved.change,
                sessions: entries
                    .iter()
                    .map(|(f, e)| (f.clone(), e.meta.version))
                    .collect(),
            };
            let mut next = state.clone();
            next.record.version = version + 1;
            next.record.updated_at = now.text.clone();
            next.record.updated_ms = now.ms;
            for (feature, entry) in &entries {
                next.features.insert(feature.clone(), Some(entry.clone()));
            }
            // From here the change may commit whatever happens to the request.
            let remember = self.idempotency.hand_over(&write, &next, Some(id), now.ms);
            let (store, cache, live) = (
                self.store.clone(),
                self.sessions.clone(),
                self.live.sender(),
            );
            let (key, done) = (id.to_string(), entries);
            let outcome = tokio::spawn(
                async move {
                    let outcome = store
                        .append_interaction(&key, version, &event, &appends, remember.as_ref())
                        .await;
                    match &outcome {
                        Ok(InteractionAppend::Done) => {
                            for entry in done.into_values() {
                                let _ = live.send(Notice {
                                    session_id: entry.meta.id.as_str().into(),
                                    version: entry.meta.version,
                                });
                                cache.put(entry);
                            }
                            let _ = live.send(Notice {
                                session_id: key.as_str().into(),
                                version: event.version,
                            });
                        }
                        // A session moved elsewhere: this process's copy is not current.
                        Ok(InteractionAppend::SessionMoved { session }) => cache.remove(session),
                        _ => {}
                    }
                    outcome
                }
                .instrument(tracing::Span::current()),
            )
            .await
            .map_err(AppError::Task)??;
            match outcome {
                InteractionAppend::Done => return Ok(Outcome::Done(next)),
                InteractionAppend::Duplicate => match &write.idempotent {
                    Some(i) => return self.idempotency.replayed(i).await,
                    None => return Err(AppError::KeyReused),
                },
                InteractionAppend::Stale { current } if precondition.is_some() => {
                    return Err(AppError::Stale { current });
                }
                InteractionAppend::Stale { .. } | InteractionAppend::SessionMoved { .. } => {}
                InteractionAppend::NotFound => return Err(interaction_not_found(id)),
            }
            if !retries.again().await {
                return Err(AppError::Contended {
                    what: "interaction",
                    id: id.to_string(),
                });
            }
        }
    }

    /// The interaction session `id` is a feature of, with what the other features' frameworks
    /// have, for its direct changes (`None` for a session of no interaction). The link label
    /// names the interaction, whose own record must list the session too: a label copied onto
    /// another session links nothing. Features and frameworks are fixed, so this holds while the
    /// change is made (an argument added since to another feature aside).
    pub async fn membership(&self, id: &str) -> Result<Option<Membership>, AppError> {
        let record = match self.sessions.get(id) {
            // The link labels never change after creation, so a cached entry, however old, has
            // them right: a session of no interaction costs no database read.
            Some(entry) => match entry.session.labels().get("interaction") {
                Some(ix) => self.store.interaction(ix).await?,
                None => return Ok(None),
            },
            // Not loaded: the store's index says, without restoring the session (which an
            // erasure of a session that no longer restores must not need).
            None => self.store.interaction_of(id).await?,
        };
        let Some(record) = record else {
            return Ok(None);
        };
        let ix = record.id.clone();
        let Some(feature) = record
            .features
            .iter()
            .find_map(|(f, s)| (s == id).then(|| f.clone()))
        else {
            return Ok(None);
        };
        let mut siblings = BTreeMap::new();
        for (f, s) in record.features.iter().filter(|(f, _)| **f != feature) {
            match self.get(s).await {
                Ok(e) => {
                    siblings.insert(f.clone(), e.session.clone());
                }
                // Erased on its own: it shares nothing any more.
                Err(AppError::NotFound { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(Some(Membership::of(&ix, &feature, siblings)))
    }

    /// Interactions carrying every label of `labels`, newest first.
    pub async fn interactions(
        &self,
        labels: &[(String, String)],
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<InteractionRecord>, AppError> {
        Ok(self.store.interactions(labels, after, limit).await?)
    }

    /// An interaction's own events in ascending version after `after_version`.
    pub async fn interaction_events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Vec<InteractionEvent>, AppError> {
        self.store
            .interaction_events(id, after_version, limit)
            .await?
            .ok_or_else(|| interaction_not_found(id))
    }

    /// Erases an interaction with its log and every session of it (each leaving an erasure
    /// record that names the interaction); with a precondition, only at a version it allows.
    pub async fn delete_interaction(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        actor: Option<String>,
        on_behalf_of: Option<String>,
    ) -> Result<(), AppError> {
        let record = self.interaction_record(id).await?;
        let expected = match precondition {
            Some(allows) if !allows(record.version) => {
                return Err(AppError::Stale {
                    current: record.version,
                });
            }
            Some(_) => Some(record.version),
            None => None,
        };
        let by = Erasing {
            actor,
            on_behalf_of,
            at: self.clock.now().text,
        };
        let outcome = self.store.delete_interaction(id, expected, &by).await?;
        match outcome {
            Delete::Done => {
                for session in record.features.values() {
                    self.sessions.remove(session);
                    self.live.publish_erased(session);
                }
                self.live.publish_erased(id);
                Ok(())
            }
            Delete::Stale { current } => Err(AppError::Stale { current }),
            Delete::NotFound => Err(interaction_not_found(id)),
        }
    }
}
