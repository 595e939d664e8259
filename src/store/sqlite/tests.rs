//! What only SQLite can be tested for; the contract every backend keeps is `store::contract`.

use sqlx::{AssertSqlSafe, Row};

use super::SqliteStore;
use crate::app::store::{Append, SessionStore, StoreError};
use crate::store::contract::{commit, event, record};

#[tokio::test]
async fn a_full_disk_refuses_writes_and_readiness_until_a_write_succeeds() {
    // `max_page_count` makes SQLite answer SQLITE_FULL exactly as a full disk does. The
    // in-memory store has one connection, so the pragma holds for every statement below.
    let s = SqliteStore::open_url("sqlite::memory:").await.unwrap();
    let pool = s.pool().clone();
    sqlx::query(
        "INSERT INTO frameworks (id, spec, builtin, created_at) VALUES ('f', '{}', 1, 't')",
    )
    .execute(&pool)
    .await
    .unwrap();
    let created = s.create(&record("a", 1), &event(1, "d-a"), None).await;
    assert_eq!(created.unwrap(), Append::Done);
    let pages: i64 = sqlx::query("PRAGMA page_count")
        .fetch_one(&pool)
        .await
        .unwrap()
        .get(0);
    sqlx::query(AssertSqlSafe(format!("PRAGMA max_page_count = {pages}")))
        .execute(&pool)
        .await
        .unwrap();
    let mut big = commit(1, "x");
    big.checkpoint.as_mut().unwrap().explicit =
        (0..20_000).map(|i| format!("argument-{i}")).collect();
    let e = s.append("a", 1, big.clone()).await.unwrap_err();
    assert!(matches!(e, StoreError::Full(_)), "{e:?}");
    assert!(matches!(s.ping().await, Err(StoreError::Full(_))));
    // Nothing was written.
    assert_eq!(s.version("a").await.unwrap(), Some(1));
    // Space again: the next write succeeds and the store is ready.
    sqlx::query("PRAGMA max_page_count = 1073741823")
        .execute(&pool)
        .await
        .unwrap();
    assert_eq!(s.append("a", 1, big).await.unwrap(), Append::Done);
    s.ping().await.unwrap();
}
