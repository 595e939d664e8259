//! Impact before publishing (issue 24 item 3): `app::impact` over the frailty framework's full
//! pattern space and over 10,000 stored sessions.
//!
//! The candidate is the frailty framework revised: T8 removed (with its attack on CR7), CG5
//! weighs 0.9 and T3 0.2. Patterns: every activation pattern of the 20 observations of both
//! revisions (2^20), each revision's completions walked once, compared pattern by pattern;
//! median of `RUNS`. Sessions: `SESSIONS` frailty sessions created through the service on a
//! temporary SQLite file (seeded random active sets of 2 to 7 free arguments, Example 1's
//! preferences), then the whole impact as `mupqbaf impact --database` runs it: pages of 1000
//! through `Service::impact` (each session loaded from the store, carried, decided on both
//! revisions, the changed ones explained), without and with the patterns.
//!
//! ```sh
//! cargo bench --bench impact
//! MUPQBAF_IMPACT_SESSIONS=2000 cargo bench --bench impact
//! ```

use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use mupqbaf::api::change::explain_what_if;
use mupqbaf::api::framework::{FrameworkSpec, builtin_frameworks};
use mupqbaf::api::session::CreateSession;
use mupqbaf::app::Service;
use mupqbaf::app::impact::{ImpactQuery, patterns};
use mupqbaf::app::session::Template;
use mupqbaf::app::store::SessionFilter;
use mupqbaf::store::SqliteStore;

const RUNS: usize = 5;

fn candidate() -> Template {
    let mut spec: FrameworkSpec = builtin_frameworks().remove(0);
    spec.arguments.retain(|a| a.id != "T8");
    spec.relations.retain(|r| r.from != "T8");
    for a in &mut spec.arguments {
        match a.id.as_str() {
            "CG5" => a.base_score = Some(0.9),
            "T3" => a.base_score = Some(0.2),
            _ => {}
        }
    }
    spec.template().expect("the candidate is valid")
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

/// The whole impact of `to` over every stored session of `from`, a page of 1000 at a time:
/// (sessions, changed, not carried, pattern changes when asked).
async fn whole(
    app: &Service,
    from: &Arc<Template>,
    to: &Arc<Template>,
    with_patterns: bool,
) -> (usize, usize, usize, Option<u64>) {
    let (mut n, mut changed, mut refused, mut pattern_changes) = (0, 0, 0, None);
    let mut after = None;
    loop {
        let query = ImpactQuery {
            from: from.clone(),
            to: to.clone(),
            filter: SessionFilter::default(),
            after: after.take(),
            limit: 1000,
            patterns: with_patterns && pattern_changes.is_none(),
        };
        let page = app.impact(query, explain_what_if).await.expect("admitted");
        if let Some(p) = &page.patterns {
            pattern_changes = Some(p.changed);
        }
        n += page.sessions.len();
        for s in &page.sessions {
            match &s.carried {
                Ok(c) if c.decision_changed => changed += 1,
                Ok(_) => {}
                Err(_) => refused += 1,
            }
        }
        match page.next {
            Some(next) => after = Some(next),
            None => break,
        }
    }
    (n, changed, refused, pattern_changes)
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let sessions: usize = std::env::var("MUPQBAF_IMPACT_SESSIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let frailty = builtin_frameworks().remove(0).template().expect("frailty");
    let to = Arc::new(candidate());

    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..RUNS {
        let t = Instant::now();
        let p = patterns(&frailty, &to).expect("2^20 patterns");
        times.push(t.elapsed());
        last = Some(p);
    }
    let p = last.expect("ran");
    println!(
        "patterns: {} observations, {} patterns, {} change; median of {RUNS}: {:.1} ms",
        p.observations.len(),
        p.patterns,
        p.changed,
        median(times).as_secs_f64() * 1e3
    );

    let dir = tempfile::tempdir().expect("tempdir");
    let db = dir.path().join("impact.db");
    let store = Arc::new(SqliteStore::open(&db, 4).await.expect("open"));
    let builtins = builtin_frameworks().iter().map(Into::into).collect();
    let app = Arc::new(Service::new(store.clone(), 0));
    app.frameworks().ensure(builtins).await.expect("frameworks");
    let from = app
        .frameworks()
        .template("frailty-repeat")
        .await
        .expect("read")
        .expect("built in");
    let free = [
        "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T2b", "CG1", "CG2", "CG3", "CG4", "CG5", "CR1",
        "CR2", "CR3", "CR4", "CR5", "CR6", "CR7",
    ];
    let mut rng = Pcg64::seed_from_u64(24);
    let bodies: Vec<CreateSession> = (0..sessions)
        .map(|i| {
            let k = rng.random_range(2..=7);
            let active: Vec<&str> = free.choose_multiple(&mut rng, k).copied().collect();
            serde_json::from_value(serde_json::json!({
                "framework": "frailty-repeat",
                "active": active,
                "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                                "care_recipient": {"r": "-", "not_r": "+"}},
                "labels": {"room": format!("room-{}", i % 50)}
            }))
            .expect("a session body")
        })
        .collect();
    let t = Instant::now();
    // Sixteen writers at once, so the group commit batches them.
    let chunks: Vec<Vec<CreateSession>> = bodies
        .chunks(sessions.div_ceil(16))
        .map(<[_]>::to_vec)
        .collect();
    let mut tasks = Vec::new();
    for chunk in chunks {
        let (app, from) = (app.clone(), from.clone());
        tasks.push(tokio::spawn(async move {
            for body in chunk {
                let resolved = body.resolve(&from).expect("resolves");
                app.create(&from, resolved).await.expect("created");
            }
        }));
    }
    for task in tasks {
        task.await.expect("writer");
    }
    println!(
        "created {sessions} sessions in {:.1} s",
        t.elapsed().as_secs_f64()
    );

    for with_patterns in [false, true] {
        let mut times = Vec::new();
        let mut counts = None;
        for _ in 0..3 {
            let t = Instant::now();
            counts = Some(whole(&app, &from, &to, with_patterns).await);
            times.push(t.elapsed());
        }
        let (n, changed, refused, pattern_changes) = counts.expect("ran");
        let m = median(times);
        println!(
            "sessions{}: {n} examined, {changed} change (explained), {refused} cannot be carried; \
             median of 3: {:.2} s ({:.0} µs per session){}",
            if with_patterns { " + patterns" } else { "" },
            m.as_secs_f64(),
            m.as_secs_f64() * 1e6 / n.max(1) as f64,
            pattern_changes.map_or(String::new(), |c| format!(", {c} patterns change"))
        );
    }
}
