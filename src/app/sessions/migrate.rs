//! Audited migration (issue 24 item 4): a session moved onto another revision of its framework
//! as one event of its log, "framework revised r1 → r2", carried by [`carry`] (the reading the
//! impact report uses too). Arguments the new revision no longer has are deactivated and named
//! in the event; a state that cannot be carried is refused with the reason and nothing changes.
//! The event's change explanation (before on the old revision, after on the new) is the one
//! every event has (`Service::change_at`).

use std::sync::Arc;

use std::collections::BTreeMap;

use super::interactions::{InteractionState, ResolvedInteraction};
use super::{Outcome, Precondition, Resolved, Service, Write};
use crate::app::cache::Entry;
use crate::app::error::AppError;
use crate::app::rejection::{RejectKind, Rejection};
use crate::app::revise::carry;
use crate::app::session::{Change, RevisionSwitch};
use crate::app::store::SessionFilter;

/// Who asks for a migration (as for a change set: the key's name and whom it acted for).
#[derive(Clone, Debug, Default)]
pub struct Migrator {
    pub actor: Option<String>,
    pub on_behalf_of: Option<String>,
}

/// What [`Service::migrate`] did.
pub enum Migration {
    /// The session runs on that revision already: nothing was written.
    AlreadyOn(Arc<Entry>),
    /// One event moved it (`entry`); `before` is the version before that event.
    Moved {
        entry: Arc<Entry>,
        before: Arc<Entry>,
        /// What the event names as deactivated (arguments the revision no longer has).
        deactivated: Vec<String>,
    },
}

/// Which sessions one batch moves: those of `framework` on revision `from` (with all of
/// `labels`), after `after` in the session list's order, at most `limit`, onto `to`.
pub struct BatchQuery {
    pub framework: String,
    pub from: i64,
    pub to: i64,
    pub labels: Vec<(String, String)>,
    pub after: Option<crate::app::store::ListCursor>,
    pub limit: u32,
}

/// One batch of [`Service::migrate_batch`].
pub struct Batch {
    /// Sessions moved, with the entry each now is.
    pub migrated: Vec<Arc<Entry>>,
    /// Sessions that could not be carried (or lost the race), with why; they stay where they are.
    pub refused: Vec<(String, AppError)>,
    /// Where the next batch starts, when sessions may remain.
    pub next: Option<crate::app::store::ListCursor>,
}

impl Service {
    /// Moves session `id` onto `revision` of its framework as one event. A feature of an
    /// interaction is refused (its features move together, with their interaction).
    pub async fn migrate(
        &self,
        id: &str,
        revision: i64,
        who: &Migrator,
        precondition: Option<Precondition<'_>>,
    ) -> Result<Migration, AppError> {
        let current = self.get(id).await?;
        let framework = current.meta.framework.clone();
        // 422 naming `revision` when the framework has no such revision.
        self.frameworks().get_at(&framework, revision).await?;
        let template = self.frameworks().template_at(&framework, revision).await?;
        if let Some(m) = self.membership(id).await? {
            return Err(Rejection::new(
                RejectKind::InteractionFeature,
                format!(
                    "session {id} is feature {:?} of interaction {}: migrate the interaction, \
                     which moves all its features together",
                    m.feature, m.interaction
                ),
            )
            .with_field("revision")
            .into());
        }
        if current.session.revision() == revision
            && precondition.is_none_or(|p| p(current.meta.version))
        {
            return Ok(Migration::AlreadyOn(current));
        }
        let resolve = |session: &crate::app::session::Session| {
            if session.revision() == revision {
                return Err(Rejection::new(
                    RejectKind::EmptyChange,
                    format!("the session runs on revision {revision} already"),
                )
                .with_field("revision"));
            }
            let carried = carry(session, &template)?;
            Ok(Resolved {
                change: Change {
                    revision: Some(RevisionSwitch {
                        from: Some(session.revision()),
                        to: revision,
                        deactivated: carried.deactivated,
                    }),
                    ..Change::default()
                },
                actor: who.actor.clone(),
                on_behalf_of: who.on_behalf_of.clone(),
                next: carried.session,
            })
        };
        let outcome = match self
            .apply_with(id, precondition, resolve, Write::default())
            .await
        {
            // Another migration moved it there while this one waited its turn.
            Err(AppError::Rejected(r)) if r.kind == RejectKind::EmptyChange => {
                return Ok(Migration::AlreadyOn(self.get(id).await?));
            }
            other => other?,
        };
        // Without an idempotency key a write is never a replay.
        let Outcome::Done(entry) = outcome else {
            return Err(AppError::KeyReused);
        };
        let before = self.entry_at(id, entry.meta.version - 1).await?;
        let now = entry.session.framework().qbaf();
        let deactivated = before
            .session
            .explicit_ids()
            .into_iter()
            .filter(|a| now.index_of(a).is_none())
            .collect();
        Ok(Migration::Moved {
            entry,
            before,
            deactivated,
        })
    }

    /// Moves up to `limit` sessions of `framework` running on revision `from` (and carrying
    /// `labels`) onto `to`, one event each; a batch is bounded, and running it again
    /// continues (moved sessions no longer run on `from`; `after` passes the refused ones).
    pub async fn migrate_batch(&self, q: BatchQuery, who: &Migrator) -> Result<Batch, AppError> {
        let BatchQuery {
            framework,
            from,
            to,
            labels,
            after,
            limit,
        } = q;
        let framework = framework.as_str();
        self.frameworks().get_at(framework, from).await?;
        self.frameworks().get_at(framework, to).await?;
        let filter = SessionFilter {
            framework: Some(framework.to_string()),
            framework_revision: Some(from),
            labels,
            ..SessionFilter::default()
        };
        let mut page = self.list(&filter, after, limit + 1).await?;
        let more = page.len() > limit as usize;
        page.truncate(limit as usize);
        let mut batch = Batch {
            migrated: Vec::new(),
            refused: Vec::new(),
            next: None,
        };
        for record in &page {
            let id = &record.meta.id;
            match self.migrate(id, to, who, None).await {
                Ok(Migration::Moved { entry, .. }) => batch.migrated.push(entry),
                Ok(Migration::AlreadyOn(_)) => {}
                // Erased since the page was read.
                Err(AppError::NotFound { .. }) => {}
                Err(e @ (AppError::Rejected(_) | AppError::Contended { .. })) => {
                    batch.refused.push((id.clone(), e));
                }
                Err(e) => return Err(e),
            }
        }
        // Moved sessions leave the filter; the refused ones stay in it, so the next batch
        // starts after the last one looked at.
        if more && let Some(last) = page.last() {
            batch.next = Some((last.meta.created_ms, last.meta.id.clone()));
        }
        Ok(batch)
    }

    /// Moves features of interaction `id` onto revisions of their frameworks (`revisions`:
    /// feature → revision), all in one transaction with the interaction's event, each feature
    /// as a migration event of its own session; nothing when every named feature runs on its
    /// revision already (`None`). A feature that cannot be carried refuses the whole move,
    /// naming `revisions.<feature>` and why.
    pub async fn migrate_interaction(
        &self,
        id: &str,
        revisions: &BTreeMap<String, i64>,
        who: &Migrator,
        precondition: Option<Precondition<'_>>,
    ) -> Result<Option<InteractionState>, AppError> {
        let state = self.interaction(id).await?;
        let mut templates = BTreeMap::new();
        for (feature, &revision) in revisions {
            let field = format!("revisions.{feature}");
            let Some(Some(entry)) = state.features.get(feature) else {
                return Err(Rejection::invalid(
                    field,
                    format!("interaction {id} has no feature {feature:?} with a session"),
                )
                .into());
            };
            let framework = entry.meta.framework.clone();
            match self.frameworks().get_at(&framework, revision).await {
                Err(AppError::Rejected(r)) => return Err(r.with_field(field).into()),
                other => other?,
            };
            templates.insert(
                feature.clone(),
                self.frameworks().template_at(&framework, revision).await?,
            );
        }
        let moves = |st: &InteractionState| {
            templates
                .iter()
                .filter(|(f, t)| {
                    st.features
                        .get(*f)
                        .and_then(Option::as_ref)
                        .is_some_and(|e| e.session.revision() != t.revision)
                })
                .count()
        };
        if moves(&state) == 0 {
            return Ok(None);
        }
        let resolve = |st: &InteractionState| {
            let mut features = BTreeMap::new();
            for (feature, template) in &templates {
                let Some(Some(entry)) = st.features.get(feature) else {
                    continue;
                };
                let session = &entry.session;
                if session.revision() == template.revision {
                    continue;
                }
                let carried = carry(session, template).map_err(|r| {
                    let field = match r.field.as_deref() {
                        Some(f) => format!("revisions.{feature}.{f}"),
                        None => format!("revisions.{feature}"),
                    };
                    Rejection {
                        detail: format!("feature {feature:?}: {}", r.detail),
                        ..r
                    }
                    .with_field(field)
                })?;
                features.insert(
                    feature.clone(),
                    Resolved {
                        change: Change {
                            revision: Some(RevisionSwitch {
                                from: Some(session.revision()),
                                to: template.revision,
                                deactivated: carried.deactivated,
                            }),
                            ..Change::default()
                        },
                        actor: who.actor.clone(),
                        on_behalf_of: who.on_behalf_of.clone(),
                        next: carried.session,
                    },
                );
            }
            if features.is_empty() {
                return Err(Rejection::new(
                    RejectKind::EmptyChange,
                    "every named feature runs on its revision already",
                )
                .with_field("revisions"));
            }
            Ok(ResolvedInteraction {
                // The interaction's own log records no shared observation: the features' events
                // record their moves.
                change: Change::default(),
                actor: who.actor.clone(),
                on_behalf_of: who.on_behalf_of.clone(),
                features,
            })
        };
        match self
            .apply_interaction(id, precondition, resolve, Write::default())
            .await
        {
            Ok(Outcome::Done(state)) => Ok(Some(state)),
            Ok(Outcome::Replayed(_)) => Err(AppError::KeyReused),
            // Another request moved them while this one waited its turn.
            Err(AppError::Rejected(r)) if r.kind == RejectKind::EmptyChange => Ok(None),
            Err(e) => Err(e),
        }
    }
}
