//! The change-explanation search (issue 21): 14, 18 and 22 candidates, each an argument added to
//! a two-option QBAF (half support o2, half attack o1, seeded base scores), so many small subsets
//! are sufficient. For each size: the default search (its 2 s time budget), a count bound of
//! 20 000 reversals as the search had before (for comparison), and the exact search (no budget):
//! time, whether exact, sizes covered, and minimal sets found against the exact search's.
//!
//! ```sh
//! cargo bench --bench change
//! MUPQBAF_CHANGE_SIZES=14,18 cargo bench --bench change
//! ```

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use mupqbaf::explain::change::{
    ChangeExplanation, ChangeProblem, DEFAULT_BUDGET, Side, explain_change, explain_change_until,
    explain_change_within, semantics_strengths,
};
use mupqbaf::qbaf::{RelationKind, SemanticsKind};

/// Options o1 (0.7) and o2 (0.3) at 0 and 1, then `k` arguments absent before and present after;
/// even ones support o2, odd ones attack o1.
fn problem(k: usize, seed: u64) -> ChangeProblem {
    let mut rng = Pcg64::seed_from_u64(seed);
    let n = k + 2;
    let mut base = vec![0.7, 0.3];
    let mut relations = Vec::with_capacity(k);
    for i in 0..k {
        base.push(rng.random_range(0.05..0.45));
        relations.push(if i % 2 == 0 {
            (RelationKind::Support, i + 2, 1)
        } else {
            (RelationKind::Attack, i + 2, 0)
        });
    }
    let side = |present: bool| Side {
        present: (0..n).map(|a| a < 2 || present).collect(),
        base: base.clone(),
        relations: relations.clone(),
    };
    ChangeProblem {
        before: side(false),
        after: side(true),
        topics: vec![0, 1],
    }
}

fn timed(f: impl Fn() -> ChangeExplanation, runs: usize) -> (Duration, ChangeExplanation) {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let e = f();
        times.push(t.elapsed());
        last = Some(e);
    }
    times.sort();
    (times[runs / 2], last.expect("at least one run"))
}

fn found(e: &ChangeExplanation, exact: &ChangeExplanation) -> String {
    let hit =
        |got: &[Vec<usize>], all: &[Vec<usize>]| got.iter().filter(|s| all.contains(s)).count();
    format!(
        "{}/{} sufficient, {}/{} counterfactual",
        hit(&e.sufficient, &exact.sufficient),
        exact.sufficient.len(),
        hit(&e.counterfactual, &exact.counterfactual),
        exact.counterfactual.len()
    )
}

fn main() {
    let sizes: Vec<usize> = std::env::var("MUPQBAF_CHANGE_SIZES")
        .ok()
        .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![14, 18, 22]);
    let qe = semantics_strengths(SemanticsKind::QuadraticEnergy);
    println!(
        "| candidates | search | time (median) | exact | sizes covered | subsets examined | reversals | minimal sets found |"
    );
    println!("|---:|---|---:|:---:|---|---:|---:|---|");
    for k in sizes {
        let p = problem(k, k as u64);
        assert_eq!(p.candidates().len(), k);
        let (t_exact, exact) = timed(
            || explain_change_within(&p, &qe, Duration::from_secs(3600)),
            1,
        );
        assert!(exact.coverage.exact);
        let runs = if t_exact < Duration::from_secs(1) {
            5
        } else {
            3
        };
        let (t_default, default) = timed(|| explain_change(&p, &qe), runs);
        let (t_count, count) = timed(
            || {
                let mut left = 20_000usize;
                explain_change_until(&p, &qe, || {
                    let spent = left == 0;
                    left = left.saturating_sub(1);
                    spent
                })
            },
            runs,
        );
        for (name, t, e) in [
            (
                format!("default ({} s budget)", DEFAULT_BUDGET.as_secs()),
                t_default,
                &default,
            ),
            ("20 000 reversals (count)".to_string(), t_count, &count),
            ("exact (no budget)".to_string(), t_exact, &exact),
        ] {
            let c = &e.coverage;
            let sizes = if c.exact {
                format!("all {k}")
            } else {
                format!(
                    "≤ {} (+{} of size {})",
                    c.max_size,
                    c.next_size_examined,
                    c.max_size + 1
                )
            };
            println!(
                "| {k} | {name} | {:.3} s | {} | {sizes} | {} | {} | {} |",
                t.as_secs_f64(),
                if c.exact { "yes" } else { "no" },
                c.examined,
                c.evaluated,
                found(e, &exact)
            );
        }
    }
}
