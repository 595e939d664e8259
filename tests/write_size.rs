//! Bytes a PATCH writes, for BENCHMARKS.md (a measurement, not a check: `#[ignore]`d). Drives the
//! session service over a real SQLite file and reads the process's `wchar` from `/proc/self/io`
//! (every byte SQLite hands to `write(2)`: WAL frames and the checkpoints that copy them into the
//! database file) around 2048 small change sets (two checkpoint periods), on a session of the
//! template alone and one with 10,000 and one with 50,000 added arguments; each without an
//! idempotency key and with one (whose record keeps the version the answer is the view of, as
//! the PATCH handler stores it since issue 22, item 3). Run alone so nothing else writes
//! meanwhile:
//!
//! `cargo test --release --test integration write_size:: -- --ignored --nocapture`

use std::sync::Arc;

use axum::http::StatusCode;
use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::api::session::{ChangeSet, CreateSession, resolve};
use mupqbaf::app::store::{IdempotencyKey, StoredResponse};
use mupqbaf::app::{Entry, Idempotent, Service, Write};
use mupqbaf::http::idempotency::stored_from_log;
use mupqbaf::store::SqliteStore;
use sha2::{Digest, Sha256};

/// Two full checkpoint periods, so the figure is the amortised one.
const PATCHES: usize = 2 * mupqbaf::app::sessions::MAX_REPLAY as usize;

fn wchar() -> u64 {
    let io = std::fs::read_to_string("/proc/self/io").expect("/proc/self/io (Linux)");
    io.lines()
        .find_map(|l| l.strip_prefix("wchar: "))
        .and_then(|v| v.trim().parse().ok())
        .expect("wchar")
}

fn change(json: &str) -> ChangeSet {
    serde_json::from_str(json).unwrap()
}

/// How the measured change sets are made.
#[derive(Clone, Copy, Debug)]
enum Keyed {
    /// Without an idempotency key.
    No,
    /// With a key whose record names the version the answer is the view of.
    Version,
}

/// A key as random as a UUID v4, 36 characters.
fn random_key(i: usize) -> String {
    let digest = Sha256::digest(i.to_le_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    hex[..36].to_string()
}

fn with_version(e: &Entry) -> StoredResponse {
    stored_from_log(StatusCode::OK, e)
}

async fn bytes_per_patch(added: usize, keyed: Keyed) -> (f64, u64) {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("size.db");
    let store = SqliteStore::open(&db, 4).await.unwrap();
    let app = Service::new(Arc::new(store), 64);
    let builtins = builtin_frameworks().iter().map(Into::into).collect();
    app.frameworks().ensure(builtins).await.unwrap();
    let template = app
        .frameworks()
        .template("frailty-repeat")
        .await
        .unwrap()
        .unwrap();
    let body: CreateSession =
        serde_json::from_str(r#"{"framework":"frailty-repeat","active":["CG4","CG5","CR3"]}"#)
            .unwrap();
    let id = app
        .create(&template, body.resolve(&template).unwrap())
        .await
        .unwrap()
        .meta
        .id
        .clone();
    for chunk in 0..added.div_ceil(1000) {
        let ids: Vec<String> = (chunk * 1000..((chunk + 1) * 1000).min(added))
            .map(|i| format!("A{i}"))
            .collect();
        let arguments: Vec<String> = ids
            .iter()
            .map(|id| format!(r#"{{"id":"{id}","owner":"caregiver","base_score":0.3}}"#))
            .collect();
        let relations: Vec<String> = ids
            .iter()
            .map(|id| format!(r#"{{"type":"attack","from":"{id}","to":"CG1"}}"#))
            .collect();
        let c = change(&format!(
            r#"{{"add_arguments":[{}],"add_relations":[{}]}}"#,
            arguments.join(","),
            relations.join(",")
        ));
        app.apply(&id, None, |s| resolve(s, &c)).await.unwrap();
    }
    let before = wchar();
    for i in 0..PATCHES {
        // A 40-byte change set.
        let c = change(&format!(r#"{{"base_scores":{{"CG1":0.{:03}}}}}"#, i % 1000));
        let idempotent = match keyed {
            Keyed::No => None,
            // Keys as clients make them (random UUIDs), scoped by the session like a PATCH's.
            Keyed::Version => Some(Idempotent {
                key: IdempotencyKey {
                    scope: id.clone(),
                    principal: String::new(),
                    key: random_key(i),
                },
                fingerprint: format!("{:064x}", i),
                respond: &with_version,
            }),
        };
        let write = Write {
            idempotent,
            committing: None,
        };
        app.apply_with(&id, None, |s| resolve(s, &c), write)
            .await
            .unwrap();
    }
    let written = wchar() - before;
    (written as f64 / PATCHES as f64, written)
}

#[tokio::test]
#[ignore = "a measurement for BENCHMARKS.md; run alone with --ignored --nocapture"]
async fn bytes_written_per_patch() {
    // `MUPQBAF_WRITE_SIZE_ADDED=10000` measures one size.
    let sizes: Vec<usize> = std::env::var("MUPQBAF_WRITE_SIZE_ADDED")
        .ok()
        .map(|v| v.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![0, 10_000, 50_000]);
    for added in sizes {
        for keyed in [Keyed::No, Keyed::Version] {
            let (per_patch, total) = bytes_per_patch(added, keyed).await;
            println!(
                "session with {added} added arguments, key {keyed:?}: {PATCHES} PATCHes wrote \
                 {total} bytes, {per_patch:.0} bytes per PATCH"
            );
        }
    }
}
