//! The embedded default backend: one SQLite file through sqlx, in WAL mode with
//! `synchronous=FULL` (a committed change set survives power loss). Queries are checked at run
//! time, so building needs no `DATABASE_URL`.
//!
//! **Group commit.** SQLite has one writer and every transaction costs an `fsync`, so appends
//! and interaction changes each go through a group commit (`super::commit`): one task per queue
//! writes every job waiting in it in one transaction. SQLite serialises the two tasks'
//! transactions with each other and with creations and erasures (`BEGIN IMMEDIATE`).
//!
//! **Session limit.** With [`SqliteStore::max_sessions`], a creation counts the sessions inside
//! its `BEGIN IMMEDIATE` transaction, which holds the file's write lock (across processes, too):
//! no other creation can commit between the count and the insert, so the limit is exact.
//!
//! **Checkpoints.** A change writes its event, the new decision and the version; the full
//! snapshot only when the commit carries a checkpoint (the session service decides how often), so
//! a change's write does not grow with the session. Checkpoints are rows of their own
//! (`checkpoints`, migration 0003), so updating a session's row never rewrites one; loading reads
//! the checkpoint and the events after its version in one transaction.

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use async_trait::async_trait;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Row, Sqlite, Transaction};

use super::commit::{
    CommitBatch, Encoded, EncodedEvent, Fullness, InteractionJob, Queue, Searched, SessionJob,
};
use super::rows::FRAMEWORK_COLUMNS;
use super::{format, rows};
use crate::app::session::{Event, Labels};
use crate::app::store::{
    Append, Commit, Delete, Erasing, ErasureRecord, EventWindow, FrameworkRecord, IdempotencyKey,
    Insert, InteractionAppend, InteractionEvent, InteractionRecord, ListCursor, ListOrder,
    LogEntry, LogFilter, PastDecision, Remember, Remembered, SessionAppend, SessionFilter,
    SessionRecord, SessionStore, SessionSummaryRecord, StoreError,
};

mod interactions;
#[cfg(test)]
mod tests;

/// The embedded migrations (`migrations/`), run at every start.
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("./migrations");

/// Expired idempotency records are purged by one in this many batches that store a key, up to
/// [`PURGE_BATCH`] of them: the purge scans the table (an index by age would add a page to every
/// keyed write, issue 22 item 3), so it runs rarely, and still removes keys faster than they can be
/// made (a batch stores at most one key per job).
const PURGE_EVERY: u64 = 64;
/// Most expired idempotency records one purge deletes: bounded work for the batch that runs it.
const PURGE_BATCH: i64 = 64 * PURGE_EVERY as i64;
/// Keyed batches written by this process, to pick those that purge.
static KEYED_BATCHES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The sessions' group commit: appends, each checked against its expected version.
#[async_trait]
impl CommitBatch<SessionJob> for SqlitePool {
    async fn commit_batch(&self, jobs: &[SessionJob]) -> Result<Vec<Append>, StoreError> {
        commit_batch(self, jobs).await
    }
}

/// A connection pool over one SQLite file, and the group-commit tasks.
#[derive(Clone, Debug)]
pub struct SqliteStore {
    pool: SqlitePool,
    appends: Queue<SessionJob>,
    /// The interactions' group-commit queue.
    interaction_changes: Queue<InteractionJob>,
    full: Fullness,
    /// Other processes may write the same file (see [`SqliteStore::shared`]).
    shared: bool,
    /// Most sessions the file may hold (see [`SqliteStore::max_sessions`]).
    max_sessions: Option<u64>,
}

impl SqliteStore {
    /// Opens (creating if missing) and migrates the database: WAL journal, `synchronous=FULL`,
    /// foreign keys on, and a busy timeout so concurrent writers wait for each other instead of
    /// failing. Must be called inside a Tokio runtime (it starts the commit task).
    pub async fn open(path: &Path, max_connections: u32) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Full)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(10));
        Self::connect(options, max_connections).await
    }

    /// Opens a database from an sqlx URL such as `sqlite::memory:` (tests, tools).
    pub async fn open_url(url: &str) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::from_str(url)?
            .create_if_missing(true)
            .foreign_keys(true);
        Self::connect(options, 1).await
    }

    async fn connect(
        options: SqliteConnectOptions,
        max_connections: u32,
    ) -> Result<Self, StoreError> {
        let pool = SqlitePoolOptions::new()
            .max_connections(max_connections.max(1))
            .connect_with(options)
            .await?;
        MIGRATOR.run(&pool).await?;
        let full = Fullness::default();
        Ok(Self {
            appends: Queue::start(pool.clone(), full.clone()),
            interaction_changes: Queue::start(pool.clone(), full.clone()),
            pool,
            full,
            shared: false,
            max_sessions: None,
        })
    }

    /// Declares that other processes write the same file (SQLite serialises their transactions):
    /// the session service then checks a cached session's version on every read.
    pub fn shared(mut self, shared: bool) -> Self {
        self.shared = shared;
        self
    }

    /// Refuses a creation that would make more than `limit` sessions (`--max-sessions`) with
    /// [`StoreError::SessionLimit`], checked in the creating transaction; `None` = no limit.
    pub fn max_sessions(mut self, limit: Option<u64>) -> Self {
        self.max_sessions = limit;
        self
    }

    /// The pool, for tests that look at the rows themselves.
    #[cfg(test)]
    pub(super) fn pool(&self) -> &SqlitePool {
        &self.pool
    }
}

impl SqliteStore {
    async fn insert_session(
        &self,
        session: &SessionRecord,
        event: &Event,
        remember: Option<&Remember>,
    ) -> Result<Append, StoreError> {
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        if let Some(r) = remember {
            if holds_live(&mut tx, r).await? {
                return Ok(Append::Duplicate);
            }
            store_remembered(&mut tx, r).await?;
        }
        room_for(&mut tx, self.max_sessions, 1).await?;
        insert_session(&mut tx, session, event).await?;
        tx.commit().await?;
        Ok(Append::Done)
    }
}

/// Refuses, with [`StoreError::SessionLimit`], to add `adding` sessions when that would make
/// more than `limit`. Called in a `BEGIN IMMEDIATE` transaction (the write lock is held, so the
/// count stays true until the commit); returning the error drops, and so rolls back, the
/// transaction. The count stops at the limit: its cost is bounded by the limit, not the file.
async fn room_for(
    tx: &mut Transaction<'_, Sqlite>,
    limit: Option<u64>,
    adding: usize,
) -> Result<(), StoreError> {
    let Some(limit) = limit else { return Ok(()) };
    let bound = i64::try_from(limit).unwrap_or(i64::MAX);
    let held: i64 = sqlx::query("SELECT COUNT(*) AS n FROM (SELECT 1 FROM sessions LIMIT ?)")
        .bind(bound)
        .fetch_one(&mut **tx)
        .await?
        .try_get("n")?;
    if super::over_limit(held, adding, limit) {
        return Err(StoreError::SessionLimit { limit });
    }
    Ok(())
}

/// Inserts framework `f` (its `frameworks` row) in `tx` unless its id is taken: true when it was
/// inserted.
async fn insert_first(
    tx: &mut Transaction<'_, Sqlite>,
    f: &FrameworkRecord,
) -> Result<bool, StoreError> {
    let done = sqlx::query(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES (?, ?, ?, ?) \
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
    tx: &mut Transaction<'_, Sqlite>,
    f: &FrameworkRecord,
) -> Result<(), StoreError> {
    sqlx::query(
        "INSERT INTO framework_revisions (framework, revision, spec, tests, actor, note, \
         created_at) VALUES (?, ?, ?, ?, ?, ?, ?)",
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

/// Writes a new session's rows and its creation event in `tx` (a creation, or one feature of an
/// interaction's).
async fn insert_session(
    tx: &mut Transaction<'_, Sqlite>,
    session: &SessionRecord,
    event: &Event,
) -> Result<(), StoreError> {
    let m = &session.meta;
    let snapshot = format::encode_snapshot(&session.snapshot);
    let decision = format::encode_decision(&session.decision);
    let event = EncodedEvent::new(event);
    // `sessions.snapshot` is superseded by `checkpoints` (migration 0003).
    let searched = Searched::new(&session.decision);
    sqlx::query(
        "INSERT INTO sessions (id, framework, version, snapshot, decision, created_at, \
         created_ms, updated_at, status, selected, updated_ms, preferences, framework_revision) \
         VALUES (?, ?, ?, '', ?, ?, ?, ?, ?, ?, ?, ?, ?)",
    )
    .bind(&m.id)
    .bind(&m.framework)
    .bind(m.version)
    .bind(decision)
    .bind(&m.created_at)
    .bind(m.created_ms)
    .bind(&m.updated_at)
    .bind(searched.status)
    .bind(searched.selected)
    .bind(m.updated_ms)
    .bind(format::encode_preferences(&session.snapshot.preferences))
    .bind(m.framework_revision)
    .execute(&mut **tx)
    .await?;
    insert_labels(tx, &m.id, &session.snapshot.labels).await?;
    sqlx::query("INSERT INTO checkpoints (session_id, version, snapshot) VALUES (?, ?, ?)")
        .bind(&m.id)
        .bind(m.version)
        .bind(snapshot)
        .execute(&mut **tx)
        .await?;
    let labels = format::encode_labels(&session.snapshot.labels);
    insert_event(tx, &m.id, &event, Some(&labels)).await?;
    Ok(())
}

#[async_trait]
impl SessionStore for SqliteStore {
    async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        self.full.check()
    }

    async fn close(&self) {
        self.pool.close().await;
    }

    /// One server process per database file (docs/GUIDE.md "Sessions and change sets") unless declared [`SqliteStore::shared`].
    fn exclusive(&self) -> bool {
        !self.shared
    }

    async fn ensure_frameworks(&self, frameworks: &[FrameworkRecord]) -> Result<(), StoreError> {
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
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        if let Some(r) = remember
            && holds_live(&mut tx, r).await?
        {
            return Ok(Insert::Duplicate);
        }
        if f.revision == 1 {
            if !insert_first(&mut tx, f).await? {
                return Ok(Insert::Exists);
            }
        } else {
            let done =
                sqlx::query("UPDATE frameworks SET revision = ? WHERE id = ? AND revision = ?")
                    .bind(f.revision)
                    .bind(&f.def.id)
                    .bind(f.revision - 1)
                    .execute(&mut *tx)
                    .await?;
            if done.rows_affected() == 0 {
                let current: Option<i64> =
                    sqlx::query_scalar("SELECT revision FROM frameworks WHERE id = ?")
                        .bind(&f.def.id)
                        .fetch_optional(&mut *tx)
                        .await?;
                return Ok(Insert::Stale {
                    current: current.unwrap_or(0),
                });
            }
        }
        insert_revision(&mut tx, f).await?;
        if let Some(r) = remember {
            store_remembered(&mut tx, r).await?;
        }
        tx.commit().await?;
        Ok(Insert::Done)
    }

    async fn framework(&self, id: &str) -> Result<Option<FrameworkRecord>, StoreError> {
        let row = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT {FRAMEWORK_COLUMNS} FROM frameworks f JOIN framework_revisions r \
             ON r.framework = f.id AND r.revision = f.revision WHERE f.id = ?"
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
             ON r.framework = f.id WHERE f.id = ? AND r.revision = ?"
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
             ON r.framework = f.id WHERE f.id = ? AND r.revision > ? \
             ORDER BY r.revision LIMIT ?"
        )))
        .bind(id)
        .bind(after)
        .bind(limit)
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
             WHERE (?1 IS NULL OR f.id > ?1) ORDER BY f.id LIMIT ?2"
        )))
        .bind(after)
        .bind(limit)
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
        self.full
            .track(self.insert_session(session, event, remember).await)
    }

    async fn recall(
        &self,
        key: &IdempotencyKey,
        expired_before_ms: i64,
    ) -> Result<Option<Remembered>, StoreError> {
        let row = sqlx::query(
            "SELECT fingerprint, status, headers, body, created_ms, session_id, body_version \
             FROM idempotency \
             WHERE scope = ? AND principal = ? AND key = ? AND created_ms >= ?",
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
        // One read transaction: the checkpoint and the events after it belong together.
        let mut tx = self.pool.begin().await?;
        let row = sqlx::query(
            "SELECT s.id, s.framework, s.framework_revision, s.version, s.decision, s.created_at, \
             s.created_ms, \
             s.updated_at, s.updated_ms, c.version AS checkpoint, c.snapshot \
             FROM sessions s JOIN checkpoints c ON c.session_id = s.id WHERE s.id = ?",
        )
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else { return Ok(None) };
        let meta = rows::session_meta(&row)?;
        let checkpoint: i64 = row.try_get("checkpoint")?;
        let changes = sqlx::query(
            "SELECT version, change FROM events WHERE session_id = ? AND version > ? \
             ORDER BY version",
        )
        .bind(id)
        .bind(checkpoint)
        .fetch_all(&mut *tx)
        .await?;
        tx.commit().await?;
        let since = changes
            .iter()
            .map(|r| {
                let version: i64 = r.try_get("version")?;
                let change: String = r.try_get("change")?;
                format::decode_change(&format!("{id} v{version}"), &change)
            })
            .collect::<Result<Vec<_>, StoreError>>()?;
        if checkpoint + since.len() as i64 != meta.version {
            return Err(StoreError::Backend(
                format!(
                    "session {id} is at version {} but its checkpoint {checkpoint} is followed by {} events",
                    meta.version,
                    since.len()
                )
                .into(),
            ));
        }
        let snapshot: String = row.try_get("snapshot")?;
        let decision: String = row.try_get("decision")?;
        Ok(Some(SessionRecord {
            snapshot: format::decode_snapshot(&meta.id, &snapshot)?,
            since,
            decision: format::decode_decision(&meta.id, &decision)?,
            meta,
        }))
    }

    async fn count(&self) -> Result<u64, StoreError> {
        let row = sqlx::query("SELECT COUNT(*) AS n FROM sessions")
            .fetch_one(&self.pool)
            .await?;
        let n: i64 = row.try_get("n")?;
        Ok(u64::try_from(n).unwrap_or(0))
    }

    async fn version(&self, id: &str) -> Result<Option<i64>, StoreError> {
        let row = sqlx::query("SELECT version FROM sessions WHERE id = ?")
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
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let erased = erase_in(&mut tx, id, expected_version, by, None).await?;
        tx.commit().await?;
        if erased {
            return Ok(Delete::Done);
        }
        Ok(match self.version(id).await? {
            Some(current) => Delete::Stale { current },
            None => Delete::NotFound,
        })
    }

    async fn erasures(
        &self,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<ErasureRecord>, StoreError> {
        let rows = sqlx::query(
            "SELECT seq, session_id, framework, label_keys, events, actor, on_behalf_of, \
             erased_at, interaction_id FROM erasures WHERE (?1 IS NULL OR seq < ?1) ORDER BY seq DESC LIMIT ?2",
        )
        .bind(before)
        .bind(limit)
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
        // Each condition is a bound parameter; only the number of label conditions changes the
        // text. A label condition is an `IN` over `session_labels_by_value`, so a selective label
        // drives the query, and the order's index serves unselective ones.
        let key = match filter.order {
            ListOrder::Created => "s.created_ms",
            ListOrder::Updated => "s.updated_ms",
        };
        let mut q = sqlx::QueryBuilder::<Sqlite>::new(
            "SELECT s.id, s.framework, s.framework_revision, s.version, s.decision, s.created_at, \
             s.created_ms, \
             s.updated_at, s.updated_ms, s.preferences, \
             (SELECT json_group_object(l.key, l.value) FROM session_labels l \
              WHERE l.session_id = s.id) AS labels \
             FROM sessions s WHERE 1 = 1",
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
            q.push(format_args!(" AND ({key} < "))
                .push_bind(ms)
                .push(format_args!(" OR ({key} = "))
                .push_bind(ms)
                .push(" AND s.id < ")
                .push_bind(id)
                .push("))");
        }
        q.push(format_args!(" ORDER BY {key} DESC, s.id DESC LIMIT "))
            .push_bind(limit);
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
        // One read transaction: the session cannot vanish between the two queries.
        let mut tx = self.pool.begin().await?;
        if sqlx::query("SELECT 1 FROM sessions WHERE id = ?")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?
            .is_none()
        {
            return Ok(None);
        }
        // Both orders walk the primary key (session_id, version).
        let sql = if window.descending {
            "SELECT version, time, actor, change, decision FROM events \
             WHERE session_id = ?1 AND version > ?2 AND (?3 IS NULL OR version < ?3) \
             ORDER BY version DESC LIMIT ?4"
        } else {
            "SELECT version, time, actor, change, decision FROM events \
             WHERE session_id = ?1 AND version > ?2 AND (?3 IS NULL OR version < ?3) \
             ORDER BY version LIMIT ?4"
        };
        let rows = sqlx::query(sql)
            .bind(id)
            .bind(window.after)
            .bind(window.before)
            .bind(limit)
            .fetch_all(&mut *tx)
            .await?;
        tx.commit().await?;
        let events = rows
            .iter()
            .map(|r| rows::event(id, r))
            .collect::<Result<_, StoreError>>()?;
        Ok(Some(events))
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
        // Two index range scans on `seq` (events_by_log_seq, erasures_by_log_seq), each bounded by the
        // limit, merged. Label conditions read `events.labels` of the event and of the one
        // before it (a primary-key lookup), so a change that removes a label still matches.
        let mut q = sqlx::QueryBuilder::<Sqlite>::new(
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
            q.push(" AND json_extract(e.decision, '$.status') = ")
                .push_bind(format::status_text(status));
        }
        if let Some(selected) = &filter.selected {
            q.push(" AND json_extract(e.decision, '$.selected') = ")
                .push_bind(selected.clone());
        }
        if !filter.labels.is_empty() {
            for (i, side) in ["e", "p"].into_iter().enumerate() {
                q.push(if i == 0 {
                    " AND ((1 = 1"
                } else {
                    ") OR (1 = 1"
                });
                for (k, v) in &filter.labels {
                    // Label keys are `[a-z0-9_.-/]` (checked), so quoting them makes a path.
                    q.push(format_args!(" AND json_extract({side}.labels, "))
                        .push_bind(format!("$.\"{k}\""))
                        .push(") = ")
                        .push_bind(v.clone());
                }
            }
            q.push("))");
        }
        q.push(" ORDER BY e.log_seq LIMIT ")
            .push_bind(limit)
            .push(
                ") UNION ALL SELECT * FROM (SELECT r.log_seq, r.session_id, r.framework, NULL, \
                 r.erased_at, NULL, NULL, NULL FROM erasures r WHERE r.log_seq > ",
            )
            .push_bind(after);
        if let Some(f) = &filter.framework {
            q.push(" AND r.framework = ").push_bind(f.clone());
        }
        q.push(" ORDER BY r.log_seq LIMIT ")
            .push_bind(limit)
            .push(") ORDER BY 1 LIMIT ")
            .push_bind(limit);
        let rows = q.build().fetch_all(&self.pool).await?;
        rows.iter().map(rows::log_entry).collect()
    }

    async fn past_decision(&self, decision_id: &str) -> Result<Option<PastDecision>, StoreError> {
        // One read transaction: the event, the checkpoint and the changes belong together.
        // `events.decision_id` is UNIQUE (0001), so this is an index lookup.
        let mut tx = self.pool.begin().await?;
        let row = sqlx::query(
            "SELECT e.session_id, e.version, e.time, e.decision, s.framework, \
             c.version AS checkpoint, c.snapshot \
             FROM events e JOIN sessions s ON s.id = e.session_id \
             JOIN checkpoints c ON c.session_id = e.session_id WHERE e.decision_id = ?",
        )
        .bind(decision_id)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else { return Ok(None) };
        let session_id: String = row.try_get("session_id")?;
        let version: i64 = row.try_get("version")?;
        let checkpoint: i64 = row.try_get("checkpoint")?;
        // Only the latest checkpoint is kept; one past this version cannot be used, so the state
        // is rebuilt from the creation event (the template's initial state plus every change).
        let base_version = if checkpoint <= version { checkpoint } else { 0 };
        let changes = sqlx::query(
            "SELECT version, change FROM events WHERE session_id = ? AND version > ? \
             AND version <= ? ORDER BY version",
        )
        .bind(&session_id)
        .bind(base_version)
        .bind(version)
        .fetch_all(&mut *tx)
        .await?;
        tx.commit().await?;
        let changes = changes
            .iter()
            .map(|r| {
                let v: i64 = r.try_get("version")?;
                let change: String = r.try_get("change")?;
                format::decode_change(&format!("{session_id} v{v}"), &change)
            })
            .collect::<Result<Vec<_>, StoreError>>()?;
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

/// Writes the batch in one transaction; each job's outcome, in order. Two jobs on one session
/// chain: the second sees the first's version.
async fn commit_batch(pool: &SqlitePool, jobs: &[SessionJob]) -> Result<Vec<Append>, StoreError> {
    let mut tx = pool.begin_with("BEGIN IMMEDIATE").await?;
    let mut outcomes = Vec::with_capacity(jobs.len());
    let mut purge_before = None;
    for job in jobs {
        let c = &job.commit;
        if let Some(r) = &c.remember {
            purge_before = purge_before.max(Some(r.expired_before_ms));
            if holds_live(&mut tx, r).await? {
                outcomes.push(Append::Duplicate);
                continue;
            }
        }
        let outcome = append_in(&mut tx, &job.id, job.expected_version, c).await?;
        if outcome == Append::Done
            && let Some(r) = &c.remember
        {
            store_remembered(&mut tx, r).await?;
        }
        outcomes.push(outcome);
    }
    if let Some(before) = purge_before
        && KEYED_BATCHES.fetch_add(1, std::sync::atomic::Ordering::Relaxed) % PURGE_EVERY == 0
    {
        sqlx::query(
            "DELETE FROM idempotency WHERE (scope, principal, key) IN \
             (SELECT scope, principal, key FROM idempotency WHERE created_ms < ? LIMIT ?)",
        )
        .bind(before)
        .bind(PURGE_BATCH)
        .execute(&mut *tx)
        .await?;
    }
    tx.commit().await?;
    Ok(outcomes)
}

/// Writes one session's change in `tx` if the session is at `expected_version`: `Done`,
/// `Stale` or `NotFound` (then nothing was written). The idempotency record is the caller's.
async fn append_in(
    tx: &mut Transaction<'_, Sqlite>,
    id: &str,
    expected_version: i64,
    c: &Encoded,
) -> Result<Append, StoreError> {
    let version = expected_version + 1;
    let updated = sqlx::query(
        "UPDATE sessions SET version = ?, decision = ?, updated_at = ?, status = ?, \
         selected = ?, updated_ms = ?, preferences = COALESCE(?, preferences) \
         WHERE id = ? AND version = ?",
    )
    .bind(version)
    .bind(&c.decision)
    .bind(&c.updated_at)
    .bind(c.searched.status)
    .bind(&c.searched.selected)
    .bind(c.updated_ms)
    .bind(&c.preferences)
    .bind(id)
    .bind(expected_version)
    .execute(&mut **tx)
    .await?;
    if updated.rows_affected() == 1 {
        if let Some(snapshot) = &c.checkpoint {
            sqlx::query("UPDATE checkpoints SET version = ?, snapshot = ? WHERE session_id = ?")
                .bind(version)
                .bind(snapshot)
                .bind(id)
                .execute(&mut **tx)
                .await?;
        }
        insert_event(tx, id, &c.event_at(version), c.labels_json.as_deref()).await?;
        if let Some(labels) = &c.labels {
            sqlx::query("DELETE FROM session_labels WHERE session_id = ?")
                .bind(id)
                .execute(&mut **tx)
                .await?;
            insert_labels(tx, id, labels).await?;
        }
        return Ok(Append::Done);
    }
    let current: Option<i64> = sqlx::query("SELECT version FROM sessions WHERE id = ?")
        .bind(id)
        .fetch_optional(&mut **tx)
        .await?
        .map(|r| r.try_get("version"))
        .transpose()?;
    Ok(match current {
        Some(current) => Append::Stale { current },
        None => Append::NotFound,
    })
}

/// Deletes a session (at `expected_version`, when given) with its events and idempotency keys,
/// and writes its erasure record (naming `interaction` when it goes with one), in `tx`; false
/// when no session is at that version (nothing written).
async fn erase_in(
    tx: &mut Transaction<'_, Sqlite>,
    id: &str,
    expected_version: Option<i64>,
    by: &Erasing,
    interaction: Option<&str>,
) -> Result<bool, StoreError> {
    // What the erasure record keeps is read in the deleting transaction, so it counts exactly
    // what goes.
    let found = sqlx::query(
        "SELECT s.framework, (SELECT COUNT(*) FROM events e WHERE e.session_id = s.id) AS n \
         FROM sessions s WHERE s.id = ?1 AND (?2 IS NULL OR s.version = ?2)",
    )
    .bind(id)
    .bind(expected_version)
    .fetch_optional(&mut **tx)
    .await?;
    let Some(found) = found else {
        return Ok(false);
    };
    let framework: String = found.try_get("framework")?;
    let events: i64 = found.try_get("n")?;
    // The keys of its labels, never their values (which may name a person).
    let label_keys: String = sqlx::query(
        "SELECT json_group_array(key) AS keys FROM \
         (SELECT key FROM session_labels WHERE session_id = ? ORDER BY key)",
    )
    .bind(id)
    .fetch_one(&mut **tx)
    .await?
    .try_get("keys")?;
    sqlx::query("DELETE FROM sessions WHERE id = ?")
        .bind(id)
        .execute(&mut **tx)
        .await?;
    forget_answers_about(tx, id).await?;
    let seq = next_seq(tx).await?;
    sqlx::query(
        "INSERT INTO erasures (session_id, framework, label_keys, events, actor, \
         on_behalf_of, erased_at, log_seq, interaction_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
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
    Ok(true)
}

/// Deletes the remembered answers about session (or interaction) `id`: those scoped by it
/// (its changes' keys, found by the primary key) and the others naming it (its creation's, by the
/// partial index of migration 0010, which holds only those).
pub(super) async fn forget_answers_about(
    tx: &mut Transaction<'_, Sqlite>,
    id: &str,
) -> Result<(), StoreError> {
    sqlx::query("DELETE FROM idempotency WHERE scope = ?")
        .bind(id)
        .execute(&mut **tx)
        .await?;
    sqlx::query("DELETE FROM idempotency WHERE session_id = ? AND session_id <> scope")
        .bind(id)
        .execute(&mut **tx)
        .await?;
    Ok(())
}

/// Whether the key of `r` holds a response that has not expired.
async fn holds_live(tx: &mut Transaction<'_, Sqlite>, r: &Remember) -> Result<bool, StoreError> {
    let k = &r.record.key;
    Ok(sqlx::query(
        "SELECT 1 FROM idempotency WHERE scope = ? AND principal = ? AND key = ? AND created_ms >= ?",
    )
    .bind(&k.scope)
    .bind(&k.principal)
    .bind(&k.key)
    .bind(r.expired_before_ms)
    .fetch_optional(&mut **tx)
    .await?
    .is_some())
}

/// Stores a response under its key, replacing an expired one.
async fn store_remembered(
    tx: &mut Transaction<'_, Sqlite>,
    r: &Remember,
) -> Result<(), StoreError> {
    let rec = &r.record;
    let headers = serde_json::to_string(&rec.response.headers).unwrap_or_else(|_| "[]".into());
    sqlx::query(
        "INSERT OR REPLACE INTO idempotency (scope, principal, key, fingerprint, status, \
         headers, body, created_ms, session_id, body_version) \
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
    )
    .bind(&rec.key.scope)
    .bind(&rec.key.principal)
    .bind(&rec.key.key)
    .bind(&rec.fingerprint)
    .bind(i64::from(rec.response.status))
    .bind(headers)
    .bind(&rec.response.body)
    .bind(rec.created_ms)
    // A change's answer is about the session it is scoped by: NULL says so in fewer bytes.
    .bind(r.session.as_deref().filter(|s| *s != rec.key.scope))
    .bind(rec.response.body_from.as_ref().map(|at| at.version))
    .execute(&mut **tx)
    .await?;
    Ok(())
}

async fn insert_labels(
    tx: &mut Transaction<'_, Sqlite>,
    session_id: &str,
    labels: &Labels,
) -> Result<(), StoreError> {
    for (key, value) in labels {
        sqlx::query("INSERT INTO session_labels (session_id, key, value) VALUES (?, ?, ?)")
            .bind(session_id)
            .bind(key)
            .bind(value)
            .execute(&mut **tx)
            .await?;
    }
    Ok(())
}

/// The next number of the log's sequence (migration 0008), in the writing transaction: writers
/// are serialised, so numbers commit in increasing order.
async fn next_seq(tx: &mut Transaction<'_, Sqlite>) -> Result<i64, StoreError> {
    Ok(
        sqlx::query("UPDATE log_sequence SET last = last + 1 WHERE id = 1 RETURNING last")
            .fetch_one(&mut **tx)
            .await?
            .try_get("last")?,
    )
}

/// Inserts an event with the next sequence number and the session's labels after it: `labels`
/// when the event changed them (or made the session), else the previous event's.
async fn insert_event(
    tx: &mut Transaction<'_, Sqlite>,
    session_id: &str,
    e: &EncodedEvent,
    labels: Option<&str>,
) -> Result<(), StoreError> {
    let seq = next_seq(tx).await?;
    sqlx::query(
        "INSERT INTO events (session_id, version, time, actor, change, decision, decision_id, \
         log_seq, labels) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, COALESCE(?9, \
         (SELECT labels FROM events WHERE session_id = ?1 AND version = ?2 - 1), '{}'))",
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
