//! The store's contract (the doc comment of [`SessionStore`]), written once over
//! `&dyn SessionStore` and run on every backend: on SQLite always (a file in a temporary
//! directory), on PostgreSQL when `MUPQBAF_TEST_POSTGRES` names a server (each test on a fresh
//! database `t_<uuid>`, dropped at its end; `bash .ci/postgres.sh cargo test --lib store::`
//! starts one). Without it the PostgreSQL half says it was skipped and passes.

use std::collections::BTreeMap;
use std::str::FromStr;
use std::sync::Arc;

use sqlx::postgres::{PgConnectOptions, PgPool};
use sqlx::sqlite::SqlitePool;
use sqlx::{Connection, Row};

use super::{PgSettings, PgStore, SqliteStore};
use crate::app::session::{Change, Event, SessionDecision, SessionMeta, Snapshot};
use crate::app::store::{
    Append, Commit, Delete, Erasing, EventWindow, IdempotencyKey, InteractionAppend,
    InteractionEvent, InteractionRecord, ListOrder, LogEntry, LogFilter, Remember, Remembered,
    SessionAppend, SessionAt, SessionFilter, SessionRecord, SessionStore, SessionSummaryRecord,
    StoreError, StoredResponse,
};
use crate::mup::{Case, Decision, DecisionStatus, TiePolicy};
use crate::qbaf::SemanticsKind;

/// The server the PostgreSQL half runs on, e.g. `postgres://postgres@127.0.0.1:5432/postgres`.
const POSTGRES_VAR: &str = "MUPQBAF_TEST_POSTGRES";

/// Runs each contract test (an `async fn(Backend)` below) once per backend: `on_sqlite::name`
/// and `on_postgres::name`.
macro_rules! contract {
    ($($name:ident),* $(,)?) => {
        mod on_sqlite {
            $(
                #[tokio::test]
                async fn $name() {
                    super::$name(super::Backend::Sqlite).await;
                }
            )*
        }
        mod on_postgres {
            $(
                #[tokio::test]
                async fn $name() {
                    if super::Backend::postgres_server(stringify!($name)).is_some() {
                        super::$name(super::Backend::Postgres).await;
                    }
                }
            )*
        }
    };
}

contract!(
    sessions_page_newest_first_with_id_tie_break,
    labels_and_searched_columns_follow_every_change,
    appends_are_conditional_on_the_version_and_chain_within_a_batch,
    a_load_is_the_last_checkpoint_and_the_changes_after_it,
    a_key_is_stored_with_its_change_and_refuses_a_second_one_until_it_expires,
    an_erasure_leaves_a_record_of_what_went_newest_first,
    a_past_decision_is_found_by_its_id_with_what_rebuilds_its_version,
    events_come_in_either_order_within_a_window,
    deletes_are_conditional_and_take_the_events_along,
    the_log_sequence_numbers_every_entry_once_and_never_again,
    documents_are_stored_tagged_with_their_format,
    concurrent_creates_stop_exactly_at_the_session_limit,
    an_interaction_counts_its_sessions_against_the_limit,
    interaction_changes_chain_within_a_batch_and_fail_alone,
);

/// A backend the contract runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Backend {
    Sqlite,
    Postgres,
}

impl Backend {
    /// The PostgreSQL server to test on; `None` (and a line saying test `name` was skipped)
    /// without one.
    fn postgres_server(name: &str) -> Option<String> {
        let server = std::env::var(POSTGRES_VAR).ok();
        if server.is_none() {
            eprintln!(
                "store::contract::on_postgres::{name}: skipped \
                 (set {POSTGRES_VAR}=postgres://… to run it)"
            );
        }
        server
    }
}

/// A store under test on a fresh database, and a way to its rows. Derefs to the store, so the
/// tests read as calls on `&dyn SessionStore`.
pub(super) struct Harness {
    store: Arc<dyn SessionStore>,
    db: Db,
}

enum Db {
    Sqlite {
        pool: SqlitePool,
        _dir: tempfile::TempDir,
    },
    Postgres {
        pool: PgPool,
        _dropped: DropDatabase,
    },
}

impl std::ops::Deref for Harness {
    type Target = dyn SessionStore;
    fn deref(&self) -> &Self::Target {
        &*self.store
    }
}

impl Harness {
    /// An empty store on `backend` with the session limit `max_sessions`.
    pub(super) async fn open(backend: Backend, max_sessions: Option<u64>) -> Self {
        match backend {
            Backend::Sqlite => {
                let dir = tempfile::tempdir().expect("a temporary directory");
                // Several connections, so concurrent creations really are concurrent.
                let store = SqliteStore::open(&dir.path().join("contract.db"), 4)
                    .await
                    .expect("the SQLite file opens")
                    .max_sessions(max_sessions);
                let pool = store.pool().clone();
                Self {
                    store: Arc::new(store),
                    db: Db::Sqlite { pool, _dir: dir },
                }
            }
            Backend::Postgres => {
                let server = std::env::var(POSTGRES_VAR).expect("MUPQBAF_TEST_POSTGRES is set");
                let name = format!("t_{}", uuid::Uuid::now_v7().simple());
                let mut admin = sqlx::PgConnection::connect(&server)
                    .await
                    .expect("the PostgreSQL server answers");
                sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}")))
                    .execute(&mut admin)
                    .await
                    .expect("a fresh database");
                admin.close().await.ok();
                let dropped = DropDatabase {
                    server: server.clone(),
                    name: name.clone(),
                };
                let options = PgConnectOptions::from_str(&server)
                    .expect("a PostgreSQL URL")
                    .database(&name);
                let settings = PgSettings {
                    pool_size: 8,
                    max_sessions,
                    ..PgSettings::default()
                };
                let store = PgStore::connect(options, &settings)
                    .await
                    .expect("the database opens");
                let pool = store.pool().clone();
                Self {
                    store: Arc::new(store),
                    db: Db::Postgres {
                        pool,
                        _dropped: dropped,
                    },
                }
            }
        }
    }

    /// Runs one statement on the database's rows.
    async fn execute(&self, sql: &'static str) {
        match &self.db {
            Db::Sqlite { pool, .. } => sqlx::query(sql).execute(pool).await.map(drop),
            Db::Postgres { pool, .. } => sqlx::query(sql).execute(pool).await.map(drop),
        }
        .expect(sql);
    }

    /// The number `sql` answers.
    async fn number(&self, sql: &'static str) -> i64 {
        match &self.db {
            Db::Sqlite { pool, .. } => sqlx::query_scalar(sql).fetch_one(pool).await,
            Db::Postgres { pool, .. } => sqlx::query_scalar(sql).fetch_one(pool).await,
        }
        .expect(sql)
    }

    /// The text `sql` answers.
    async fn text(&self, sql: &'static str) -> String {
        match &self.db {
            Db::Sqlite { pool, .. } => sqlx::query_scalar(sql).fetch_one(pool).await,
            Db::Postgres { pool, .. } => sqlx::query_scalar(sql).fetch_one(pool).await,
        }
        .expect(sql)
    }
}

/// Drops a test's PostgreSQL database when the test ends, however it ends.
struct DropDatabase {
    server: String,
    name: String,
}

impl Drop for DropDatabase {
    fn drop(&mut self) {
        let (server, name) = (self.server.clone(), self.name.clone());
        // A runtime of its own on a thread of its own: the test's runtime may be the one
        // dropping this, and cannot be blocked on.
        let dropped = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .ok()?;
            rt.block_on(async move {
                let mut admin = sqlx::PgConnection::connect(&server).await.ok()?;
                // FORCE: the store's pool still holds connections.
                let sql = format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)");
                sqlx::query(sqlx::AssertSqlSafe(sql))
                    .execute(&mut admin)
                    .await
                    .ok()
            })
        });
        let _ = dropped.join();
    }
}

/// A store on `backend` with framework `f` and a session per `(id, created_ms)`.
pub(super) async fn store_with(backend: Backend, ids: &[(&str, i64)]) -> Harness {
    let s = Harness::open(backend, None).await;
    s.execute(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES ('f', '{}', TRUE, 't')",
    )
    .await;
    for &(id, ms) in ids {
        let (made, first) = (record(id, ms), event(1, &format!("d-{id}")));
        assert_eq!(s.create(&made, &first, None).await.unwrap(), Append::Done);
    }
    s
}

/// Session `id` at version 1, created at `ms`, of framework `f`.
pub(super) fn record(id: &str, ms: i64) -> SessionRecord {
    SessionRecord {
        meta: SessionMeta {
            id: id.into(),
            framework: "f".into(),
            framework_revision: 1,
            version: 1,
            created_at: "t".into(),
            created_ms: ms,
            updated_at: "t".into(),
            updated_ms: ms,
        },
        snapshot: snapshot("0"),
        since: Vec::new(),
        decision: decision(&format!("d-{id}")),
    }
}

async fn concurrent_creates_stop_exactly_at_the_session_limit(backend: Backend) {
    let s = Harness::open(backend, Some(50)).await;
    s.execute(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES ('f', '{}', TRUE, 't')",
    )
    .await;
    let mut creates = tokio::task::JoinSet::new();
    for i in 0..200 {
        let store = s.store.clone();
        creates.spawn(async move {
            let id = format!("s{i:03}");
            let outcome = store
                .create(&record(&id, i), &event(1, &format!("d-{id}")), None)
                .await;
            (id, outcome)
        });
    }
    let (mut done, mut refused) = (Vec::new(), 0);
    while let Some(created) = creates.join_next().await {
        match created.expect("the task ran") {
            (id, Ok(Append::Done)) => done.push(id),
            (_, Err(StoreError::SessionLimit { limit: 50 })) => refused += 1,
            other => panic!("neither created nor refused by the limit: {other:?}"),
        }
    }
    assert_eq!((done.len(), refused), (50, 150));
    assert_eq!(s.count().await.unwrap(), 50);
    // A refused creation wrote nothing: not a row, not a number of the log.
    assert_eq!(s.number("SELECT COUNT(*) FROM events").await, 50);
    assert_eq!(s.last_seq().await.unwrap(), 50);
    // An erasure makes room for exactly one more.
    assert_eq!(
        s.delete(&done[0], None, &erasing()).await.unwrap(),
        Delete::Done
    );
    let again = s.create(&record("new", 1), &event(1, "d-new"), None).await;
    assert_eq!(again.unwrap(), Append::Done);
    let beyond = s
        .create(&record("over", 1), &event(1, "d-over"), None)
        .await;
    assert!(
        matches!(beyond, Err(StoreError::SessionLimit { limit: 50 })),
        "{beyond:?}"
    );
}

/// Interaction `id` with one feature per session of `sessions`.
fn interaction(id: &str, sessions: &[&str]) -> (InteractionRecord, Vec<(SessionRecord, Event)>) {
    let interaction = InteractionRecord {
        id: id.into(),
        version: 1,
        created_at: "t".into(),
        created_ms: 1,
        updated_at: "t".into(),
        updated_ms: 1,
        labels: BTreeMap::new(),
        features: sessions
            .iter()
            .map(|s| (format!("feature-{s}"), s.to_string()))
            .collect(),
    };
    let made = sessions
        .iter()
        .map(|s| (record(s, 1), event(1, &format!("d-{s}"))))
        .collect();
    (interaction, made)
}

/// Interaction `id`'s change from `expected`, moving each of `sessions` from its version.
fn interaction_change(
    expected: i64,
    sessions: &[(&str, i64)],
) -> (InteractionEvent, Vec<SessionAppend>) {
    let event = InteractionEvent {
        version: expected + 1,
        time: "t".into(),
        actor: None,
        on_behalf_of: None,
        change: Change::default(),
        sessions: sessions
            .iter()
            .map(|&(s, v)| (format!("feature-{s}"), v + 1))
            .collect(),
    };
    let appends = sessions
        .iter()
        .map(|&(s, v)| SessionAppend {
            id: s.into(),
            expected_version: v,
            // Decision ids are unique over the whole log: one per session and version.
            commit: commit(v, &format!("{s}{v}")),
        })
        .collect();
    (event, appends)
}

async fn interaction_changes_chain_within_a_batch_and_fail_alone(backend: Backend) {
    let s = store_with(backend, &[]).await;
    let (record, made) = interaction("i", &["x", "y"]);
    let (first, _) = interaction_change(0, &[]);
    let created = s.create_interaction(&record, &made, &first, None).await;
    assert_eq!(created.unwrap(), Append::Done);
    let (one, one_s) = interaction_change(1, &[("x", 1), ("y", 1)]);
    let (two, two_s) = interaction_change(2, &[("x", 2), ("y", 2)]);
    let (stale, stale_s) = interaction_change(1, &[("x", 1), ("y", 1)]);
    let (moved, moved_s) = interaction_change(3, &[("x", 2), ("y", 3)]);
    let (missing, missing_s) = interaction_change(1, &[("x", 3)]);
    // Submitted together, so they share a batch: the second change sees the first's versions,
    // and each refused one writes nothing while the others commit.
    let (one, two, stale, moved, missing) = tokio::join!(
        s.append_interaction("i", 1, &one, &one_s, None),
        s.append_interaction("i", 2, &two, &two_s, None),
        s.append_interaction("i", 1, &stale, &stale_s, None),
        s.append_interaction("i", 3, &moved, &moved_s, None),
        s.append_interaction("nope", 1, &missing, &missing_s, None),
    );
    assert_eq!(one.unwrap(), InteractionAppend::Done);
    assert_eq!(two.unwrap(), InteractionAppend::Done);
    assert_eq!(stale.unwrap(), InteractionAppend::Stale { current: 3 });
    assert_eq!(
        moved.unwrap(),
        InteractionAppend::SessionMoved {
            session: "x".into()
        }
    );
    assert_eq!(missing.unwrap(), InteractionAppend::NotFound);
    assert_eq!(s.interaction("i").await.unwrap().unwrap().version, 3);
    let log = s.interaction_events("i", 0, 10).await.unwrap().unwrap();
    let versions: Vec<_> = log.iter().map(|e| e.version).collect();
    assert_eq!(versions, [1, 2, 3]);
    for session in ["x", "y"] {
        assert_eq!(s.version(session).await.unwrap(), Some(3));
        let events = s.events(session, 0, 10).await.unwrap().unwrap();
        let ids: Vec<_> = events
            .iter()
            .map(|e| e.decision.decision_id.as_str())
            .collect();
        assert_eq!(
            ids,
            [
                format!("d-{session}"),
                format!("d-{session}1"),
                format!("d-{session}2")
            ]
        );
    }
    // The log numbers every session event once, in commit order.
    assert_eq!(s.last_seq().await.unwrap(), 6);
}

async fn an_interaction_counts_its_sessions_against_the_limit(backend: Backend) {
    let s = Harness::open(backend, Some(4)).await;
    s.execute(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES ('f', '{}', TRUE, 't')",
    )
    .await;
    for id in ["a", "b"] {
        let (made, first) = (record(id, 1), event(1, &format!("d-{id}")));
        assert_eq!(s.create(&made, &first, None).await.unwrap(), Append::Done);
    }
    let first = InteractionEvent {
        version: 1,
        time: "t".into(),
        actor: None,
        on_behalf_of: None,
        change: Change::default(),
        sessions: BTreeMap::new(),
    };
    // Three sessions would make five: refused, and none of them is written.
    let (three, made) = interaction("i-3", &["x", "y", "z"]);
    let refused = s.create_interaction(&three, &made, &first, None).await;
    assert!(
        matches!(refused, Err(StoreError::SessionLimit { limit: 4 })),
        "{refused:?}"
    );
    assert_eq!(s.count().await.unwrap(), 2);
    assert!(s.interaction("i-3").await.unwrap().is_none());
    // Two make exactly four.
    let (two, made) = interaction("i-2", &["x", "y"]);
    let created = s.create_interaction(&two, &made, &first, None).await;
    assert_eq!(created.unwrap(), Append::Done);
    assert_eq!(s.count().await.unwrap(), 4);
    let beyond = s.create(&record("c", 1), &event(1, "d-c"), None).await;
    assert!(
        matches!(beyond, Err(StoreError::SessionLimit { limit: 4 })),
        "{beyond:?}"
    );
}

fn snapshot(tag: &str) -> Snapshot {
    Snapshot {
        explicit: vec![tag.to_string()],
        base_scores: BTreeMap::new(),
        preferences: BTreeMap::new(),
        added_arguments: Vec::new(),
        added_relations: Vec::new(),
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
        labels: BTreeMap::from([("room".to_string(), format!("r-{tag}"))]),
        unknown: Default::default(),
        framework_revision: 1,
    }
}

fn decision(id: &str) -> SessionDecision {
    SessionDecision {
        decision_id: id.to_string(),
        decision: Decision {
            status: DecisionStatus::Resolved,
            selected: Some("r".into()),
            tied: Vec::new(),
            case: Case::Unclassified,
            cases: Vec::new(),
            warnings: Vec::new(),
            candidates: vec!["r".into()],
            strengths: BTreeMap::from([("r".to_string(), 0.5)]),
            tie_policy: TiePolicy::Report,
        },
    }
}

pub(super) fn event(version: i64, decision_id: &str) -> Event {
    Event {
        version,
        time: "t".into(),
        actor: Some("a".into()),
        on_behalf_of: None,
        change: Change {
            activate: Some(vec!["x".into()]),
            ..Change::default()
        },
        decision: decision(decision_id),
    }
}

pub(super) fn commit(expected: i64, tag: &str) -> Commit {
    Commit {
        checkpoint: Some(snapshot(tag)),
        updated_at: "u".into(),
        updated_ms: 100 + expected,
        labels: None,
        preferences: None,
        event: event(expected + 1, &format!("d-{tag}")),
        remember: None,
    }
}

async fn sessions_page_newest_first_with_id_tie_break(backend: Backend) {
    let s = store_with(backend, &[("a", 1), ("b", 2), ("c", 2), ("d", 3)]).await;
    let all = SessionFilter::default();
    let page = s.list(&all, None, 2).await.unwrap();
    let ids: Vec<_> = page.iter().map(|r| r.meta.id.as_str()).collect();
    assert_eq!(ids, ["d", "c"]);
    let last = &page[1].meta;
    let of_f = SessionFilter {
        framework: Some("f".into()),
        ..SessionFilter::default()
    };
    let page = s
        .list(&of_f, Some((last.created_ms, last.id.clone())), 10)
        .await
        .unwrap();
    let ids: Vec<_> = page.iter().map(|r| r.meta.id.as_str()).collect();
    assert_eq!(ids, ["b", "a"]);
    let of_g = SessionFilter {
        framework: Some("g".into()),
        ..SessionFilter::default()
    };
    assert!(s.list(&of_g, None, 10).await.unwrap().is_empty());
}

async fn labels_and_searched_columns_follow_every_change(backend: Backend) {
    let s = store_with(backend, &[("a", 1), ("b", 2)]).await;
    let room = |value: &str| SessionFilter {
        labels: vec![("room".into(), value.into())],
        ..SessionFilter::default()
    };
    let ids = |page: Vec<SessionSummaryRecord>| -> Vec<String> {
        page.into_iter().map(|r| r.meta.id).collect()
    };
    assert_eq!(
        ids(s.list(&room("r-0"), None, 10).await.unwrap()),
        ["b", "a"]
    );
    // A change of labels replaces the session's rows in the same transaction.
    let mut relabel = commit(1, "x");
    relabel.checkpoint = None;
    relabel.labels = Some(BTreeMap::from([("room".into(), "4A".into())]));
    relabel.event.decision.decision.status = DecisionStatus::Tie;
    relabel.event.decision.decision.selected = None;
    assert_eq!(s.append("a", 1, relabel).await.unwrap(), Append::Done);
    assert_eq!(ids(s.list(&room("r-0"), None, 10).await.unwrap()), ["b"]);
    let page = s.list(&room("4A"), None, 10).await.unwrap();
    assert_eq!(page[0].labels["room"], "4A");
    let ties = SessionFilter {
        status: Some(DecisionStatus::Tie),
        ..SessionFilter::default()
    };
    assert_eq!(ids(s.list(&ties, None, 10).await.unwrap()), ["a"]);
    let selected = SessionFilter {
        selected: Some("r".into()),
        ..SessionFilter::default()
    };
    assert_eq!(ids(s.list(&selected, None, 10).await.unwrap()), ["b"]);
    // `a` changed last (updated_ms 101 against 2): first by update, last by creation.
    let by_update = SessionFilter {
        order: ListOrder::Updated,
        ..SessionFilter::default()
    };
    assert_eq!(ids(s.list(&by_update, None, 10).await.unwrap()), ["a", "b"]);
    let window = SessionFilter {
        updated_after_ms: Some(1),
        updated_before_ms: Some(101),
        ..by_update
    };
    assert_eq!(ids(s.list(&window, None, 10).await.unwrap()), ["b"]);
    // Labels go with their session.
    assert_eq!(s.delete("a", None, &erasing()).await.unwrap(), Delete::Done);
    assert_eq!(s.number("SELECT COUNT(*) FROM session_labels").await, 1);
}

async fn appends_are_conditional_on_the_version_and_chain_within_a_batch(backend: Backend) {
    let s = store_with(backend, &[("a", 1), ("b", 1)]).await;
    // Submitted together, so they share a batch: the second append on `a` sees the first's
    // version, the stale one on `b` writes nothing, the unknown session is reported.
    let (x, y, stale, missing) = tokio::join!(
        s.append("a", 1, commit(1, "x")),
        s.append("a", 2, commit(2, "y")),
        s.append("b", 7, commit(7, "z")),
        s.append("zz", 1, commit(1, "w")),
    );
    assert_eq!(x.unwrap(), Append::Done);
    assert_eq!(y.unwrap(), Append::Done);
    assert_eq!(stale.unwrap(), Append::Stale { current: 1 });
    assert_eq!(missing.unwrap(), Append::NotFound);
    let a = s.load("a").await.unwrap().unwrap();
    assert_eq!((a.meta.version, a.snapshot.explicit[0].as_str()), (3, "y"));
    assert_eq!(a.decision.decision_id, "d-y");
    assert_eq!(s.version("b").await.unwrap(), Some(1));
    let events = s.events("a", 0, 10).await.unwrap().unwrap();
    assert_eq!(
        events.iter().map(|e| e.version).collect::<Vec<_>>(),
        [1, 2, 3]
    );
    assert_eq!(events[1].change.activate, Some(vec!["x".to_string()]));
    assert_eq!(events[1].actor.as_deref(), Some("a"));
    assert_eq!(s.events("a", 2, 10).await.unwrap().unwrap().len(), 1);
    assert!(s.events("zz", 0, 10).await.unwrap().is_none());
}

async fn a_load_is_the_last_checkpoint_and_the_changes_after_it(backend: Backend) {
    let s = store_with(backend, &[("a", 1)]).await;
    let mut plain = commit(1, "x");
    plain.checkpoint = None;
    assert_eq!(s.append("a", 1, plain).await.unwrap(), Append::Done);
    let a = s.load("a").await.unwrap().unwrap();
    // The snapshot is still version 1's; the event of version 2 follows it.
    assert_eq!((a.meta.version, a.snapshot.explicit[0].as_str()), (2, "0"));
    assert_eq!(a.since.len(), 1);
    assert_eq!(a.since[0].activate, Some(vec!["x".to_string()]));
    assert_eq!(a.decision.decision_id, "d-x");
    // A checkpoint makes the stored snapshot current again.
    assert_eq!(
        s.append("a", 2, commit(2, "y")).await.unwrap(),
        Append::Done
    );
    let a = s.load("a").await.unwrap().unwrap();
    assert_eq!((a.meta.version, a.snapshot.explicit[0].as_str()), (3, "y"));
    assert!(a.since.is_empty());
}

fn remember(key: &str, fingerprint: &str, created_ms: i64, expired_before_ms: i64) -> Remember {
    Remember {
        record: Remembered {
            key: IdempotencyKey {
                scope: "a".into(),
                principal: String::new(),
                key: key.into(),
            },
            fingerprint: fingerprint.into(),
            response: StoredResponse {
                status: 200,
                headers: vec![("etag".into(), "\"2\"".into())],
                body: b"{}".to_vec(),
                body_from: None,
            },
            created_ms,
        },
        expired_before_ms,
        session: Some("a".into()),
    }
}

async fn a_key_is_stored_with_its_change_and_refuses_a_second_one_until_it_expires(
    backend: Backend,
) {
    let s = store_with(backend, &[("a", 1)]).await;
    let mut first = commit(1, "x");
    first.remember = Some(remember("k", "f1", 1000, 0));
    assert_eq!(s.append("a", 1, first).await.unwrap(), Append::Done);
    let key = remember("k", "", 0, 0).record.key;
    let got = s.recall(&key, 0).await.unwrap().unwrap();
    assert_eq!((got.fingerprint.as_str(), got.response.status), ("f1", 200));
    assert_eq!(got.response.headers[0].1, "\"2\"");
    // The same key again (a retry that raced the first): nothing is written.
    let mut again = commit(2, "y");
    again.remember = Some(remember("k", "f1", 2000, 0));
    assert_eq!(s.append("a", 2, again).await.unwrap(), Append::Duplicate);
    assert_eq!(s.version("a").await.unwrap(), Some(2));
    // Once expired, the key is free again and the old record is replaced.
    assert!(s.recall(&key, 1001).await.unwrap().is_none());
    let mut later = commit(2, "z");
    let mut sized = remember("k", "f2", 5000, 1001);
    // A record whose body is rebuilt from the log keeps only where from.
    sized.record.response.body = Vec::new();
    sized.record.response.body_from = Some(SessionAt {
        session: "a".into(),
        version: 3,
    });
    later.remember = Some(sized.clone());
    assert_eq!(s.append("a", 2, later).await.unwrap(), Append::Done);
    assert_eq!(s.recall(&key, 1001).await.unwrap(), Some(sized.record));
    // Keys go with their session.
    assert_eq!(s.delete("a", None, &erasing()).await.unwrap(), Delete::Done);
    assert!(s.recall(&key, 0).await.unwrap().is_none());
}

fn erasing() -> Erasing {
    Erasing {
        actor: Some("admin-1".into()),
        on_behalf_of: None,
        at: "2026-01-01T00:00:00Z".into(),
    }
}

async fn an_erasure_leaves_a_record_of_what_went_newest_first(backend: Backend) {
    let s = store_with(backend, &[("a", 1), ("b", 2)]).await;
    assert_eq!(
        s.append("a", 1, commit(1, "x")).await.unwrap(),
        Append::Done
    );
    assert_eq!(s.delete("a", None, &erasing()).await.unwrap(), Delete::Done);
    // A refused deletion records nothing.
    assert_eq!(
        s.delete("b", Some(9), &erasing()).await.unwrap(),
        Delete::Stale { current: 1 }
    );
    assert_eq!(
        s.delete("zz", None, &erasing()).await.unwrap(),
        Delete::NotFound
    );
    let by = Erasing {
        actor: None,
        ..erasing()
    };
    assert_eq!(s.delete("b", Some(1), &by).await.unwrap(), Delete::Done);
    let all = s.erasures(None, 10).await.unwrap();
    let seen: Vec<_> = all
        .iter()
        .map(|e| (e.session_id.as_str(), e.events, e.by.actor.as_deref()))
        .collect();
    assert_eq!(seen, [("b", 1, None), ("a", 2, Some("admin-1"))]);
    assert_eq!(all[1].framework, "f");
    // The keys of its labels (the fixture sets `room`), never their values.
    assert_eq!(all[1].label_keys, ["room"]);
    let rest = s.erasures(Some(all[0].seq), 10).await.unwrap();
    assert_eq!(rest, all[1..]);
}

async fn a_past_decision_is_found_by_its_id_with_what_rebuilds_its_version(backend: Backend) {
    let s = store_with(backend, &[("a", 1)]).await;
    let mut plain = commit(1, "x");
    plain.checkpoint = None;
    assert_eq!(s.append("a", 1, plain).await.unwrap(), Append::Done);
    // Version 2 follows the checkpoint of version 1.
    let p = s.past_decision("d-x").await.unwrap().unwrap();
    assert_eq!(
        (p.session_id.as_str(), p.version, p.changes.len()),
        ("a", 2, 1)
    );
    assert_eq!(p.base.as_ref().unwrap().explicit[0], "0");
    // A checkpoint at version 3 is past version 2: rebuilt from the creation instead.
    assert_eq!(
        s.append("a", 2, commit(2, "y")).await.unwrap(),
        Append::Done
    );
    let p = s.past_decision("d-x").await.unwrap().unwrap();
    assert_eq!((p.version, p.changes.len(), p.base.is_none()), (2, 2, true));
    assert_eq!(p.decision.decision_id, "d-x");
    let p = s.past_decision("d-y").await.unwrap().unwrap();
    assert_eq!((p.version, p.changes.len()), (3, 0));
    assert_eq!(p.base.unwrap().explicit[0], "y");
    assert!(s.past_decision("nope").await.unwrap().is_none());
    // The lookup uses the index of the UNIQUE decision_id column, not a scan. (PostgreSQL's
    // planner scans a table this small whatever its indexes; the index is the same UNIQUE.)
    if let Db::Sqlite { pool, .. } = &s.db {
        let plan: Vec<String> = sqlx::query(
            "EXPLAIN QUERY PLAN SELECT session_id FROM events WHERE decision_id = 'd-x'",
        )
        .fetch_all(pool)
        .await
        .unwrap()
        .iter()
        .map(|r| r.get::<String, _>("detail"))
        .collect();
        assert!(plan.iter().any(|d| d.contains("USING INDEX")), "{plan:?}");
    }
}

async fn events_come_in_either_order_within_a_window(backend: Backend) {
    let s = store_with(backend, &[("a", 1)]).await;
    for v in 1..5 {
        let c = commit(v, &format!("v{v}"));
        assert_eq!(s.append("a", v, c).await.unwrap(), Append::Done);
    }
    let versions = |w: EventWindow| {
        let s = &s;
        async move {
            s.events_in("a", w, 10)
                .await
                .unwrap()
                .unwrap()
                .iter()
                .map(|e| e.version)
                .collect::<Vec<_>>()
        }
    };
    let w = EventWindow {
        after: 1,
        before: Some(5),
        descending: true,
    };
    assert_eq!(versions(w).await, [4, 3, 2]);
    let w = EventWindow {
        descending: false,
        ..w
    };
    assert_eq!(versions(w).await, [2, 3, 4]);
    assert_eq!(versions(EventWindow::default()).await, [1, 2, 3, 4, 5]);
}

async fn deletes_are_conditional_and_take_the_events_along(backend: Backend) {
    let s = store_with(backend, &[("a", 1)]).await;
    assert_eq!(
        s.delete("a", Some(4), &erasing()).await.unwrap(),
        Delete::Stale { current: 1 }
    );
    assert!(s.load("a").await.unwrap().is_some());
    assert_eq!(
        s.delete("a", Some(1), &erasing()).await.unwrap(),
        Delete::Done
    );
    assert_eq!(
        s.delete("a", None, &erasing()).await.unwrap(),
        Delete::NotFound
    );
    assert!(s.events("a", 0, 10).await.unwrap().is_none());
    assert_eq!(s.number("SELECT COUNT(*) FROM events").await, 0);
}

/// The whole log after `after`, as `(seq, "session vN" | "session erased")`.
async fn log_of(s: &dyn SessionStore, after: i64) -> Vec<(i64, String)> {
    s.log_after(after, &LogFilter::default(), 10)
        .await
        .unwrap()
        .iter()
        .map(|e| match e {
            LogEntry::Change {
                seq,
                session_id,
                event,
                ..
            } => (*seq, format!("{session_id} v{}", event.version)),
            LogEntry::Erased {
                seq, session_id, ..
            } => (*seq, format!("{session_id} erased")),
        })
        .collect()
}

async fn the_log_sequence_numbers_every_entry_once_and_never_again(backend: Backend) {
    let s = store_with(backend, &[("a", 1), ("b", 2)]).await;
    assert_eq!(s.last_seq().await.unwrap(), 2);
    assert_eq!(
        s.append("a", 1, commit(1, "1")).await.unwrap(),
        Append::Done
    );
    assert_eq!(
        log_of(&*s, 0).await,
        [(1, "a v1".into()), (2, "b v1".into()), (3, "a v2".into())]
    );
    // Erasing the newest entries frees no number: the erasure takes the next one, and so
    // does the next session.
    assert_eq!(s.delete("a", None, &erasing()).await.unwrap(), Delete::Done);
    let record = SessionRecord {
        meta: SessionMeta {
            id: "c".into(),
            framework: "f".into(),
            framework_revision: 1,
            version: 1,
            created_at: "t".into(),
            created_ms: 3,
            updated_at: "t".into(),
            updated_ms: 3,
        },
        snapshot: snapshot("0"),
        since: Vec::new(),
        decision: decision("d-c"),
    };
    s.create(&record, &event(1, "d-c"), None).await.unwrap();
    assert_eq!(
        log_of(&*s, 0).await,
        [
            (2, "b v1".into()),
            (4, "a erased".into()),
            (5, "c v1".into())
        ]
    );
    assert_eq!(log_of(&*s, 4).await, [(5, "c v1".into())]);
    assert_eq!(s.last_seq().await.unwrap(), 5);
    // The framework filter applies to erasures too.
    let other = LogFilter {
        framework: Some("g".into()),
        ..LogFilter::default()
    };
    assert!(s.log_after(0, &other, 10).await.unwrap().is_empty());
}

async fn documents_are_stored_tagged_with_their_format(backend: Backend) {
    let s = store_with(backend, &[("a", 1)]).await;
    let snapshot = s
        .text("SELECT snapshot FROM checkpoints WHERE session_id = 'a'")
        .await;
    let decision = s.text("SELECT decision FROM sessions WHERE id = 'a'").await;
    assert!(snapshot.starts_with("{\"format\":1,"), "{snapshot}");
    assert!(decision.starts_with("{\"format\":1,"), "{decision}");
    // A document this build cannot read is an error naming the row, not a default.
    s.execute("UPDATE checkpoints SET snapshot = '{\"format\":9}' WHERE session_id = 'a'")
        .await;
    let e = s.load("a").await.unwrap_err();
    assert!(matches!(&e, StoreError::Format { what: "snapshot", id, .. } if id == "a"));
}
