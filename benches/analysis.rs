//! Combination analysis speed (issue 5 §4): the paper's scenario 2 (2^18 patterns) through the
//! service (factored enumeration), the incremental Gray-code enumeration on all cores and on one,
//! and the straightforward per-pattern evaluation; 2^24 patterns; a 21-point sweep.
//! `cargo bench --bench analysis`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

use mupqbaf::analysis::{self, Enumeration, Method};
use mupqbaf::api::analysis::{
    AnalysisLimits, CombinationsRequest, SweepRequest, combinations, sweep,
};
use mupqbaf::mup::{ArgumentInfo, MupFramework, State};
use mupqbaf::qbaf::{ArgumentId, BaseScore, RelationKind};
mod common;

/// The frailty template with scenario 2's preferences, nothing explicitly active.
fn scenario_2() -> (MupFramework, State) {
    common::frailty_scenario_2(|_| false)
}

/// Scenario 2's 18 free arguments: every free argument except CG1 and CR2.
fn scenario_2_vary(f: &MupFramework) -> Vec<String> {
    let (free, _) = analysis::split_free(f, &[], None);
    let vary: Vec<String> = free
        .into_iter()
        .map(|a| f.qbaf().id(a).to_string())
        .filter(|a| a != "CG1" && a != "CR2")
        .collect();
    assert_eq!(vary.len(), 18);
    vary
}

/// Scenario 2 plus four more caregiver arguments on the options: 24 free arguments.
fn twenty_four() -> (MupFramework, State) {
    let (f, mut s) = scenario_2();
    let extra: Vec<_> = (1..=4)
        .map(|i| {
            (
                ArgumentId::parse(&format!("X{i}")).expect("id"),
                BaseScore::new(0.3 + 0.1 * i as f64).expect("score"),
                ArgumentInfo::default(),
            )
        })
        .collect();
    let relations = vec![
        (RelationKind::Support, "X1".into(), "r".into()),
        (RelationKind::Attack, "X2".into(), "not_r".into()),
        (RelationKind::Support, "X3".into(), "CR3".into()),
        (RelationKind::Attack, "X4".into(), "T1".into()),
    ];
    let g = f.extend(extra, relations).expect("valid extension");
    s.explicit.resize(g.qbaf().len(), false);
    s.base = g.qbaf().base_scores().to_vec();
    (g, s)
}

fn bench(c: &mut Criterion) {
    let (f, s) = scenario_2();
    let vary = scenario_2_vary(&f);
    let req = CombinationsRequest {
        vary: Some(vary.clone()),
        remove: None,
        condition_on: Some(vec!["T1".into()]),
    };
    let limits = AnalysisLimits::default();
    let e = Enumeration {
        free: vary
            .iter()
            .map(|a| f.qbaf().index_of(a).expect("known"))
            .collect(),
        removed: vec![false; f.qbaf().len()],
        conditions: vec![f.qbaf().index_of("T1").expect("known")],
    };

    let mut g = c.benchmark_group("scenario_2_2^18");
    g.sample_size(30).warm_up_time(Duration::from_secs(1));
    g.bench_function("service_factored", |b| {
        b.iter(|| combinations(&f, &s, black_box(&req), &limits).expect("valid"))
    });
    g.bench_function("gray_code_all_cores", |b| {
        b.iter(|| analysis::enumerate_with(&f, &s, black_box(&e), Method::GrayCode, &()))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    g.bench_function("gray_code_one_core", |b| {
        b.iter(|| {
            one.install(|| analysis::enumerate_with(&f, &s, black_box(&e), Method::GrayCode, &()))
        })
    });
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("per_pattern_one_core", |b| {
        b.iter(|| analysis::per_pattern(&f, &s, black_box(&e)))
    });
    g.finish();

    let (f24, s24) = twenty_four();
    let mut g = c.benchmark_group("synthetic_2^24");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let req24 = CombinationsRequest {
        condition_on: Some(vec!["T1".into()]),
        remove: Some(vec![]),
        vary: None,
    };
    let r = combinations(&f24, &s24, &req24, &limits).expect("valid");
    assert_eq!(r.patterns, 1 << 24);
    g.bench_function("service_factored", |b| {
        b.iter(|| combinations(&f24, &s24, black_box(&req24), &limits).expect("valid"))
    });
    let e24 = Enumeration {
        free: analysis::split_free(&f24, &[], None).0,
        removed: vec![false; f24.qbaf().len()],
        conditions: vec![f24.qbaf().index_of("T1").expect("known")],
    };
    g.bench_function("gray_code_all_cores", |b| {
        b.iter(|| analysis::enumerate_with(&f24, &s24, black_box(&e24), Method::GrayCode, &()))
    });
    g.finish();

    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    let sweep_req = SweepRequest {
        argument: "T1".into(),
        from: 0.0,
        to: 1.0,
        step: 0.05,
        vary: req.vary.clone(),
        remove: None,
        condition_on: req.condition_on.clone(),
    };
    g.bench_function("scenario_2_T1_21_points", |b| {
        b.iter(|| sweep(&f, &s, black_box(&sweep_req), &limits).expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
