//! The session list's search over 100,000 sessions (issue 11): the store's list query, timed.
//!
//! Creates one frailty session through the store (real stored documents), then copies it in one
//! transaction into `SESSIONS` sessions with three labels each (`room` of 200 values, `robot` of
//! 50, a unique `subject`), decisions one third `tie` and two thirds `resolved` (half of those
//! selecting `r`), and change times spread over the whole range, so the filters have realistic
//! selectivities. Then runs each list query `RUNS` times (first page of 100, as the API asks the
//! store for 101) and prints p50 and p99.
//!
//! ```sh
//! cargo bench --bench search
//! MUPQBAF_SEARCH_SESSIONS=20000 cargo bench --bench search
//! ```

use std::sync::Arc;
use std::time::{Duration, Instant};

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::api::session::CreateSession;
use mupqbaf::app::Service;
use mupqbaf::app::store::{ListOrder, SessionFilter, SessionStore};
use mupqbaf::mup::DecisionStatus;
use mupqbaf::store::SqliteStore;

const RUNS: usize = 200;
const PAGE: u32 = 101;

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let sessions: i64 = std::env::var("MUPQBAF_SEARCH_SESSIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let dir = tempfile::tempdir().expect("tempdir");
    let db = dir.path().join("search.db");
    let store = Arc::new(SqliteStore::open(&db, 4).await.expect("open"));
    let app = Service::new(store.clone(), 0);
    let builtins = builtin_frameworks().iter().map(Into::into).collect();
    app.frameworks().ensure(builtins).await.expect("frameworks");
    let template = app
        .frameworks()
        .template("frailty-repeat")
        .await
        .unwrap()
        .unwrap();
    let body: CreateSession = serde_json::from_str(
        r#"{"framework":"frailty-repeat","active":["CG4","CG5","CR3"],
            "preferences":{"caregiver":{"r":"+","not_r":"-"},"care_recipient":{"r":"-","not_r":"+"}}}"#,
    )
    .unwrap();
    let first = app
        .create(&template, body.resolve(&template).unwrap())
        .await
        .expect("create");
    let base_ms = first.meta.created_ms;

    // The copies, in one transaction on a second connection (the store's schema and documents).
    let t = Instant::now();
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    let mut tx = pool.begin().await.unwrap();
    sqlx::query(
        "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < ?1) \
         INSERT INTO sessions (id, framework, version, snapshot, decision, created_at, \
             created_ms, updated_at, status, selected, updated_ms, preferences) \
         SELECT printf('00000000-0000-7000-8000-%012d', i), s.framework, 1, '', s.decision, \
             s.created_at, ?2 + i, s.updated_at, \
             CASE WHEN i % 3 = 0 THEN 'tie' ELSE 'resolved' END, \
             CASE WHEN i % 3 = 0 THEN NULL WHEN i % 2 = 0 THEN 'r' ELSE 'not_r' END, \
             ?2 + (i * 7919) % ?1, s.preferences \
         FROM n, sessions s WHERE s.id = ?3",
    )
    .bind(sessions)
    .bind(base_ms)
    .bind(&first.meta.id)
    .execute(&mut *tx)
    .await
    .unwrap();
    sqlx::query(
        "INSERT INTO session_labels (session_id, key, value) \
         SELECT id, 'room', 'room-' || (CAST(substr(id, 25) AS INTEGER) % 200) FROM sessions \
         WHERE id LIKE '00000000-%' \
         UNION ALL SELECT id, 'robot', 'robot-' || (CAST(substr(id, 25) AS INTEGER) % 50) \
         FROM sessions WHERE id LIKE '00000000-%' \
         UNION ALL SELECT id, 'subject', 'p-' || substr(id, 25) FROM sessions \
         WHERE id LIKE '00000000-%'",
    )
    .execute(&mut *tx)
    .await
    .unwrap();
    tx.commit().await.unwrap();
    sqlx::query("ANALYZE").execute(&pool).await.unwrap();
    pool.close().await;
    println!(
        "inserted {sessions} sessions with 3 labels each in {:.1} s",
        t.elapsed().as_secs_f64()
    );

    let label = |k: &str, v: &str| (k.to_string(), v.to_string());
    let queries: Vec<(&str, SessionFilter)> = vec![
        (
            "label=room=room-18&status=resolved&selected=r&order=updated",
            SessionFilter {
                labels: vec![label("room", "room-18")],
                status: Some(DecisionStatus::Resolved),
                selected: Some("r".into()),
                order: ListOrder::Updated,
                ..SessionFilter::default()
            },
        ),
        (
            "framework=frailty-repeat&status=resolved&updated_after=(middle)&order=updated",
            SessionFilter {
                framework: Some("frailty-repeat".into()),
                status: Some(DecisionStatus::Resolved),
                updated_after_ms: Some(base_ms + sessions / 2),
                order: ListOrder::Updated,
                ..SessionFilter::default()
            },
        ),
        (
            "label=room=room-17&label=robot=robot-17&status=tie",
            SessionFilter {
                labels: vec![label("room", "room-17"), label("robot", "robot-17")],
                status: Some(DecisionStatus::Tie),
                ..SessionFilter::default()
            },
        ),
        (
            "label=subject=p-000000012345 (one session)",
            SessionFilter {
                labels: vec![label("subject", "p-000000012345")],
                ..SessionFilter::default()
            },
        ),
        ("(no filter)", SessionFilter::default()),
        (
            "order=updated (no filter)",
            SessionFilter {
                order: ListOrder::Updated,
                ..SessionFilter::default()
            },
        ),
    ];
    println!("{RUNS} runs each, first page ({PAGE} rows asked):");
    for (name, filter) in &queries {
        let mut times = Vec::with_capacity(RUNS);
        let mut found = 0;
        for _ in 0..RUNS {
            let t = Instant::now();
            found = store.list(filter, None, PAGE).await.expect("list").len();
            times.push(t.elapsed());
        }
        times.sort();
        println!(
            "  {name}: {found} rows, p50 {:.2} ms, p99 {:.2} ms",
            percentile(&times, 0.5).as_secs_f64() * 1e3,
            percentile(&times, 0.99).as_secs_f64() * 1e3
        );
    }
}
