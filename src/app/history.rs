//! The audit trail of sessions: events (plain and described), the ward's global log, erasure
//! records, session lists, past decisions and change explanations rebuilt from the log.

use std::sync::Arc;

use super::cache::Entry;
use super::cache::Explain;
use super::compute::{change_estimate, explain_estimate};
use super::describe::{Names, Scores, describe};
use super::error::AppError;
use super::service::Service;
use super::session::{Event, Session, SessionMeta};
use super::sessions::{DecisionResult, decision_result, entry_version, not_found, rebuild};
use super::store::{
    ErasureRecord, EventWindow, ListCursor, LogEntry, LogFilter, PastDecision, SessionFilter,
    SessionSummaryRecord,
};
use crate::explain::cost as units;

impl Service {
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
            .frameworks
            .template_at(&entry.meta.framework, entry.meta.framework_revision)
            .await?;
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
        self.past_decision_with(
            decision_id,
            move |_| (explain, units::Cost::default()),
            |_, result| result,
        )
        .await
    }

    /// [`Service::past_decision`] with the explanation and the rendering's own cost chosen by
    /// `plan` from the session rebuilt at that version, passing the session and its result
    /// through `render` on a worker (e.g. to draw it). The rebuild is light work; the estimate
    /// of what `plan` asks decides where the rest runs, or refuses it at once.
    pub async fn past_decision_with<R: Send + 'static>(
        &self,
        decision_id: &str,
        plan: impl FnOnce(&Session) -> (Explain, units::Cost) + Send + 'static,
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
        let revisions = self.revisions_for(&past).await?;
        let job = past.clone();
        let result = self
            .compute_estimated(
                move || {
                    let session = rebuild(&revisions, &job)?;
                    let (explain, drawing) = plan(&session);
                    let estimate = explain_estimate(&session, explain).plus(drawing);
                    Ok(((session, job, explain), estimate))
                },
                move |(session, job, explain)| {
                    let result = decision_result(&session, job.version, &job.decision, explain);
                    Ok(render(&session, result))
                },
            )
            .await?;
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
        let before_revisions = self.revisions_for(&pasts[0]).await?;
        let after_revisions = self.revisions_for(&pasts[pasts.len() - 1]).await?;
        self.compute_estimated(
            move || {
                let after = rebuild(&after_revisions, &pasts[pasts.len() - 1])?;
                let before = match pasts.len() {
                    // Before the creation: the initial state of the revision it was made on.
                    1 => Session::new(after_revisions.first()),
                    _ => rebuild(&before_revisions, &pasts[0])?,
                };
                let estimate = change_estimate(&before, &after);
                Ok(((before, after), estimate))
            },
            move |(before, after)| Ok(render(&before, &after)),
        )
        .await
    }

    /// The session `id` at `version` as it was answered then: the cached entry when the session
    /// is still at that version, else rebuilt from the log as for a past decision, with the meta of that
    /// version (its event's time). What a replayed idempotent answer shows (its body is not
    /// stored). 404 when the session has no event at `version`.
    pub async fn entry_at(&self, id: &str, version: i64) -> Result<Arc<Entry>, AppError> {
        let current = self.get(id).await?;
        if current.meta.version == version {
            return Ok(current);
        }
        let missing = || AppError::NotFound {
            what: "session version",
            id: format!("{id}/events/{version}"),
        };
        let window = EventWindow {
            after: version.saturating_sub(1),
            before: Some(version.saturating_add(1)),
            descending: false,
        };
        let event = self
            .events_in(id, window, 1)
            .await?
            .into_iter()
            .find(|e| e.version == version)
            .ok_or_else(missing)?;
        let past = self
            .store
            .past_decision(&event.decision.decision_id)
            .await?
            .ok_or_else(missing)?;
        let revisions = self.revisions_for(&past).await?;
        let job = past.clone();
        // Rebuilding is the replay since a checkpoint: bounded, light work.
        let session = self
            .work
            .run(super::work::Cost::Light, move || rebuild(&revisions, &job))
            .await??;
        let meta = SessionMeta {
            version,
            updated_ms: rfc3339_ms(&past.time).unwrap_or(current.meta.updated_ms),
            updated_at: past.time,
            ..current.meta.clone()
        };
        Ok(Arc::new(Entry::new(meta, Arc::new(session), past.decision)))
    }
}

/// Milliseconds since the epoch of an RFC 3339 time (events keep only the text).
fn rfc3339_ms(text: &str) -> Option<i64> {
    let t =
        time::OffsetDateTime::parse(text, &time::format_description::well_known::Rfc3339).ok()?;
    i64::try_from(t.unix_timestamp_nanos() / 1_000_000).ok()
}
