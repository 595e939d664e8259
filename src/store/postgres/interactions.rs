//! Interactions in PostgreSQL (migrations-postgres/0002). Every write locks interaction rows
//! first, then session rows, each in id order (the order the sessions' group commit locks
//! sessions in, so no two writers can deadlock), and takes the log's numbers last. Changes go
//! through a group commit of their own, beside the sessions'.

use async_trait::async_trait;
use sqlx::postgres::PgPool;
use sqlx::{Postgres, Row, Transaction};

use super::{
    Encoded, LOCK_SESSIONS, claim_key, erase_in, insert_events, insert_first_event, insert_session,
    lock_versions, notify, reserve_seq, room_for, update_locked,
};
use crate::app::session::Event;
use crate::app::store::{
    Append, Delete, Erasing, InteractionAppend, InteractionEvent, InteractionRecord, ListCursor,
    Remember, SessionRecord, StoreError,
};
use crate::store::commit::{CommitBatch, InteractionJob};
use crate::store::{format, rows};

/// Locks every interaction of a batch, in id order, by one statement.
const LOCK_INTERACTIONS: &str =
    "SELECT id, version FROM interactions WHERE id = ANY($1) ORDER BY id FOR UPDATE";

/// The columns of an interaction row with its features as one JSON object.
const SELECT: &str = "SELECT i.id, i.version, i.created_at, i.created_ms, i.updated_at, \
     i.updated_ms, i.labels, (SELECT json_object_agg(f.feature, f.session_id)::text \
     FROM interaction_features f WHERE f.interaction_id = i.id) AS features \
     FROM interactions i";

pub(super) async fn create(
    pool: &PgPool,
    interaction: &InteractionRecord,
    sessions: &[(SessionRecord, Event)],
    event: &InteractionEvent,
    remember: Option<&Remember>,
    max_sessions: Option<u64>,
) -> Result<Append, StoreError> {
    let mut tx = pool.begin().await?;
    if let Some(r) = remember
        && !claim_key(&mut tx, r).await?
    {
        return Ok(Append::Duplicate);
    }
    room_for(&mut tx, max_sessions, sessions.len()).await?;
    let i = interaction;
    sqlx::query(
        "INSERT INTO interactions (id, version, created_at, created_ms, updated_at, updated_ms, \
         labels) VALUES ($1, $2, $3, $4, $5, $6, $7)",
    )
    .bind(&i.id)
    .bind(i.version)
    .bind(&i.created_at)
    .bind(i.created_ms)
    .bind(&i.updated_at)
    .bind(i.updated_ms)
    .bind(format::encode_labels(&i.labels))
    .execute(&mut *tx)
    .await?;
    let (features, ids): (Vec<&str>, Vec<&str>) = i
        .features
        .iter()
        .map(|(f, s)| (f.as_str(), s.as_str()))
        .unzip();
    sqlx::query(
        "INSERT INTO interaction_features (interaction_id, feature, session_id) \
         SELECT $1, f, s FROM UNNEST($2::text[], $3::text[]) AS x (f, s)",
    )
    .bind(&i.id)
    .bind(features)
    .bind(ids)
    .execute(&mut *tx)
    .await?;
    let (keys, values): (Vec<&str>, Vec<&str>) = i
        .labels
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .unzip();
    sqlx::query(
        "INSERT INTO interaction_labels (interaction_id, key, value) \
         SELECT $1, k, v FROM UNNEST($2::text[], $3::text[]) AS l (k, v)",
    )
    .bind(&i.id)
    .bind(keys)
    .bind(values)
    .execute(&mut *tx)
    .await?;
    insert_event(&mut tx, &i.id, event).await?;
    for (session, _) in sessions {
        insert_session(&mut tx, session).await?;
    }
    // The log's numbers last (see the module docs of `postgres`).
    let last = reserve_seq(&mut tx, sessions.len() as i64).await?;
    let first = last - sessions.len() as i64 + 1;
    for (k, (session, first_event)) in sessions.iter().enumerate() {
        insert_first_event(&mut tx, session, first_event, first + k as i64).await?;
    }
    tx.commit().await?;
    Ok(Append::Done)
}

pub(super) async fn get(pool: &PgPool, id: &str) -> Result<Option<InteractionRecord>, StoreError> {
    let row = sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE i.id = $1")))
        .bind(id)
        .fetch_optional(pool)
        .await?;
    row.as_ref().map(rows::interaction_record).transpose()
}

/// The interaction whose features include session `session_id`.
pub(super) async fn of_session(
    pool: &PgPool,
    session_id: &str,
) -> Result<Option<InteractionRecord>, StoreError> {
    let sql = format!(
        "{SELECT} WHERE i.id IN (SELECT interaction_id FROM interaction_features \
         WHERE session_id = $1)"
    );
    let row = sqlx::query(sqlx::AssertSqlSafe(sql))
        .bind(session_id)
        .fetch_optional(pool)
        .await?;
    row.as_ref().map(rows::interaction_record).transpose()
}

/// The interactions' group commit: every change waiting is written in one transaction (one WAL
/// flush). The batch's interactions and then its sessions are locked first; each change is then
/// checked against the versions (as earlier changes of the batch left them) before it writes
/// anything, so a refused one writes nothing and the others still commit.
#[async_trait]
impl CommitBatch<InteractionJob> for PgPool {
    async fn commit_batch(
        &self,
        jobs: &[InteractionJob],
    ) -> Result<Vec<InteractionAppend>, StoreError> {
        let mut tx = self.begin().await?;
        let ids = jobs.iter().map(|j| j.id.as_str()).collect();
        let mut interactions = lock_versions(&mut tx, LOCK_INTERACTIONS, ids).await?;
        let ids = jobs
            .iter()
            .flat_map(|j| &j.sessions)
            .map(|(id, _, _)| id.as_str())
            .collect();
        let mut sessions = lock_versions(&mut tx, LOCK_SESSIONS, ids).await?;
        let mut outcomes = Vec::with_capacity(jobs.len());
        // Every session change of the batch, numbered together at the end.
        let mut done: Vec<(&str, i64, &Encoded)> = Vec::new();
        for job in jobs {
            let moved = job
                .sessions
                .iter()
                .find(|(id, expected, _)| sessions.get(id) != Some(expected));
            let outcome = match (interactions.get(&job.id), moved) {
                (None, _) => InteractionAppend::NotFound,
                (Some(&current), _) if current != job.expected_version => {
                    InteractionAppend::Stale { current }
                }
                (Some(_), Some((session, _, _))) => InteractionAppend::SessionMoved {
                    session: session.clone(),
                },
                (Some(_), None) => match &job.remember {
                    Some(r) if !claim_key(&mut tx, r).await? => InteractionAppend::Duplicate,
                    _ => InteractionAppend::Done,
                },
            };
            if outcome == InteractionAppend::Done {
                for (session, expected, commit) in &job.sessions {
                    let version = expected + 1;
                    update_locked(&mut tx, session, version, commit).await?;
                    sessions.insert(session.clone(), version);
                    done.push((session.as_str(), version, commit));
                }
                write_change(&mut tx, job).await?;
                interactions.insert(job.id.clone(), job.event.version);
            }
            outcomes.push(outcome);
        }
        if !done.is_empty() {
            insert_events(&mut tx, &done).await?;
        }
        tx.commit().await?;
        Ok(outcomes)
    }
}

/// The interaction's row and event for an accepted change (its sessions' are the caller's).
async fn write_change(
    tx: &mut Transaction<'_, Postgres>,
    job: &InteractionJob,
) -> Result<(), StoreError> {
    sqlx::query(
        "UPDATE interactions SET version = $1, updated_at = $2, updated_ms = $3 WHERE id = $4",
    )
    .bind(job.event.version)
    .bind(&job.event.time)
    .bind(job.updated_ms())
    .bind(&job.id)
    .execute(&mut **tx)
    .await?;
    insert_event(tx, &job.id, &job.event).await
}

pub(super) async fn list(
    pool: &PgPool,
    labels: &[(String, String)],
    after: Option<ListCursor>,
    limit: u32,
) -> Result<Vec<InteractionRecord>, StoreError> {
    let mut q = sqlx::QueryBuilder::<Postgres>::new(SELECT);
    q.push(" WHERE TRUE");
    for (k, v) in labels {
        q.push(" AND i.id IN (SELECT interaction_id FROM interaction_labels WHERE key = ")
            .push_bind(k.clone())
            .push(" AND value = ")
            .push_bind(v.clone())
            .push(")");
    }
    if let Some((ms, id)) = after {
        q.push(" AND (i.created_ms, i.id) < (")
            .push_bind(ms)
            .push(", ")
            .push_bind(id)
            .push(")");
    }
    q.push(" ORDER BY i.created_ms DESC, i.id DESC LIMIT ")
        .push_bind(i64::from(limit));
    let rows = q.build().fetch_all(pool).await?;
    rows.iter().map(rows::interaction_record).collect()
}

pub(super) async fn events(
    pool: &PgPool,
    id: &str,
    after_version: i64,
    limit: u32,
) -> Result<Option<Vec<InteractionEvent>>, StoreError> {
    let mut tx = pool.begin_with(super::READ_SNAPSHOT).await?;
    let exists = sqlx::query("SELECT 1 FROM interactions WHERE id = $1")
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?
        .is_some();
    if !exists {
        return Ok(None);
    }
    let rows = sqlx::query(
        "SELECT version, time, actor, change, sessions FROM interaction_events \
         WHERE interaction_id = $1 AND version > $2 ORDER BY version LIMIT $3",
    )
    .bind(id)
    .bind(after_version)
    .bind(i64::from(limit))
    .fetch_all(&mut *tx)
    .await?;
    tx.commit().await?;
    rows.iter()
        .map(|r| rows::interaction_event(id, r))
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

pub(super) async fn delete(
    pool: &PgPool,
    id: &str,
    expected_version: Option<i64>,
    by: &Erasing,
) -> Result<Delete, StoreError> {
    let mut tx = pool.begin().await?;
    let current: Option<i64> =
        sqlx::query("SELECT version FROM interactions WHERE id = $1 FOR UPDATE")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?
            .map(|r| r.try_get("version"))
            .transpose()?;
    let Some(current) = current else {
        return Ok(Delete::NotFound);
    };
    if expected_version.is_some_and(|v| v != current) {
        return Ok(Delete::Stale { current });
    }
    let mut sessions: Vec<String> =
        sqlx::query("SELECT session_id FROM interaction_features WHERE interaction_id = $1")
            .bind(id)
            .fetch_all(&mut *tx)
            .await?
            .iter()
            .map(|r| r.try_get("session_id"))
            .collect::<Result<_, _>>()?;
    // Locked in id order, as every other writer locks sessions.
    sessions.sort_unstable();
    for session in &sessions {
        // A session erased on its own before is simply gone (its erasure was recorded then).
        erase_in(&mut tx, session, None, by, Some(id)).await?;
    }
    sqlx::query("DELETE FROM interactions WHERE id = $1")
        .bind(id)
        .execute(&mut *tx)
        .await?;
    // Remembered answers about the interaction go with it.
    sqlx::query("DELETE FROM idempotency WHERE session_id = $1")
        .bind(id)
        .execute(&mut *tx)
        .await?;
    notify(&mut tx, id, i64::MAX).await?;
    tx.commit().await?;
    Ok(Delete::Done)
}

/// The interaction's event and its live notice.
async fn insert_event(
    tx: &mut Transaction<'_, Postgres>,
    id: &str,
    e: &InteractionEvent,
) -> Result<(), StoreError> {
    notify(tx, id, e.version).await?;
    sqlx::query(
        "INSERT INTO interaction_events (interaction_id, version, time, actor, change, sessions) \
         VALUES ($1, $2, $3, $4, $5, $6)",
    )
    .bind(id)
    .bind(e.version)
    .bind(&e.time)
    .bind(&e.actor)
    .bind(format::encode_interaction_change(e))
    .bind(format::encode_interaction_sessions(e))
    .execute(&mut **tx)
    .await?;
    Ok(())
}
