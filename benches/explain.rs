//! Relation Attribution Explanations: the paper's scenario 2 (exact, both options), random
//! frameworks with 16, 20 and 24 relations reaching the topic (exact), and 100 relations (sampled).
//! Run with `cargo bench --bench explain`; figures go to BENCHMARKS.md.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use mupqbaf::explain::{ExplainOptions, explain_decision, explain_qbaf};
use mupqbaf::mup::{ArgumentInfo, MupFramework, State};
use mupqbaf::qbaf::{Qbaf, RelationKind, SemanticsKind};
mod common;

/// Scenario 2 with every argument the paper's relation table names active (all but CG1 and CR2).
fn scenario2() -> (MupFramework, State) {
    common::frailty_scenario_2(|id| id != "CG1" && id != "CR2")
}

/// A random acyclic QBAF in which all `relations` reach argument 0: each relation goes from a new
/// argument or an older one into an argument that already reaches 0. Seeded, so runs compare.
fn random_qbaf(relations: usize, seed: u64) -> Qbaf {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut b = Qbaf::builder().argument("a0", 0.5).expect("valid");
    let mut args = 1usize;
    let mut edges: Vec<(usize, usize)> = Vec::new();
    while edges.len() < relations {
        let to = rng.random_range(0..args);
        // New arguments get higher indices and relations always point to lower ones: acyclic.
        let from = if args < 3 || rng.random_bool(0.6) {
            b = b
                .argument(&format!("a{args}"), rng.random_range(0.1..0.9))
                .expect("valid");
            args += 1;
            args - 1
        } else {
            rng.random_range(1..args)
        };
        if from <= to || edges.contains(&(from, to)) {
            continue;
        }
        let kind = if rng.random_bool(0.5) {
            RelationKind::Attack
        } else {
            RelationKind::Support
        };
        b = b
            .relation(kind, &format!("a{from}"), &format!("a{to}"))
            .expect("valid");
        edges.push((from, to));
    }
    b.build()
}

fn bench(c: &mut Criterion) {
    let (f, state) = scenario2();
    let ev = f.evaluate(&state);
    let opts = ExplainOptions::default();
    let mut g = c.benchmark_group("explain");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("scenario2_exact_both_options", |b| {
        b.iter(|| explain_decision(&f, &state, &ev, f.options(), &opts))
    });
    let with_cf = ExplainOptions {
        counterfactuals: true,
        ..ExplainOptions::default()
    };
    g.bench_function("scenario2_exact_with_counterfactuals", |b| {
        b.iter(|| explain_decision(&f, &state, &ev, f.options(), &with_cf))
    });
    for n in [16usize, 20, 24] {
        let q = random_qbaf(n, n as u64);
        let info = vec![ArgumentInfo::default(); q.len()];
        g.bench_with_input(BenchmarkId::new("random_exact", n), &q, |b, q| {
            b.iter(|| explain_qbaf(q, &info, SemanticsKind::QuadraticEnergy, &[0], &opts))
        });
    }
    let q = random_qbaf(100, 100);
    let info = vec![ArgumentInfo::default(); q.len()];
    g.bench_function("random_sampled_100", |b| {
        b.iter(|| explain_qbaf(&q, &info, SemanticsKind::QuadraticEnergy, &[0], &opts))
    });
    g.finish();
    change(c);
}

/// Change explanations (issue 15) on the 21-argument frailty framework: scenario 2 before and
/// after one observation (T3, lost balance, which brings in T1), and the computation of a what-if
/// (the decision's explanation with argument attributions, and the change explanation).
fn change(c: &mut Criterion) {
    use mupqbaf::explain::change::Decided;
    let (f, after) = scenario2();
    let mut before = after.clone();
    let t3 = f.qbaf().index_of("T3").expect("T3");
    before.explicit[t3] = false;
    let (eb, ea) = (f.evaluate(&before), f.evaluate(&after));
    let decided = |state, evaluation| Decided {
        framework: &f,
        state,
        evaluation,
    };
    let mut g = c.benchmark_group("change");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("scenario2_one_observation", |b| {
        b.iter(|| mupqbaf::api::change::explain(decided(&before, &eb), decided(&after, &ea)))
    });
    // A flip on the same framework: Example 1 (CG4, CG5, CR3), then the lost balance (T3 and T1).
    let (_, example1) = common::frailty_scenario_2(|id| ["CG4", "CG5", "CR3"].contains(&id));
    let mut observed = example1.clone();
    observed.explicit[t3] = true;
    let (e1, e2) = (f.evaluate(&example1), f.evaluate(&observed));
    g.bench_function("example1_observation_flip", |b| {
        b.iter(|| mupqbaf::api::change::explain(decided(&example1, &e1), decided(&observed, &e2)))
    });
    // Many candidates: from Example 1 to scenario 2 (16 arguments differ; exact within the
    // search's time budget, every subset once).
    g.bench_function("example1_to_scenario2_bounded", |b| {
        b.iter(|| mupqbaf::api::change::explain(decided(&example1, &e1), decided(&after, &ea)))
    });
    let opts = ExplainOptions::default();
    g.bench_function("what_if_scenario2_one_observation", |b| {
        b.iter(|| {
            let ea = f.evaluate(&after);
            let e = explain_decision(&f, &after, &ea, f.options(), &opts);
            let now = Decided {
                framework: &f,
                state: &after,
                evaluation: &ea,
            };
            let c = mupqbaf::api::change::explain(decided(&before, &eb), now);
            (e, c)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
