//! The shared backend: PostgreSQL through sqlx, for several `mupqbaf serve` replicas on one
//! database (`--database postgres://…`). Queries are checked at run time, as for SQLite, and the
//! stored documents are the same (`super::format`); the schema is `migrations-postgres/`.
//!
//! **Many writers.** Every write is one transaction that locks what it changes first: an append
//! takes the session's row (`SELECT … FOR UPDATE`), compares its version with the expected one,
//! and only then writes, so of two replicas changing one session from the same version exactly
//! one wins and the other gets [`Append::Stale`]. An idempotency key is claimed with
//! `INSERT … ON CONFLICT … DO UPDATE … WHERE expired`, which waits for a concurrent claim of the
//! same key and then sees it.
//!
//! **The log's sequence.** The last statement before an event's or an erasure's commit takes the
//! next number (`UPDATE log_sequence … RETURNING`); the row lock is held until the commit, so
//! numbers become visible in order (a reader that sees n has seen every lower number). The cost:
//! writers of *different* sessions queue on that row for the length of one commit (a WAL flush),
//! which bounds the whole database's commit rate (docs/SCALING.md, BENCHMARKS.md). So appends are
//! group-committed (`super::commit`), as for SQLite: each replica writes every append waiting
//! in its queue in one transaction, locking their sessions in id order (the same order on every
//! replica, so batches cannot deadlock) and taking one range of numbers for all of them.
//! Interaction changes have a queue of their own (`interactions`).
//!
//! **Session limit.** With `max_sessions` set, a creation takes a transaction-scoped advisory
//! lock ([`CREATE_LOCK`]) before it counts the sessions: creations on every replica queue on it,
//! and each counts (a new statement, so a new snapshot under READ COMMITTED) only after the one
//! before it has committed and released it, so the count and the insert are one step and the
//! limit is exact. Erasures do not take it: one that commits meanwhile only leaves more room.
//!
//! **Live notices across replicas.** Each write sends `pg_notify` in its transaction (delivered
//! at commit); [`SessionStore::follow`] starts a `LISTEN` task that hands them to the process's
//! live feed, so streams on any replica wake for changes made on any other.

use std::collections::HashMap;
use std::str::FromStr;
use std::sync::Mutex;
use std::time::Duration;

use async_trait::async_trait;
use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions, PgSslMode};
use sqlx::{Postgres, Row, Transaction};

use super::commit::{
    CommitBatch, Encoded, EncodedEvent, Fullness, InteractionJob, Queue, Searched, SessionJob,
};
use super::rows::FRAMEWORK_COLUMNS;
use super::{format, rows};
use crate::app::session::{Event, Labels};
use crate::app::store::{
    Append, Commit, Delete, Erasing, ErasureRecord, EventWindow, FrameworkRecord, IdempotencyKey,
    Insert, InteractionAppend, InteractionEvent, InteractionRecord, ListCursor, ListOrder,
    LogEntry, LogFilter, PastDecision, Publish, Remember, Remembered, SessionAppend, SessionFilter,
    SessionRecord, SessionStore, SessionSummaryRecord, StoreError,
};

mod interactions;

/// The PostgreSQL migrations (`migrations-postgres/`), run at every start. sqlx's migrator holds
/// a session advisory lock while it runs, so replicas starting together migrate once.
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("./migrations-postgres");

/// The channel of live notices: payload `"<session id> <version>"`.
const CHANNEL: &str = "mupqbaf_changes";

/// Most expired idempotency records one write purges (as for SQLite).
const PURGE_BATCH: i64 = 64;

/// The key of the advisory lock creations take when the store has a session limit (any number
/// the application uses for nothing else; these are the bytes of "mupqbaf" and 1).
const CREATE_LOCK: i64 = 0x6d75_7071_6261_6601;

/// Read transactions that read more than one statement: one snapshot for all of them.
const READ_SNAPSHOT: &str = "BEGIN ISOLATION LEVEL REPEATABLE READ, READ ONLY";

/// Connection settings beside the URL (the `--database-*` flags).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PgSettings {
    /// Connections in this process's pool.
    pub pool_size: u32,
    /// Statements running longer are cancelled by the server (`statement_timeout`).
    pub statement_timeout: Option<Duration>,
    /// `disable`, `allow`, `prefer`, `require`, `verify-ca` or `verify-full`; `None` keeps the
    /// URL's `sslmode` (default `prefer`).
    pub tls: Option<String>,
    /// Most sessions the database may hold (`--max-sessions`), for either backend: a creation
    /// beyond it is refused with [`StoreError::SessionLimit`]; `None` = no limit.
    pub max_sessions: Option<u64>,
}

/// A pool over one PostgreSQL database, shared with any number of other processes.
#[derive(Debug)]
pub struct PgStore {
    pool: PgPool,
    /// The sessions' group-commit queue.
    appends: Queue<SessionJob>,
    /// The interactions' group-commit queue.
    interaction_changes: Queue<InteractionJob>,
    full: Fullness,
    max_sessions: Option<u64>,
    /// The `LISTEN` task, stopped on [`SessionStore::close`].
    listener: Mutex<Option<tokio::task::JoinHandle<()>>>,
}

/// Whether `database` names a PostgreSQL database (`postgres://` or `postgresql://`).
pub fn is_postgres_url(database: &str) -> bool {
    database.starts_with("postgres://") || database.starts_with("postgresql://")
}

/// `database` with the password of a URL replaced by `***`, for logs.
pub fn redacted(database: &str) -> String {
    let Some((scheme, rest)) = database.split_once("://") else {
        return database.to_string();
    };
    let authority_end = rest.find('/').unwrap_or(rest.len());
    match rest[..authority_end].rsplit_once('@') {
        Some((user_info, host)) if user_info.contains(':') => {
            let user = user_info.split(':').next().unwrap_or("");
            format!("{scheme}://{user}:***@{host}{}", &rest[authority_end..])
        }
        _ => database.to_string(),
    }
}

impl PgStore {
    /// Connects, migrates (once, however many replicas start together) and returns the store.
    pub async fn open(url: &str, settings: &PgSettings) -> Result<Self, StoreError> {
        Self::connect(PgConnectOptions::from_str(url)?, settings).await
    }

    /// [`PgStore::open`] with the connection options already parsed.
    pub(super) async fn connect(
        options: PgConnectOptions,
        settings: &PgSettings,
    ) -> Result<Self, StoreError> {
        let mut options = options.application_name("mupqbaf");
        if let Some(mode) = &settings.tls {
            options = options.ssl_mode(PgSslMode::from_str(mode)?);
        }
        if let Some(t) = settings.statement_timeout {
            options = options.options([("statement_timeout", format!("{}ms", t.as_millis()))]);
        }
        let pool = PgPoolOptions::new()
            .max_connections(settings.pool_size.max(1))
            .acquire_timeout(Duration::from_secs(10))
            .connect_with(options)
            .await?;
        MIGRATOR.run(&pool).await?;
        let full = Fullness::default();
        Ok(Self {
            appends: Queue::start(pool.clone(), full.clone()),
            interaction_changes: Queue::start(pool.clone(), full.clone()),
            pool,
            full,
            max_sessions: settings.max_sessions,
            listener: Mutex::new(None),
        })
    }

    /// The pool, for tests that look at the rows themselves.
    #[cfg(test)]
    pub(super) fn pool(&self) -> &PgPool {
        &self.pool
    }
}

/// Refuses, with [`StoreError::SessionLimit`], to add `adding` sessions when that would make
/// more than `limit`: takes [`CREATE_LOCK`] (held to the end of `tx`), then counts, stopping at
/// the limit so the count costs no more than the limit. Returning the error drops, and so rolls
/// back, the transaction.
async fn room_for(
    tx: &mut Transaction<'_, Postgres>,
    limit: Option<u64>,
    adding: usize,
) -> Result<(), StoreError> {
    let Some(limit) = limit else { return Ok(()) };
    sqlx::query("SELECT pg_advisory_xact_lock($1)")
        .bind(CREATE_LOCK)
        .execute(&mut **tx)
        .await?;
    let bound = i64::try_from(limit).unwrap_or(i64::MAX);
    let held: i64 =
        sqlx::query("SELECT COUNT(*) AS n FROM (SELECT 1 FROM sessions LIMIT $1) AS held")
            .bind(bound)
            .fetch_one(&mut **tx)
            .await?
            .try_get("n")?;
    if super::over_limit(held, adding, limit) {
        return Err(StoreError::SessionLimit { limit });
    }
    Ok(())
}

#[async_trait]
impl SessionStore for PgStore {
    async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        self.full.check()
    }

    async fn close(&self) {
        if let Some(task) = self
            .listener
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            task.abort();
        }
        self.pool.close().await;
    }

    /// Other replicas write the same database.
    fn exclusive(&self) -> bool {
        false
    }

    fn follow(&self, publish: Publish) {
        let pool = self.pool.clone();
        let task = tokio::spawn(listen(pool, publish));
        if let Some(old) = self
            .listener
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .replace(task)
        {
            old.abort();
        }
    }

    async fn ensure_frameworks(&self, frameworks: &[FrameworkRecord]) -> Result<(), StoreError> {
        // Replicas starting together insert the same rows: the loser of each waits for the
        // winner's commit and then does nothing.
        let mut tx = self.pool.begin().await?;
        for f in frameworks {
            if insert_first(&mut tx, f).await? {
                insert_revision(&mut tx, f).await?;
            }
        }
        tx.commit().await?;
        Ok(())
    }

    async fn insert_framework(
        &self,
        f: &FrameworkRecord,
        remember: Option<&Remember>,
    ) -> Result<Insert, StoreError> {
        let mut tx = self.pool.begin().await?;
        if let Some(r) = remember
            && !claim_key(&mut tx, r).await?
        {
            return Ok(Insert::Duplicate);
        }
        // Returns from here on without a commit roll back with the claim.
        if f.revision == 1 {
            if !insert_first(&mut tx, f).await? {
                return Ok(Insert::Exists);
            }
        } else {
            // The row lock orders concurrent revisions: the second re-reads `revision` after
            // the first commits and finds it moved.
            let done =
                sqlx::query("UPDATE frameworks SET revision = $2 WHERE id = $1 AND revision = $3")
                    .bind(&f.def.id)
                    .bind(f.revision)
                    .bind(f.revision - 1)
                    .execute(&mut *tx)
                    .await?;
            if done.rows_affected() == 0 {
                let current: Option<i64> =
                    sqlx::query_scalar("SELECT revision FROM frameworks WHERE id = $1")
                        .bind(&f.def.id)
                        .fetch_optional(&mut *tx)
                        .await?;
                return Ok(Insert::Stale {
                    current: current.unwrap_or(0),
                });
            }
        }
        insert_revision(&mut tx, f).await?;
        tx.commit().await?;
        Ok(Insert::Done)
    }

    async fn framework(&self, id: &str) -> Result<Option<FrameworkRecord>, StoreError> {
        let row = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT {FRAMEWORK_COLUMNS} FROM frameworks f JOIN framework_revisions r \
             ON r.framework = f.id AND r.revision = f.revision WHERE f.id = $1"
        )))
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        row.map(|r| rows::framework_record(&r)).transpose()
    }

    async fn framework_at(
        &self,
        id: &str,
        revision: i64,
    ) -> Result<Option<FrameworkRecord>, StoreError> {
        let row = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT {FRAMEWORK_COLUMNS} FROM frameworks f JOIN framework_revisions r \
             ON r.framework = f.id WHERE f.id = $1 AND r.revision = $2"
        )))
        .bind(id)
        .bind(revision)
        .fetch_optional(&self.pool)
        .await?;
        row.map(|r| rows::framework_record(&r)).transpose()
    }

    async fn framework_revisions(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError> {
        let rows = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT {FRAMEWORK_COLUMNS} FROM frameworks f JOIN framework_revisions r \
             ON r.framework = f.id WHERE f.id = $1 AND r.revision > $2 \
             ORDER BY r.revision LIMIT $3"
        )))
        .bind(id)
        .bind(after)
        .bind(i64::from(limit))
        .fetch_all(&self.pool)
        .await?;
        rows.iter().map(rows::framework_record).collect()
    }

    async fn frameworks(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, StoreError> {
        let rows = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT {FRAMEWORK_COLUMNS} FROM frameworks f JOIN framework_revisions r \
             ON r.framework = f.id AND r.revision = f.revision \
             WHERE ($1::text IS NULL OR f.id > $1) ORDER BY f.id LIMIT $2"
        )))
        .bind(after)
        .bind(i64::from(limit))
        .fetch_all(&self.pool)
        .await?;
        rows.iter().map(rows::framework_record).collect()
    }

    async fn create(
        &self,
        session: &SessionRecord,
        event: &Event,
        remember: Option<&Remember>,
    ) -> Result<Append, StoreError> {
        let mut tx = self.pool.begin().await?;
        if let Some(r) = remember
            && !claim_key(&mut tx, r).await?
        {
            return Ok(Append::Duplicate);
        }
        room_for(&mut tx, self.max_sessions, 1).await?;
        insert_session(&mut tx, session).await?;
        let seq = reserve_seq(&mut tx, 1).await?;
        insert_first_event(&mut tx, session, event, seq).await?;
        tx.commit().await?;
        Ok(Append::Done)
    }

    async fn recall(
        &self,
        key: &IdempotencyKey,
        expired_before_ms: i64,
    ) -> Result<Option<Remembered>, StoreError> {
        let row = sqlx::query(
            "SELECT fingerprint, status, headers, body, created_ms, session_id, body_version \
             FROM idempotency \
             WHERE scope = $1 AND principal = $2 AND key = $3 AND created_ms >= $4",
        )
        .bind(&key.scope)
        .bind(&key.principal)
        .bind(&key.key)
        .bind(expired_before_ms)
        .fetch_optional(&self.pool)
        .await?;
        row.map(|r| rows::remembered(key, &r)).transpose()
    }

    async fn load(&self, id: &str) -> Result<Option<SessionRecord>, StoreError> {
        let mut tx = self.pool.begin_with(READ_SNAPSHOT).await?;
        let row = sqlx::query(
            "SELECT s.id, s.framework, s.framework_revision, s.version, s.decision, s.created_at, \
             s.created_ms, \
             s.updated_at, s.updated_ms, c.version AS checkpoint, c.snapshot \
             FROM sessions s JOIN checkpoints c ON c.session_id = s.id WHERE s.id = $1",
        )
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else { return Ok(None) };
        let meta = rows::session_meta(&row)?;
        let checkpoint: i64 = row.try_get("checkpoint")?;
        let changes = changes_between(&mut tx, id, checkpoint, meta.version).await?;
        tx.commit().await?;
        if checkpoint + changes.len() as i64 != meta.version {
            return Err(StoreError::Backend(
                format!(
                    "session {id} is at version {} but its checkpoint {checkpoint} is followed by {} events",
                    meta.version,
                    changes.len()
                )
                .into(),
            ));
        }
        let snapshot: String = row.try_get("snapshot")?;
        let decision: String = row.try_get("decision")?;
        Ok(Some(SessionRecord {
            snapshot: format::decode_snapshot(&meta.id, &snapshot)?,
            since: changes,
            decision: format::decode_decision(&meta.id, &decision)?,
            meta,
        }))
    }

    async fn count(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query("SELECT COUNT(*) AS n FROM sessions")
            .fetch_one(&self.pool)
            .await?
            .try_get("n")?;
        Ok(u64::try_from(n).unwrap_or(0))
    }

    async fn version(&self, id: &str) -> Result<Option<i64>, StoreError> {
        let row = sqlx::query("SELECT version FROM sessions WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|r| r.try_get("version")).transpose()?)
    }

    async fn append(
        &self,
        id: &str,
        expected_version: i64,
        commit: Commit,
    ) -> Result<Append, StoreError> {
        let job = SessionJob::new(id, expected_version, &commit);
        self.appends.submit(job).await
    }

    async fn delete(
        &self,
        id: &str,
        expected_version: Option<i64>,
        by: &Erasing,
    ) -> Result<Delete, StoreError> {
        let mut tx = self.pool.begin().await?;
        let outcome = erase_in(&mut tx, id, expected_version, by, None).await?;
        if outcome == Delete::Done {
            tx.commit().await?;
        }
        Ok(outcome)
    }

    async fn erasures(
        &self,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<ErasureRecord>, StoreError> {
        let rows = sqlx::query(
            "SELECT seq, session_id, framework, label_keys, events, actor, on_behalf_of, \
             erased_at, interaction_id FROM erasures WHERE ($1::bigint IS NULL OR seq < $1) \
             ORDER BY seq DESC LIMIT $2",
        )
        .bind(before)
        .bind(i64::from(limit))
        .fetch_all(&self.pool)
        .await?;
        rows.iter().map(rows::erasure_record).collect()
    }

    async fn list(
        &self,
        filter: &SessionFilter,
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<SessionSummaryRecord>, StoreError> {
        let key = match filter.order {
            ListOrder::Created => "s.created_ms",
            ListOrder::Updated => "s.updated_ms",
        };
        let mut q = sqlx::QueryBuilder::<Postgres>::new(
            "SELECT s.id, s.framework, s.framework_revision, s.version, s.decision, s.created_at, \
             s.created_ms, \
             s.updated_at, s.updated_ms, s.preferences, \
             (SELECT json_object_agg(l.key, l.value)::text FROM session_labels l \
              WHERE l.session_id = s.id) AS labels \
             FROM sessions s WHERE TRUE",
        );
        if let Some(f) = &filter.framework {
            q.push(" AND s.framework = ").push_bind(f.clone());
        }
        if let Some(status) = filter.status {
            q.push(" AND s.status = ")
                .push_bind(format::status_text(status));
        }
        if let Some(selected) = &filter.selected {
            q.push(" AND s.selected = ").push_bind(selected.clone());
        }
        if let Some(after) = filter.updated_after_ms {
            q.push(" AND s.updated_ms > ").push_bind(after);
        }
        if let Some(before) = filter.updated_before_ms {
            q.push(" AND s.updated_ms < ").push_bind(before);
        }
        for (k, v) in &filter.labels {
            q.push(" AND s.id IN (SELECT session_id FROM session_labels WHERE key = ")
                .push_bind(k.clone())
                .push(" AND value = ")
                .push_bind(v.clone())
                .push(")");
        }
        if let Some((ms, id)) = after {
            // A row comparison walks the (key DESC, id DESC) index.
            q.push(format_args!(" AND ({key}, s.id) < ("))
                .push_bind(ms)
                .push(", ")
                .push_bind(id)
                .push(")");
        }
        q.push(format_args!(" ORDER BY {key} DESC, s.id DESC LIMIT "))
            .push_bind(i64::from(limit));
        let rows = q.build().fetch_all(&self.pool).await?;
        rows.iter()
            .map(|r| {
                let meta = rows::session_meta(r)?;
                let decision: String = r.try_get("decision")?;
                let preferences: String = r.try_get("preferences")?;
                let labels: Option<String> = r.try_get("labels")?;
                Ok(SessionSummaryRecord {
                    decision: format::decode_decision(&meta.id, &decision)?,
                    labels: match labels {
                        Some(json) => format::decode_labels(&meta.id, &json)?,
                        None => Labels::new(),
                    },
                    preferences: format::decode_preferences(&meta.id, &preferences)?,
                    meta,
                })
            })
            .collect()
    }

    async fn events_in(
        &self,
        id: &str,
        window: EventWindow,
        limit: u32,
    ) -> Result<Option<Vec<Event>>, StoreError> {
        let mut tx = self.pool.begin_with(READ_SNAPSHOT).await?;
        if sqlx::query("SELECT 1 FROM sessions WHERE id = $1")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?
            .is_none()
        {
            return Ok(None);
        }
        let sql = if window.descending {
            "SELECT version, time, actor, change, decision FROM events \
             WHERE session_id = $1 AND version > $2 AND ($3::bigint IS NULL OR version < $3) \
             ORDER BY version DESC LIMIT $4"
        } else {
            "SELECT version, time, actor, change, decision FROM events \
             WHERE session_id = $1 AND version > $2 AND ($3::bigint IS NULL OR version < $3) \
             ORDER BY version LIMIT $4"
        };
        let rows = sqlx::query(sql)
            .bind(id)
            .bind(window.after)
            .bind(window.before)
            .bind(i64::from(limit))
            .fetch_all(&mut *tx)
            .await?;
        tx.commit().await?;
        let events = rows
            .iter()
            .map(|r| rows::event(id, r))
            .collect::<Result<_, StoreError>>()?;
        Ok(Some(events))
    }

    async fn past_decision(&self, decision_id: &str) -> Result<Option<PastDecision>, StoreError> {
        let mut tx = self.pool.begin_with(READ_SNAPSHOT).await?;
        let row = sqlx::query(
            "SELECT e.session_id, e.version, e.time, e.decision, s.framework, \
             c.version AS checkpoint, c.snapshot \
             FROM events e JOIN sessions s ON s.id = e.session_id \
             JOIN checkpoints c ON c.session_id = e.session_id WHERE e.decision_id = $1",
        )
        .bind(decision_id)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else { return Ok(None) };
        let session_id: String = row.try_get("session_id")?;
        let version: i64 = row.try_get("version")?;
        let checkpoint: i64 = row.try_get("checkpoint")?;
        // Only the latest checkpoint is kept; one past this version cannot be used.
        let base_version = if checkpoint <= version { checkpoint } else { 0 };
        let changes = changes_between(&mut tx, &session_id, base_version, version).await?;
        tx.commit().await?;
        let base = if base_version > 0 {
            let snapshot: String = row.try_get("snapshot")?;
            Some(format::decode_snapshot(&session_id, &snapshot)?)
        } else {
            None
        };
        let decision: String = row.try_get("decision")?;
        Ok(Some(PastDecision {
            decision: format::decode_decision(&format!("{session_id} v{version}"), &decision)?,
            framework: row.try_get("framework")?,
            time: row.try_get("time")?,
            session_id,
            version,
            base,
            changes,
        }))
    }

    async fn last_seq(&self) -> Result<i64, StoreError> {
        Ok(sqlx::query("SELECT last FROM log_sequence WHERE id = 1")
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.try_get("last"))
            .transpose()?
            .unwrap_or(0))
    }

    async fn log_after(
        &self,
        after: i64,
        filter: &LogFilter,
        limit: u32,
    ) -> Result<Vec<LogEntry>, StoreError> {
        // As for SQLite: two range scans on the log's number, each bounded by the limit, merged;
        // label conditions read the labels after the event and after the one before it.
        let limit = i64::from(limit);
        let mut q = sqlx::QueryBuilder::<Postgres>::new(
            "SELECT * FROM (SELECT e.log_seq, e.session_id, s.framework, e.version, e.time, \
             e.actor, e.change, e.decision FROM events e JOIN sessions s ON s.id = e.session_id",
        );
        if !filter.labels.is_empty() {
            q.push(
                " LEFT JOIN events p ON p.session_id = e.session_id AND p.version = e.version - 1",
            );
        }
        q.push(" WHERE e.log_seq > ").push_bind(after);
        if let Some(f) = &filter.framework {
            q.push(" AND s.framework = ").push_bind(f.clone());
        }
        if let Some(status) = filter.status {
            q.push(" AND (e.decision::jsonb ->> 'status') = ")
                .push_bind(format::status_text(status));
        }
        if let Some(selected) = &filter.selected {
            q.push(" AND (e.decision::jsonb ->> 'selected') = ")
                .push_bind(selected.clone());
        }
        if !filter.labels.is_empty() {
            for (i, side) in ["e", "p"].into_iter().enumerate() {
                q.push(if i == 0 { " AND ((TRUE" } else { ") OR (TRUE" });
                for (k, v) in &filter.labels {
                    q.push(format_args!(" AND ({side}.labels::jsonb ->> "))
                        .push_bind(k.clone())
                        .push(") = ")
                        .push_bind(v.clone());
                }
            }
            q.push("))");
        }
        q.push(" ORDER BY e.log_seq LIMIT ")
            .push_bind(limit)
            .push(
                ") AS changes UNION ALL SELECT * FROM (SELECT r.log_seq, r.session_id, \
                 r.framework, NULL::bigint, r.erased_at, NULL::text, NULL::text, NULL::text \
                 FROM erasures r WHERE r.log_seq > ",
            )
            .push_bind(after);
        if let Some(f) = &filter.framework {
            q.push(" AND r.framework = ").push_bind(f.clone());
        }
        q.push(" ORDER BY r.log_seq LIMIT ")
            .push_bind(limit)
            .push(") AS erased ORDER BY 1 LIMIT ")
            .push_bind(limit);
        let rows = q.build().fetch_all(&self.pool).await?;
        rows.iter().map(rows::log_entry).collect()
    }

    async fn create_interaction(
        &self,
        interaction: &InteractionRecord,
        sessions: &[(SessionRecord, Event)],
        event: &InteractionEvent,
        remember: Option<&Remember>,
    ) -> Result<Append, StoreError> {
        let limit = self.max_sessions;
        let done =
            interactions::create(&self.pool, interaction, sessions, event, remember, limit).await;
        self.full.track(done)
    }

    async fn interaction(&self, id: &str) -> Result<Option<InteractionRecord>, StoreError> {
        interactions::get(&self.pool, id).await
    }

    async fn interaction_of(
        &self,
        session_id: &str,
    ) -> Result<Option<InteractionRecord>, StoreError> {
        interactions::of_session(&self.pool, session_id).await
    }

    async fn append_interaction(
        &self,
        id: &str,
        expected_version: i64,
        event: &InteractionEvent,
        sessions: &[SessionAppend],
        remember: Option<&Remember>,
    ) -> Result<InteractionAppend, StoreError> {
        let job = InteractionJob::new(id, expected_version, event, sessions, remember);
        self.interaction_changes.submit(job).await
    }

    async fn interactions(
        &self,
        labels: &[(String, String)],
        after: Option<ListCursor>,
        limit: u32,
    ) -> Result<Vec<InteractionRecord>, StoreError> {
        interactions::list(&self.pool, labels, after, limit).await
    }

    async fn interaction_events(
        &self,
        id: &str,
        after_version: i64,
        limit: u32,
    ) -> Result<Option<Vec<InteractionEvent>>, StoreError> {
        interactions::events(&self.pool, id, after_version, limit).await
    }

    async fn delete_interaction(
        &self,
        id: &str,
        expected_version: Option<i64>,
        by: &Erasing,
    ) -> Result<Delete, StoreError> {
        interactions::delete(&self.pool, id, expected_version, by).await
    }
}

/// The sessions' group commit: appends, each checked against its expected version.
#[async_trait]
impl CommitBatch<SessionJob> for PgPool {
    /// Writes the batch in one transaction. Each append is checked against its expected version
    /// on its own (two on one session chain); a stale one writes nothing.
    async fn commit_batch(&self, jobs: &[SessionJob]) -> Result<Vec<Append>, StoreError> {
        let mut tx = self.begin().await?;
        let ids = jobs.iter().map(|j| j.id.as_str()).collect();
        let mut current = lock_versions(&mut tx, LOCK_SESSIONS, ids).await?;
        let mut outcomes = Vec::with_capacity(jobs.len());
        let mut done = Vec::with_capacity(jobs.len());
        let mut purge_before = None;
        for job in jobs {
            let c = &job.commit;
            let Some(at) = current.get_mut(&job.id) else {
                outcomes.push(Append::NotFound);
                continue;
            };
            if *at != job.expected_version {
                outcomes.push(Append::Stale { current: *at });
                continue;
            }
            if let Some(r) = &c.remember {
                purge_before = purge_before.max(Some(r.expired_before_ms));
                if !claim_key(&mut tx, r).await? {
                    outcomes.push(Append::Duplicate);
                    continue;
                }
            }
            let version = job.expected_version + 1;
            *at = version;
            update_locked(&mut tx, &job.id, version, c).await?;
            outcomes.push(Append::Done);
            done.push((job, version));
        }
        if let Some(before) = purge_before {
            purge_expired(&mut tx, before).await?;
        }
        if !done.is_empty() {
            // One range of numbers for the batch, taken last, in arrival order (so each
            // session's versions are numbered in order).
            let done: Vec<(&str, i64, &Encoded)> = done
                .into_iter()
                .map(|(job, version)| (job.id.as_str(), version, &job.commit))
                .collect();
            insert_events(&mut tx, &done).await?;
        }
        tx.commit().await?;
        Ok(outcomes)
    }
}

/// Locks every session of a batch, in id order, by one statement.
pub(super) const LOCK_SESSIONS: &str =
    "SELECT id, version FROM sessions WHERE id = ANY($1) ORDER BY id FOR UPDATE";

/// Runs `lock` (a `SELECT id, version … WHERE id = ANY($1) ORDER BY id FOR UPDATE`) over `ids`:
/// the rows are locked in id order, the order every writer locks them in, so two writers
/// cannot deadlock. Each found id's version; a missing id is not in the map.
pub(super) async fn lock_versions(
    tx: &mut Transaction<'_, Postgres>,
    lock: &'static str,
    mut ids: Vec<&str>,
) -> Result<HashMap<String, i64>, StoreError> {
    ids.sort_unstable();
    ids.dedup();
    let rows = sqlx::query(lock).bind(&ids).fetch_all(&mut **tx).await?;
    let mut versions = HashMap::with_capacity(rows.len());
    for r in &rows {
        versions.insert(
            r.try_get::<String, _>("id")?,
            r.try_get::<i64, _>("version")?,
        );
    }
    Ok(versions)
}

/// Inserts framework `f` (its `frameworks` row) in `tx` unless its id is taken: true when it was
/// inserted.
async fn insert_first(
    tx: &mut Transaction<'_, Postgres>,
    f: &FrameworkRecord,
) -> Result<bool, StoreError> {
    let done = sqlx::query(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES ($1, $2, $3, $4) \
         ON CONFLICT (id) DO NOTHING",
    )
    .bind(&f.def.id)
    .bind(format::encode_framework(&f.def))
    .bind(f.builtin)
    .bind(&f.created_at)
    .execute(&mut **tx)
    .await?;
    Ok(done.rows_affected() == 1)
}

/// Writes revision `f.revision` of framework `f` in `tx`.
async fn insert_revision(
    tx: &mut Transaction<'_, Postgres>,
    f: &FrameworkRecord,
) -> Result<(), StoreError> {
    sqlx::query(
        "INSERT INTO framework_revisions (framework, revision, spec, tests, actor, note, \
         created_at) VALUES ($1, $2, $3, $4, $5, $6, $7)",
    )
    .bind(&f.def.id)
    .bind(f.revision)
    .bind(format::encode_framework(&f.def))
    .bind(&f.tests)
    .bind(&f.actor)
    .bind(&f.note)
    .bind(&f.created_at)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

/// Writes a new session's rows (not its event) in `tx`.
async fn insert_session(
    tx: &mut Transaction<'_, Postgres>,
    session: &SessionRecord,
) -> Result<(), StoreError> {
    let m = &session.meta;
    let snapshot = format::encode_snapshot(&session.snapshot);
    let decision = format::encode_decision(&session.decision);
    let searched = Searched::new(&session.decision);
    sqlx::query(
        "INSERT INTO sessions (id, framework, version, decision, created_at, created_ms, \
         updated_at, updated_ms, status, selected, preferences, framework_revision) \
         VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12)",
    )
    .bind(&m.id)
    .bind(&m.framework)
    .bind(m.version)
    .bind(decision)
    .bind(&m.created_at)
    .bind(m.created_ms)
    .bind(&m.updated_at)
    .bind(m.updated_ms)
    .bind(searched.status)
    .bind(searched.selected)
    .bind(format::encode_preferences(&session.snapshot.preferences))
    .bind(m.framework_revision)
    .execute(&mut **tx)
    .await?;
    insert_labels(tx, &m.id, &session.snapshot.labels).await?;
    sqlx::query("INSERT INTO checkpoints (session_id, version, snapshot) VALUES ($1, $2, $3)")
        .bind(&m.id)
        .bind(m.version)
        .bind(snapshot)
        .execute(&mut **tx)
        .await?;
    Ok(())
}

/// A new session's creation event, numbered `seq`.
async fn insert_first_event(
    tx: &mut Transaction<'_, Postgres>,
    session: &SessionRecord,
    event: &Event,
    seq: i64,
) -> Result<(), StoreError> {
    let labels = format::encode_labels(&session.snapshot.labels);
    let event = EncodedEvent::new(event);
    insert_event(tx, &session.meta.id, &event, Some(&labels), seq).await
}

/// Writes a session's change to `version` in `tx`, its row locked and checked by the caller;
/// the event is written by [`insert_events`], after the log's numbers are taken.
async fn update_locked(
    tx: &mut Transaction<'_, Postgres>,
    id: &str,
    version: i64,
    c: &Encoded,
) -> Result<(), StoreError> {
    sqlx::query(
        "UPDATE sessions SET version = $1, decision = $2, updated_at = $3, status = $4, \
         selected = $5, updated_ms = $6, preferences = COALESCE($7, preferences) \
         WHERE id = $8",
    )
    .bind(version)
    .bind(&c.decision)
    .bind(&c.updated_at)
    .bind(c.searched.status)
    .bind(&c.searched.selected)
    .bind(c.updated_ms)
    .bind(&c.preferences)
    .bind(id)
    .execute(&mut **tx)
    .await?;
    if let Some(snapshot) = &c.checkpoint {
        sqlx::query("UPDATE checkpoints SET version = $1, snapshot = $2 WHERE session_id = $3")
            .bind(version)
            .bind(snapshot)
            .bind(id)
            .execute(&mut **tx)
            .await?;
    }
    if let Some(labels) = &c.labels {
        sqlx::query("DELETE FROM session_labels WHERE session_id = $1")
            .bind(id)
            .execute(&mut **tx)
            .await?;
        insert_labels(tx, id, labels).await?;
    }
    Ok(())
}

/// The events of changes written by [`update_locked`] (session, new version, commit), with
/// one range of the log's numbers taken for them, in their order.
async fn insert_events(
    tx: &mut Transaction<'_, Postgres>,
    done: &[(&str, i64, &Encoded)],
) -> Result<(), StoreError> {
    let last = reserve_seq(tx, done.len() as i64).await?;
    let first = last - done.len() as i64 + 1;
    for (k, (id, version, c)) in done.iter().enumerate() {
        let labels = c.labels_json.as_deref();
        insert_event(tx, id, &c.event_at(*version), labels, first + k as i64).await?;
    }
    Ok(())
}

/// Deletes a session (at `expected_version`, when given) with its events and keys, and writes
/// its erasure record (naming `interaction` when it goes with one), in `tx`. Only `Done`
/// wrote anything.
async fn erase_in(
    tx: &mut Transaction<'_, Postgres>,
    id: &str,
    expected_version: Option<i64>,
    by: &Erasing,
    interaction: Option<&str>,
) -> Result<Delete, StoreError> {
    let found = sqlx::query("SELECT framework, version FROM sessions WHERE id = $1 FOR UPDATE")
        .bind(id)
        .fetch_optional(&mut **tx)
        .await?;
    let Some(found) = found else {
        return Ok(Delete::NotFound);
    };
    let current: i64 = found.try_get("version")?;
    if expected_version.is_some_and(|v| v != current) {
        return Ok(Delete::Stale { current });
    }
    let framework: String = found.try_get("framework")?;
    // What the record keeps is read under the row lock, so it counts exactly what goes; the
    // keys of the labels, never their values (which may name a person).
    let counted = sqlx::query(
        "SELECT (SELECT COUNT(*) FROM events WHERE session_id = $1) AS n, \
         (SELECT COALESCE(json_agg(key ORDER BY key), '[]')::text FROM session_labels \
          WHERE session_id = $1) AS keys",
    )
    .bind(id)
    .fetch_one(&mut **tx)
    .await?;
    let events: i64 = counted.try_get("n")?;
    let label_keys: String = counted.try_get("keys")?;
    sqlx::query("DELETE FROM sessions WHERE id = $1")
        .bind(id)
        .execute(&mut **tx)
        .await?;
    sqlx::query("DELETE FROM idempotency WHERE session_id = $1")
        .bind(id)
        .execute(&mut **tx)
        .await?;
    let seq = reserve_seq(tx, 1).await?;
    sqlx::query(
        "INSERT INTO erasures (session_id, framework, label_keys, events, actor, \
         on_behalf_of, erased_at, log_seq, interaction_id) \
         VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
    )
    .bind(id)
    .bind(framework)
    .bind(label_keys)
    .bind(events)
    .bind(&by.actor)
    .bind(&by.on_behalf_of)
    .bind(&by.at)
    .bind(seq)
    .bind(interaction)
    .execute(&mut **tx)
    .await?;
    notify(tx, id, i64::MAX).await?;
    Ok(Delete::Done)
}

/// Hands the notices of every replica's commits to `publish` until the store closes. After a
/// lost connection the listener reconnects; notices sent meanwhile are gone, but nothing a
/// stream sends depends on them: it reads the log, and the next notice of its session wakes it.
async fn listen(pool: PgPool, publish: Publish) {
    loop {
        let mut listener = match PgListener::connect_with(&pool).await {
            Ok(l) => l,
            Err(e) => {
                if pool.is_closed() {
                    return;
                }
                tracing::warn!(error = %e, "live notices: cannot connect; retrying");
                tokio::time::sleep(Duration::from_secs(1)).await;
                continue;
            }
        };
        if let Err(e) = listener.listen(CHANNEL).await {
            tracing::warn!(error = %e, "live notices: LISTEN failed; retrying");
            tokio::time::sleep(Duration::from_secs(1)).await;
            continue;
        }
        loop {
            match listener.try_recv().await {
                Ok(Some(n)) => {
                    if let Some((id, version)) = n.payload().split_once(' ')
                        && let Ok(version) = version.parse::<i64>()
                    {
                        publish(id, version);
                    }
                }
                // The connection was lost and is re-established by the next call.
                Ok(None) => tracing::warn!("live notices: connection lost; reconnecting"),
                Err(e) => {
                    if pool.is_closed() {
                        return;
                    }
                    tracing::warn!(error = %e, "live notices: receive failed; reconnecting");
                    tokio::time::sleep(Duration::from_secs(1)).await;
                    break;
                }
            }
        }
    }
}

/// The changes of a session's events after `after` up to `upto`, in order.
async fn changes_between(
    tx: &mut Transaction<'_, Postgres>,
    id: &str,
    after: i64,
    upto: i64,
) -> Result<Vec<crate::app::session::Change>, StoreError> {
    let rows = sqlx::query(
        "SELECT version, change FROM events WHERE session_id = $1 AND version > $2 \
         AND version <= $3 ORDER BY version",
    )
    .bind(id)
    .bind(after)
    .bind(upto)
    .fetch_all(&mut **tx)
    .await?;
    rows.iter()
        .map(|r| {
            let version: i64 = r.try_get("version")?;
            let change: String = r.try_get("change")?;
            format::decode_change(&format!("{id} v{version}"), &change)
        })
        .collect()
}

/// Stores the response of `r` under its key unless the key holds a live one: false then. A
/// concurrent claim of the same key (another replica) is waited for, and then seen.
async fn claim_key(tx: &mut Transaction<'_, Postgres>, r: &Remember) -> Result<bool, StoreError> {
    let rec = &r.record;
    let headers = serde_json::to_string(&rec.response.headers).unwrap_or_else(|_| "[]".into());
    let claimed = sqlx::query(
        "INSERT INTO idempotency (scope, principal, key, fingerprint, status, headers, body, \
         created_ms, session_id, body_version) \
         VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $11) \
         ON CONFLICT (scope, principal, key) DO UPDATE SET fingerprint = EXCLUDED.fingerprint, \
         status = EXCLUDED.status, headers = EXCLUDED.headers, body = EXCLUDED.body, \
         created_ms = EXCLUDED.created_ms, session_id = EXCLUDED.session_id, \
         body_version = EXCLUDED.body_version \
         WHERE idempotency.created_ms < $10",
    )
    .bind(&rec.key.scope)
    .bind(&rec.key.principal)
    .bind(&rec.key.key)
    .bind(&rec.fingerprint)
    .bind(i64::from(rec.response.status))
    .bind(headers)
    .bind(&rec.response.body)
    .bind(rec.created_ms)
    .bind(&r.session)
    .bind(r.expired_before_ms)
    .bind(rec.response.body_from.as_ref().map(|at| at.version))
    .execute(&mut **tx)
    .await?;
    Ok(claimed.rows_affected() == 1)
}

/// Deletes a few expired idempotency records; rows another writer is purging are skipped, not
/// waited for.
async fn purge_expired(tx: &mut Transaction<'_, Postgres>, before: i64) -> Result<(), StoreError> {
    sqlx::query(
        "DELETE FROM idempotency WHERE ctid IN (SELECT ctid FROM idempotency \
         WHERE created_ms < $1 LIMIT $2 FOR UPDATE SKIP LOCKED)",
    )
    .bind(before)
    .bind(PURGE_BATCH)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

async fn insert_labels(
    tx: &mut Transaction<'_, Postgres>,
    session_id: &str,
    labels: &Labels,
) -> Result<(), StoreError> {
    if labels.is_empty() {
        return Ok(());
    }
    let (keys, values): (Vec<&str>, Vec<&str>) =
        labels.iter().map(|(k, v)| (k.as_str(), v.as_str())).unzip();
    sqlx::query(
        "INSERT INTO session_labels (session_id, key, value) \
         SELECT $1, k, v FROM UNNEST($2::text[], $3::text[]) AS l (k, v)",
    )
    .bind(session_id)
    .bind(keys)
    .bind(values)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

/// The next `n` numbers of the log's sequence; the last of them. Taken last in the
/// transaction: the row stays locked until the commit, so every other writer waits for one
/// commit, not for a whole transaction.
async fn reserve_seq(tx: &mut Transaction<'_, Postgres>, n: i64) -> Result<i64, StoreError> {
    Ok(
        sqlx::query("UPDATE log_sequence SET last = last + $1 WHERE id = 1 RETURNING last")
            .bind(n)
            .fetch_one(&mut **tx)
            .await?
            .try_get("last")?,
    )
}

/// A live notice, delivered to every listening replica when the transaction commits.
async fn notify(
    tx: &mut Transaction<'_, Postgres>,
    session_id: &str,
    version: i64,
) -> Result<(), StoreError> {
    sqlx::query("SELECT pg_notify($1, $2)")
        .bind(CHANNEL)
        .bind(format!("{session_id} {version}"))
        .execute(&mut **tx)
        .await?;
    Ok(())
}

/// Inserts an event numbered `seq` with the session's labels after it (`labels` when the event
/// changed them, else the previous event's), and its notice.
async fn insert_event(
    tx: &mut Transaction<'_, Postgres>,
    session_id: &str,
    e: &EncodedEvent,
    labels: Option<&str>,
    seq: i64,
) -> Result<(), StoreError> {
    notify(tx, session_id, e.version).await?;
    sqlx::query(
        "INSERT INTO events (session_id, version, time, actor, change, decision, decision_id, \
         log_seq, labels) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, COALESCE($9, \
         (SELECT labels FROM events WHERE session_id = $1 AND version = $2 - 1), '{}'))",
    )
    .bind(session_id)
    .bind(e.version)
    .bind(&e.time)
    .bind(&e.actor)
    .bind(&e.change)
    .bind(&e.decision)
    .bind(&e.decision_id)
    .bind(seq)
    .bind(labels)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_are_told_apart_and_logged_without_their_password() {
        assert!(is_postgres_url("postgres://u@h/db"));
        assert!(is_postgres_url("postgresql://u@h/db"));
        assert!(!is_postgres_url("./postgres.db"));
        assert_eq!(
            redacted("postgres://u:secret@h:5432/db?sslmode=require"),
            "postgres://u:***@h:5432/db?sslmode=require"
        );
        assert_eq!(redacted("postgres://u@h/db"), "postgres://u@h/db");
        assert_eq!(redacted("./mupqbaf.db"), "./mupqbaf.db");
    }
}
