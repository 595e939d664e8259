//! The session service (`app::Service`) without HTTP: the same service over one SQLite file
//! shared by two "processes" (two stores, two caches), concurrent changes, and the CLI-free use of
//! the edge's resolution.

use std::sync::Arc;

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::api::session::{ChangeSet, CreateSession, resolve};
use mupqbaf::app::{AppError, Explain, Service};
use mupqbaf::store::SqliteStore;

async fn service(path: &std::path::Path, shared: bool) -> Service {
    service_with_cache(path, shared, 64).await
}

async fn service_with_cache(path: &std::path::Path, shared: bool, cache: usize) -> Service {
    let store = SqliteStore::open(path, 4).await.unwrap().shared(shared);
    let app = Service::new(Arc::new(store), cache);
    let builtins = builtin_frameworks().iter().map(Into::into).collect();
    app.frameworks().ensure(builtins).await.unwrap();
    app
}

fn change(json: &str) -> ChangeSet {
    serde_json::from_str(json).unwrap()
}

async fn create(app: &Service) -> String {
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
    let resolved = body.resolve(&template).unwrap();
    app.create(&template, resolved)
        .await
        .unwrap()
        .meta
        .id
        .clone()
}

#[tokio::test]
async fn two_processes_sharing_a_database_see_each_others_changes() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("shared.db");
    let a = service(&db, true).await;
    let b = service(&db, true).await;
    let id = create(&a).await;
    // B fills its cache at version 1 ...
    let seen = b.get(&id).await.unwrap();
    assert_eq!(seen.meta.version, 1);
    assert_eq!(seen.decision.decision.selected.as_deref(), Some("r"));
    // ... A changes the session; B's next read checks the version and serves the new state.
    let c = change(r#"{"activate":["T3"]}"#);
    let changed = a.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    assert_eq!(changed.meta.version, 2);
    let seen = b.get(&id).await.unwrap();
    assert_eq!(seen.meta.version, 2);
    assert_eq!(seen.decision.decision_id, changed.decision.decision_id);
    assert_eq!(seen.decision.decision.selected.as_deref(), Some("not_r"));
    // B's change based on its (now current) copy chains after A's.
    let c = change(r#"{"deactivate":["T3"]}"#);
    let after = b.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    assert_eq!(after.meta.version, 3);
    // A deletion by B is seen by A, whose cached copy would otherwise still answer.
    b.delete(&id, None).await.unwrap();
    assert!(matches!(
        a.get(&id).await,
        Err(AppError::NotFound {
            what: "session",
            ..
        })
    ));
}

#[tokio::test]
async fn a_change_applies_to_the_current_version_and_a_conditional_one_to_its_version_only() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("race.db");
    let a = service(&db, true).await;
    let b = service(&db, true).await;
    let id = create(&a).await;
    // Both hold version 1 in their caches.
    a.get(&id).await.unwrap();
    b.get(&id).await.unwrap();
    let c = change(r#"{"activate":["T3"]}"#);
    a.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    // B's unconditional change is re-resolved against version 2 and lands as version 3.
    let c = change(r#"{"base_scores":{"CG4":0.9}}"#);
    let e = b.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    assert_eq!(e.meta.version, 3);
    assert_eq!(e.session.active_ids(), ["T1", "T3", "CG4", "CG5", "CR3"]);
    // A conditional change based on version 2 is refused with the version it lost to.
    let c = change(r#"{"activate":["CG1"]}"#);
    let only_2 = |v: i64| v == 2;
    let r = a.apply(&id, Some(&only_2), |s| resolve(s, &c)).await;
    assert!(matches!(r, Err(AppError::Stale { current: 3 })), "{r:?}");
    let events = a.events(&id, 0, 10).await.unwrap();
    assert_eq!(events.len(), 3);
}

#[tokio::test]
async fn concurrent_unconditional_changes_are_all_recorded_once() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("many.db");
    let app = Arc::new(service(&db, false).await);
    let id = create(&app).await;
    // More concurrent writers than the service retries a lost race: changes of one session take
    // turns in the process, so none is refused as contended.
    let scores: Vec<String> = (1..=48)
        .map(|i| format!("{:.3}", i as f64 / 50.0))
        .collect();
    let tasks: Vec<_> = scores
        .iter()
        .map(|x| {
            let app = app.clone();
            let id = id.clone();
            let c = change(&format!(r#"{{"base_scores":{{"CG4":{x}}}}}"#));
            tokio::spawn(async move {
                app.apply(&id, None, |s| resolve(s, &c))
                    .await
                    .map(|e| e.meta.version)
            })
        })
        .collect();
    let mut versions = Vec::new();
    for t in tasks {
        versions.push(t.await.unwrap().unwrap());
    }
    versions.sort();
    assert_eq!(versions, (2..=49).collect::<Vec<i64>>());
    let events = app.events(&id, 0, 100).await.unwrap();
    assert_eq!(events.len(), 49);
    let current = app.get(&id).await.unwrap();
    assert_eq!(current.meta.version, 49);
    // The explained decision is computed once per version and memoised.
    let first = app
        .decision(&current, Explain::Relations, |r| r.explanation.clone())
        .await
        .unwrap();
    let again = app
        .decision(&current, Explain::Relations, |_| None)
        .await
        .unwrap();
    assert!(first.is_some());
    assert!(Arc::ptr_eq(&first, &again));
}

/// The session cache keeps to its byte budget as well as its count: sessions that added many
/// arguments weigh more, so fewer of them stay cached, and they are still served (from the store).
#[tokio::test]
async fn the_session_cache_is_bounded_by_estimated_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(&dir.path().join("cache.db"), 4)
        .await
        .unwrap();
    const BUDGET: usize = 400_000;
    let app = Service::new(Arc::new(store), 64).with_cache_bytes(BUDGET);
    let builtins = builtin_frameworks().iter().map(Into::into).collect();
    app.frameworks().ensure(builtins).await.unwrap();
    let added: Vec<String> = (0..300)
        .map(|i| format!(r#"{{"id":"X{i}","owner":"caregiver","label":"added {i}"}}"#))
        .collect();
    let relations: Vec<String> = (0..300)
        .map(|i| format!(r#"{{"type":"attack","from":"X{i}","to":"CR2"}}"#))
        .collect();
    let grow = change(&format!(
        r#"{{"add_arguments":[{}],"add_relations":[{}]}}"#,
        added.join(","),
        relations.join(",")
    ));
    let mut ids = Vec::new();
    for _ in 0..12 {
        let id = create(&app).await;
        let grown = app.apply(&id, None, |s| resolve(s, &grow)).await.unwrap();
        assert!(
            grown.session.estimated_bytes() > BUDGET / 12,
            "each is heavy"
        );
        let _ = app
            .decision(&grown, Explain::Relations, |r| r.explanation.clone())
            .await
            .unwrap();
        let (cached, bytes) = app.cache_usage();
        assert!(bytes <= BUDGET, "{bytes} bytes cached, budget {BUDGET}");
        assert!(cached >= 1);
        ids.push(id);
    }
    let (cached, _) = app.cache_usage();
    assert!(
        cached < 12,
        "the budget, not the count (64), bounded the cache: {cached}"
    );
    // Evicted sessions are read back from the store.
    for id in &ids {
        assert_eq!(
            app.get(id).await.unwrap().session.added_arguments().len(),
            300
        );
    }
    assert!(app.cache_usage().1 <= BUDGET);
}

/// A random change set for the frailty template (and the arguments added so far): activations,
/// deactivations, base scores, preference rows, an added argument with a relation, semantics.
fn random_change(rng: &mut rand_pcg::Pcg64, ids: &mut Vec<String>, n: usize) -> String {
    use rand::Rng;
    let pick =
        |rng: &mut rand_pcg::Pcg64, ids: &[String]| ids[rng.random_range(0..ids.len())].clone();
    let mut fields = Vec::new();
    match rng.random_range(0..6) {
        0 => fields.push(format!(r#""activate":["{}"]"#, pick(rng, ids))),
        1 => fields.push(format!(r#""deactivate":["{}"]"#, pick(rng, ids))),
        2 => {
            let score = rng.random_range(0..=1000) as f64 / 1000.0;
            fields.push(format!(r#""base_scores":{{"{}":{score}}}"#, pick(rng, ids)));
        }
        3 => {
            let sign = ["+", "-", "0"][rng.random_range(0..3)];
            let user = ["caregiver", "care_recipient"][rng.random_range(0..2)];
            fields.push(format!(r#""preferences":{{"{user}":{{"r":"{sign}"}}}}"#));
        }
        4 => {
            let id = format!("X{n}");
            let to = ["r", "not_r"][rng.random_range(0..2)];
            let kind = ["attack", "support"][rng.random_range(0..2)];
            fields.push(format!(
                r#""add_arguments":[{{"id":"{id}","owner":"caregiver","base_score":0.3}}],
                   "add_relations":[{{"type":"{kind}","from":"{id}","to":"{to}"}}],
                   "activate":["{id}"]"#
            ));
            ids.push(id);
        }
        _ => {
            let s = ["quadratic_energy", "df_quad", "euler_based"][rng.random_range(0..3)];
            fields.push(format!(r#""semantics":"{s}""#));
        }
    }
    format!("{{{}}}", fields.join(","))
}

#[tokio::test]
async fn a_session_loaded_from_its_checkpoint_and_events_equals_the_live_one() {
    use rand::SeedableRng;
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("replay.db");
    let live = service(&db, false).await;
    let mut replayed_some = 0;
    for seed in 0..6u64 {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let id = create(&live).await;
        let mut ids: Vec<String> = ["T2", "T3", "T4", "CG1", "CG2", "CG4", "CR1", "CR2", "CR5"]
            .map(String::from)
            .to_vec();
        for n in 0..60 {
            let c = change(&random_change(&mut rng, &mut ids, n));
            // Some random changes are refused (a derived argument kept on, say): they write
            // nothing, and the next one follows.
            let Ok(now) = live.apply(&id, None, |s| resolve(s, &c)).await else {
                continue;
            };
            // A service without a cache loads the session: checkpoint + replayed events.
            let fresh = service(&db, true).await;
            let loaded = fresh.get(&id).await.unwrap();
            assert_eq!(loaded.meta, now.meta);
            assert_eq!(loaded.since, now.since, "seed {seed} step {n}");
            assert_eq!(
                loaded.session.snapshot(),
                now.session.snapshot(),
                "seed {seed} step {n}"
            );
            assert_eq!(loaded.session.state(), now.session.state());
            assert_eq!(loaded.decision, now.decision);
            // The replayed state decides exactly as the recorded decision says.
            assert_eq!(loaded.session.evaluate().decision, now.decision.decision);
            if loaded.since.events > 0 {
                replayed_some += 1;
            }
        }
    }
    // Most loads replayed events after a checkpoint (else this would test snapshots only).
    assert!(replayed_some > 100, "{replayed_some}");
}

#[tokio::test]
async fn label_changes_survive_checkpoint_and_replay() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("labels.db");
    // No cache: every read rebuilds the session from its checkpoint and the events after it.
    let app = service_with_cache(&db, false, 0).await;
    let template = app
        .frameworks()
        .template("frailty-repeat")
        .await
        .unwrap()
        .unwrap();
    let body: CreateSession = serde_json::from_str(
        r#"{"framework":"frailty-repeat","labels":{"subject":"p-0042","room":"3B","robot":"tiago-2"}}"#,
    )
    .unwrap();
    let id = app
        .create(&template, body.resolve(&template).unwrap())
        .await
        .unwrap()
        .meta
        .id
        .clone();
    // Enough small changes that one of them writes a checkpoint (their weight passes the
    // session's), and then some more that follow it as events.
    for i in 0..100 {
        let c = change(&format!(r#"{{"labels":{{"room":"r-{i}","robot":null}}}}"#));
        app.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    }
    let c = change(r#"{"labels":{"bed":"7"}}"#);
    app.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    let (checkpoint, snapshot): (i64, String) =
        sqlx::query_as("SELECT version, snapshot FROM checkpoints WHERE session_id = ?")
            .bind(&id)
            .fetch_one(&pool)
            .await
            .unwrap();
    assert!(
        (2..102).contains(&checkpoint),
        "a checkpoint after creation, events after it: {checkpoint}"
    );
    assert!(snapshot.contains(r#""labels":{"#), "{snapshot}");
    let want = [("bed", "7"), ("room", "r-99"), ("subject", "p-0042")]
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .into_iter()
        .collect::<std::collections::BTreeMap<_, _>>();
    let replayed = app.get(&id).await.unwrap();
    assert_eq!(replayed.meta.version, 102);
    assert_eq!(replayed.session.labels(), &want);
    // Another process over the same file (a restart) rebuilds the same labels.
    let other = service(&db, false).await;
    assert_eq!(other.get(&id).await.unwrap().session.labels(), &want);
    // And the list's copy (session_labels) agrees.
    let rows: Vec<(String, String)> =
        sqlx::query_as("SELECT key, value FROM session_labels WHERE session_id = ? ORDER BY key")
            .bind(&id)
            .fetch_all(&pool)
            .await
            .unwrap();
    assert_eq!(rows, want.into_iter().collect::<Vec<_>>());
}
