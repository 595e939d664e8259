//! Interactions in the SQLite file (migration 0009). A creation or erasure is one `BEGIN
//! IMMEDIATE` transaction; changes go through a group commit of their own, beside
//! the sessions' (SQLite serialises the two tasks' transactions): each change and every session
//! append it makes commit together, in a savepoint, or not at all.

use async_trait::async_trait;
use sqlx::sqlite::SqlitePool;
use sqlx::{Acquire, Row, Sqlite, Transaction};

use super::{
    append_in, erase_in, forget_answers_about, holds_live, insert_session, room_for,
    store_remembered,
};
use crate::app::session::Event;
use crate::app::store::{
    Append, Delete, Erasing, InteractionAppend, InteractionEvent, InteractionRecord, ListCursor,
    Remember, SessionRecord, StoreError,
};
use crate::store::commit::{CommitBatch, InteractionJob};
use crate::store::{format, rows};

/// The columns of an interaction row with its features as one JSON object.
const SELECT: &str = "SELECT i.id, i.version, i.created_at, i.created_ms, i.updated_at, \
     i.updated_ms, i.labels, (SELECT json_group_object(f.feature, f.session_id) \
     FROM interaction_features f WHERE f.interaction_id = i.id) AS features \
     FROM interactions i";

pub(super) async fn create(
    pool: &SqlitePool,
    interaction: &InteractionRecord,
    sessions: &[(SessionRecord, Event)],
    event: &InteractionEvent,
    remember: Option<&Remember>,
    max_sessions: Option<u64>,
) -> Result<Append, StoreError> {
    let mut tx = pool.begin_with("BEGIN IMMEDIATE").await?;
    if let Some(r) = remember {
        if holds_live(&mut tx, r).await? {
            return Ok(Append::Duplicate);
        }
        store_remembered(&mut tx, r).await?;
    }
    room_for(&mut tx, max_sessions, sessions.len()).await?;
    for (session, first) in sessions {
        insert_session(&mut tx, session, first).await?;
    }
    let i = interaction;
    sqlx::query(
        "INSERT INTO interactions (id, version, created_at, created_ms, updated_at, updated_ms, \
         labels) VALUES (?, ?, ?, ?, ?, ?, ?)",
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
    for (feature, session) in &i.features {
        sqlx::query(
            "INSERT INTO interaction_features (interaction_id, feature, session_id) \
             VALUES (?, ?, ?)",
        )
        .bind(&i.id)
        .bind(feature)
        .bind(session)
        .execute(&mut *tx)
        .await?;
    }
    for (key, value) in &i.labels {
        sqlx::query("INSERT INTO interaction_labels (interaction_id, key, value) VALUES (?, ?, ?)")
            .bind(&i.id)
            .bind(key)
            .bind(value)
            .execute(&mut *tx)
            .await?;
    }
    insert_event(&mut tx, &i.id, event).await?;
    tx.commit().await?;
    Ok(Append::Done)
}

pub(super) async fn get(
    pool: &SqlitePool,
    id: &str,
) -> Result<Option<InteractionRecord>, StoreError> {
    let row = sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE i.id = ?")))
        .bind(id)
        .fetch_optional(pool)
        .await?;
    row.as_ref().map(rows::interaction_record).transpose()
}

/// The interaction whose features include session `session_id`.
pub(super) async fn of_session(
    pool: &SqlitePool,
    session_id: &str,
) -> Result<Option<InteractionRecord>, StoreError> {
    let sql = format!(
        "{SELECT} WHERE i.id IN (SELECT interaction_id FROM interaction_features \
         WHERE session_id = ?)"
    );
    let row = sqlx::query(sqlx::AssertSqlSafe(sql))
        .bind(session_id)
        .fetch_optional(pool)
        .await?;
    row.as_ref().map(rows::interaction_record).transpose()
}

/// The interactions' group commit: every change waiting is written in one transaction (one
/// `fsync`), each inside a savepoint of its own, so a change that finds its interaction or a
/// session moved is rolled back alone and the others still commit. (Without it, concurrent
/// interaction changes would each wait for SQLite's write lock in turn, sleeping in its busy
/// handler.)
#[async_trait]
impl CommitBatch<InteractionJob> for SqlitePool {
    async fn commit_batch(
        &self,
        jobs: &[InteractionJob],
    ) -> Result<Vec<InteractionAppend>, StoreError> {
        let mut tx = self.begin_with("BEGIN IMMEDIATE").await?;
        let mut outcomes = Vec::with_capacity(jobs.len());
        for job in jobs {
            let mut savepoint = (&mut tx).begin().await?;
            let outcome = append_one(&mut savepoint, job).await?;
            if outcome == InteractionAppend::Done {
                savepoint.commit().await?;
            } else {
                savepoint.rollback().await?;
            }
            outcomes.push(outcome);
        }
        tx.commit().await?;
        Ok(outcomes)
    }
}

/// Writes one interaction change in `tx` (a savepoint): only `Done` leaves anything to keep.
async fn append_one(
    tx: &mut Transaction<'_, Sqlite>,
    job: &InteractionJob,
) -> Result<InteractionAppend, StoreError> {
    let (id, event) = (job.id.as_str(), &job.event);
    if let Some(r) = &job.remember
        && holds_live(tx, r).await?
    {
        return Ok(InteractionAppend::Duplicate);
    }
    let updated = sqlx::query(
        "UPDATE interactions SET version = ?, updated_at = ?, updated_ms = ? \
         WHERE id = ? AND version = ?",
    )
    .bind(event.version)
    .bind(&event.time)
    .bind(job.updated_ms())
    .bind(id)
    .bind(job.expected_version)
    .execute(&mut **tx)
    .await?;
    if updated.rows_affected() != 1 {
        let current: Option<i64> = sqlx::query("SELECT version FROM interactions WHERE id = ?")
            .bind(id)
            .fetch_optional(&mut **tx)
            .await?
            .map(|r| r.try_get("version"))
            .transpose()?;
        return Ok(match current {
            Some(current) => InteractionAppend::Stale { current },
            None => InteractionAppend::NotFound,
        });
    }
    for (session, expected, commit) in &job.sessions {
        if append_in(tx, session, *expected, commit).await? != Append::Done {
            return Ok(InteractionAppend::SessionMoved {
                session: session.clone(),
            });
        }
    }
    insert_event(tx, id, event).await?;
    if let Some(r) = &job.remember {
        store_remembered(tx, r).await?;
    }
    Ok(InteractionAppend::Done)
}

pub(super) async fn list(
    pool: &SqlitePool,
    labels: &[(String, String)],
    after: Option<ListCursor>,
    limit: u32,
) -> Result<Vec<InteractionRecord>, StoreError> {
    let mut q = sqlx::QueryBuilder::<Sqlite>::new(SELECT);
    q.push(" WHERE 1 = 1");
    for (k, v) in labels {
        q.push(" AND i.id IN (SELECT interaction_id FROM interaction_labels WHERE key = ")
            .push_bind(k.clone())
            .push(" AND value = ")
            .push_bind(v.clone())
            .push(")");
    }
    if let Some((ms, id)) = after {
        q.push(" AND (i.created_ms < ")
            .push_bind(ms)
            .push(" OR (i.created_ms = ")
            .push_bind(ms)
            .push(" AND i.id < ")
            .push_bind(id)
            .push("))");
    }
    q.push(" ORDER BY i.created_ms DESC, i.id DESC LIMIT ")
        .push_bind(limit);
    let rows = q.build().fetch_all(pool).await?;
    rows.iter().map(rows::interaction_record).collect()
}

pub(super) async fn events(
    pool: &SqlitePool,
    id: &str,
    after_version: i64,
    limit: u32,
) -> Result<Option<Vec<InteractionEvent>>, StoreError> {
    let mut tx = pool.begin().await?;
    let exists = sqlx::query("SELECT 1 FROM interactions WHERE id = ?")
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?
        .is_some();
    if !exists {
        return Ok(None);
    }
    let rows = sqlx::query(
        "SELECT version, time, actor, change, sessions FROM interaction_events \
         WHERE interaction_id = ? AND version > ? ORDER BY version LIMIT ?",
    )
    .bind(id)
    .bind(after_version)
    .bind(limit)
    .fetch_all(&mut *tx)
    .await?;
    tx.commit().await?;
    rows.iter()
        .map(|r| rows::interaction_event(id, r))
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

pub(super) async fn delete(
    pool: &SqlitePool,
    id: &str,
    expected_version: Option<i64>,
    by: &Erasing,
) -> Result<Delete, StoreError> {
    let mut tx = pool.begin_with("BEGIN IMMEDIATE").await?;
    let current: Option<i64> = sqlx::query("SELECT version FROM interactions WHERE id = ?")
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
    let sessions: Vec<String> =
        sqlx::query("SELECT session_id FROM interaction_features WHERE interaction_id = ?")
            .bind(id)
            .fetch_all(&mut *tx)
            .await?
            .iter()
            .map(|r| r.try_get("session_id"))
            .collect::<Result<_, _>>()?;
    // A session erased on its own before is simply gone (its erasure was recorded then).
    for session in &sessions {
        erase_in(&mut tx, session, None, by, Some(id)).await?;
    }
    sqlx::query("DELETE FROM interactions WHERE id = ?")
        .bind(id)
        .execute(&mut *tx)
        .await?;
    // Remembered answers about the interaction go with it.
    forget_answers_about(&mut tx, id).await?;
    tx.commit().await?;
    Ok(Delete::Done)
}

async fn insert_event(
    tx: &mut Transaction<'_, Sqlite>,
    id: &str,
    e: &InteractionEvent,
) -> Result<(), StoreError> {
    sqlx::query(
        "INSERT INTO interaction_events (interaction_id, version, time, actor, change, sessions) \
         VALUES (?, ?, ?, ?, ?, ?)",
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
