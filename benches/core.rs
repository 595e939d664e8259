//! Core benchmarks (issue 2): the frailty framework with every argument active, and random acyclic
//! QBAFs of 10³, 10⁵ and 10⁶ arguments (≈ 2.5 relations per argument) to show linear growth of the
//! acyclic pass. Building the layout (`Topology`) is measured separately from the pass over it.
//!
//! `cargo bench --bench core`; figures go to BENCHMARKS.md ("## Core").

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mupqbaf::mup::{Decision, mupcr};
use mupqbaf::qbaf::semantics::{DfQuad, EulerBased, QuadraticEnergy, Semantics};
use mupqbaf::qbaf::{RelationKind, SemanticsKind, SolverOptions, Topology};
mod common;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

fn frailty(c: &mut Criterion) {
    // Every argument active.
    let (f, state) = common::frailty_scenario_2(|_| true);
    let q = f.qbaf();
    let t = f.topology();
    let active = mupqbaf::mup::activation::closure(&f, &state.explicit, &[]);
    let base_pos = t.to_positions(&state.base);
    let active_pos = t.to_positions(&active);
    let mut sigma = vec![0.0; t.len()];

    let mut g = c.benchmark_group("frailty");
    g.throughput(Throughput::Elements(q.relations().len() as u64));
    g.bench_function("pass_quadratic_energy", |b| {
        b.iter(|| {
            t.pass::<QuadraticEnergy>(black_box(&base_pos), Some(&active_pos), &mut sigma);
            black_box(sigma[t.position(0)])
        })
    });
    g.bench_function("solve_quadratic_energy", |b| {
        b.iter(|| {
            t.solve(
                SemanticsKind::QuadraticEnergy,
                black_box(&state.base),
                Some(&active),
                &SolverOptions::default(),
            )
        })
    });
    g.bench_function("mup_evaluate", |b| b.iter(|| f.evaluate(black_box(&state))));
    // The parts of an evaluation besides the pass, to see where the time goes.
    g.bench_function("part_resolve_active", |b| {
        b.iter(|| mupqbaf::mup::activation::closure(&f, black_box(&state.explicit), &[]))
    });
    let option_strengths: Vec<f64> = {
        let s = f.strengths(state.semantics, &state.base, &active);
        f.options().iter().map(|&o| s[o]).collect()
    };
    let ids = f.option_ids();
    g.bench_function("part_mupcr", |b| {
        b.iter(|| {
            mupcr(
                black_box(&option_strengths),
                &state.profile,
                &state.tie_policy,
                &ids,
            )
        })
    });
    g.bench_function("part_consistency_warnings", |b| {
        b.iter(|| f.consistency_warnings(black_box(&active), &state.profile))
    });
    let sel = mupcr(&option_strengths, &state.profile, &state.tie_policy, &ids);
    g.bench_function("part_decision", |b| {
        b.iter(|| {
            Decision::new(
                black_box(&sel),
                &ids,
                &option_strengths,
                &state.tie_policy,
                Vec::new(),
            )
        })
    });
    g.finish();
}

/// A random DAG: argument v takes 2 or 3 distinct parents among 0..v (2.5 on average), each an attack
/// or a support with equal probability; base scores uniform in [0, 1].
///
/// With `window`, parents are drawn among the `window` arguments just before v instead (a graph whose
/// strengths stay cache-resident however large it is), separating algorithmic growth from memory
/// latency.
fn random_dag(
    n: usize,
    window: Option<usize>,
    seed: u64,
) -> (Vec<f64>, Vec<(RelationKind, usize, usize)>) {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let base: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let mut edges = Vec::with_capacity(n * 5 / 2);
    let mut picked = Vec::with_capacity(3);
    for v in 1..n {
        let m = if rng.random::<bool>() { 2 } else { 3 };
        picked.clear();
        while picked.len() < m.min(v) {
            let lo = window.map_or(0, |w| v.saturating_sub(w));
            let u = rng.random_range(lo..v);
            if !picked.contains(&u) {
                picked.push(u);
            }
        }
        for &u in &picked {
            let kind = if rng.random::<bool>() {
                RelationKind::Attack
            } else {
                RelationKind::Support
            };
            edges.push((kind, u, v));
        }
    }
    (base, edges)
}

fn pass_of<S: Semantics>(t: &Topology, base_pos: &[f64], sigma: &mut [f64]) -> f64 {
    t.pass::<S>(black_box(base_pos), None, sigma);
    sigma[sigma.len() - 1]
}

fn random_graphs(c: &mut Criterion) {
    let mut pass = c.benchmark_group("acyclic_pass");
    pass.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut build = Vec::new();
    for n in [1_000usize, 100_000, 1_000_000] {
        let (base, edges) = random_dag(n, None, 7);
        let t = Topology::from_edges(n, edges.iter().copied());
        let base_pos = t.to_positions(&base);
        let mut sigma = vec![0.0; n];
        pass.throughput(Throughput::Elements(edges.len() as u64));
        pass.bench_with_input(BenchmarkId::new("quadratic_energy", n), &n, |b, _| {
            b.iter(|| pass_of::<QuadraticEnergy>(&t, &base_pos, &mut sigma))
        });
        pass.bench_with_input(BenchmarkId::new("df_quad", n), &n, |b, _| {
            b.iter(|| pass_of::<DfQuad>(&t, &base_pos, &mut sigma))
        });
        pass.bench_with_input(BenchmarkId::new("euler_based", n), &n, |b, _| {
            b.iter(|| pass_of::<EulerBased>(&t, &base_pos, &mut sigma))
        });
        // The whole solve: reorder into positions, pass, reorder back (allocates the vectors).
        pass.bench_with_input(BenchmarkId::new("solve_quadratic_energy", n), &n, |b, _| {
            b.iter(|| {
                t.solve(
                    SemanticsKind::QuadraticEnergy,
                    black_box(&base),
                    None,
                    &SolverOptions::default(),
                )
            })
        });
        let (local_base, local_edges) = random_dag(n, Some(64), 7);
        let lt = Topology::from_edges(n, local_edges.iter().copied());
        let local_pos = lt.to_positions(&local_base);
        pass.throughput(Throughput::Elements(local_edges.len() as u64));
        pass.bench_with_input(BenchmarkId::new("quadratic_energy_local", n), &n, |b, _| {
            b.iter(|| pass_of::<QuadraticEnergy>(&lt, &local_pos, &mut sigma))
        });
        build.push((n, edges));
    }
    pass.finish();

    let mut layout = c.benchmark_group("topology_build");
    layout
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for (n, edges) in &build {
        layout.throughput(Throughput::Elements(edges.len() as u64));
        layout.bench_with_input(BenchmarkId::from_parameter(n), n, |b, &n| {
            b.iter(|| Topology::from_edges(n, black_box(edges).iter().copied()))
        });
    }
    layout.finish();
}

/// A `/v1/evaluate` body of `n` arguments (each attacks or supports one earlier argument), as
/// `mupqbaf evaluate` reads it.
fn evaluate_body(n: usize) -> Vec<u8> {
    let mut rng = Pcg64Mcg::seed_from_u64(n as u64);
    let mut s = String::with_capacity(90 * n);
    s.push_str(r#"{"arguments":["#);
    for i in 0..n {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&format!(
            r#"{{"id":"a{i}","base_score":{:.3}}}"#,
            rng.random_range(0.05..0.95)
        ));
    }
    s.push_str(r#"],"relations":["#);
    for i in 1..n {
        if i > 1 {
            s.push(',');
        }
        let kind = if rng.random_bool(0.5) {
            "attack"
        } else {
            "support"
        };
        let j = rng.random_range(0..i);
        s.push_str(&format!(r#"{{"type":"{kind}","from":"a{i}","to":"a{j}"}}"#));
    }
    s.push_str("]}");
    s.into_bytes()
}

/// `mupqbaf evaluate` at 10^5 and 10^6 arguments (issue 21), in parts, as the command runs them:
/// the one-pass read of the body into the validated request (`parse`, the command's floor; `json`
/// is serde_json's own floor, the body read and dropped; `parse_dto` the wire-type read HTTP
/// uses, for comparison), the evaluation of the validated request, and the whole (read,
/// evaluate, print through a buffer).
fn evaluate_large(c: &mut Criterion) {
    use mupqbaf::api::evaluate::{EvaluateRequest, evaluate_owned, evaluate_parsed};
    use mupqbaf::api::evaluate_body::parse_fast;
    use mupqbaf::api::strict::parse_body;
    let read = |body: &[u8]| {
        let (framework, rest) = parse_fast(body).expect("read in one pass");
        rest.finish(framework).expect("valid")
    };
    let mut g = c.benchmark_group("evaluate_body");
    g.sample_size(10);
    for n in [100_000usize, 1_000_000] {
        let body = evaluate_body(n);
        g.throughput(Throughput::Bytes(body.len() as u64));
        g.bench_with_input(BenchmarkId::new("parse", n), &body, |b, body| {
            b.iter(|| read(black_box(body)).qbaf.len())
        });
        // The JSON alone, read and dropped: serde_json's floor on this body.
        g.bench_with_input(BenchmarkId::new("json", n), &body, |b, body| {
            b.iter(|| serde_json::from_slice::<serde::de::IgnoredAny>(black_box(body)).is_ok())
        });
        g.bench_with_input(BenchmarkId::new("parse_dto", n), &body, |b, body| {
            b.iter(|| {
                parse_body::<EvaluateRequest>(black_box(body))
                    .and_then(|r| r.parse())
                    .map(|p| p.qbaf.len())
            })
        });
        let parsed = read(&body);
        g.bench_with_input(BenchmarkId::new("evaluate", n), &parsed, |b, parsed| {
            b.iter(|| evaluate_parsed(black_box(parsed)).map(|r| r.strengths.len()))
        });
        g.bench_with_input(BenchmarkId::new("whole", n), &body, |b, body| {
            b.iter(|| {
                let response = evaluate_owned(read(black_box(body))).expect("evaluates");
                let mut out = std::io::BufWriter::new(std::io::sink());
                serde_json::to_writer_pretty(&mut out, &response).map(|()| response.strengths.len())
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = large;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    targets = evaluate_large
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = frailty, random_graphs
}
criterion_main!(benches, large);
