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
    at_size(c);
}

/// A random acyclic MUP-QBAF of `n` arguments: options 0 and 1 (a caregiver prefers option 0),
/// every other argument attacks or supports `per` distinct earlier ones (so it reaches an option),
/// all active, base scores in [0.05, 0.95]. Seeded, so runs compare.
fn random_mup(n: usize, per: usize, seed: u64) -> (MupFramework, State) {
    use mupqbaf::mup::{Profile, Sign, TiePolicy};
    let mut rng = Pcg64::seed_from_u64(seed);
    let ids: Vec<String> = (0..n).map(|i| format!("a{i}")).collect();
    let mut b = Qbaf::builder();
    for id in &ids {
        b = b.argument(id, rng.random_range(0.05..0.95)).expect("valid");
    }
    let mut seen = std::collections::HashSet::new();
    for i in 2..n {
        let mut added = 0;
        while added < per.min(i) {
            let j = rng.random_range(0..i);
            if !seen.insert((i, j)) {
                continue;
            }
            let kind = if rng.random_bool(0.5) {
                RelationKind::Attack
            } else {
                RelationKind::Support
            };
            b = b.relation(kind, &ids[i], &ids[j]).expect("a new pair");
            added += 1;
        }
    }
    let f = MupFramework::new(
        b.build(),
        vec![0, 1],
        vec![ArgumentInfo::default(); n],
        vec!["caregiver".into()],
    )
    .expect("every argument reaches an option");
    let mut profile = Profile::new(vec!["caregiver".into()], 2);
    profile.set(0, 0, Sign::Plus);
    let state = State {
        explicit: vec![true; n],
        base: f.qbaf().base_scores().to_vec(),
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::default(),
    };
    (f, state)
}

/// Explanations at size (issue 21): a decision's whole explanation (sampled RAE of both options
/// and the argument attributions) on random MUP-QBAFs of 100, 1,000 and 10,000 arguments with 5
/// relations each; the permutations drawn and the largest standard errors are printed when a case
/// is first run (not in its setup, so a filter that leaves the case out does not pay for it).
/// Flat sampling at 10 samples. One explanation of 10,000 arguments takes about a minute (a
/// single permutation of 50,000 relations can move most of the graph at every step), too long
/// for criterion's ten samples: `MUPQBAF_EXPLAIN_10000=1` times it once instead.
fn at_size(c: &mut Criterion) {
    let mut g = c.benchmark_group("explain_at_size");
    g.sample_size(10)
        .sampling_mode(criterion::SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(5));
    let opts = ExplainOptions::default();
    if std::env::var_os("MUPQBAF_EXPLAIN_10000").is_some() {
        let (f, state) = random_mup(10_000, 5, 10_000);
        let e = f.evaluate(&state);
        print_precision(&f, &state, &e, &opts);
    }
    for n in [100usize, 1_000] {
        let (f, state) = random_mup(n, 5, n as u64);
        let e = f.evaluate(&state);
        let mut printed = false;
        g.bench_with_input(BenchmarkId::new("decision_sampled", n), &n, |b, _| {
            if !printed {
                printed = true;
                print_precision(&f, &state, &e, &opts);
            }
            b.iter(|| explain_decision(&f, &state, &e, f.options(), &opts))
        });
    }
    g.finish();
}

/// The permutations and the largest standard errors of one explanation at size, and its time.
fn print_precision(
    f: &MupFramework,
    state: &State,
    e: &mupqbaf::mup::Evaluation,
    opts: &ExplainOptions,
) {
    let start = std::time::Instant::now();
    let ex = explain_decision(f, state, e, f.options(), opts);
    let took = start.elapsed();
    let worst_rae = ex
        .relations
        .iter()
        .filter_map(|r| r.std_error.as_ref())
        .flat_map(|m| m.values().copied())
        .fold(0.0, f64::max);
    let args = ex
        .arguments
        .as_ref()
        .expect("a decision has argument attributions");
    let worst_args = args
        .items
        .iter()
        .filter_map(|i| i.std_error.as_ref())
        .flatten()
        .copied()
        .fold(0.0, f64::max);
    eprintln!(
        "{} arguments, {} relations: RAE {:?} {} permutations, largest standard error {worst_rae:.2e}; \
         arguments {:?} {} permutations, largest standard error {worst_args:.2e}; one run {took:?}",
        f.qbaf().len(),
        f.qbaf().relations().len(),
        ex.method,
        ex.samples,
        args.method,
        args.samples,
    );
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
