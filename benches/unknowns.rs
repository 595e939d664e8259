//! Deciding with unknowns (issue 25): the completions (determined, outcomes, relevant) and the
//! ranking of what to check next for the frailty framework with its task observations unknown and
//! for a generated framework with 20 unknowns; the robustness margin for Example 1 and a generated
//! 200-argument framework. `cargo bench --bench unknowns`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};

use mupqbaf::analysis::unknown;
use mupqbaf::explain::robustness;
use mupqbaf::mup::{ArgumentInfo, MupFramework, Profile, Sign, State, TiePolicy};
use mupqbaf::qbaf::{Qbaf, RelationKind, SemanticsKind};
mod common;

/// Example 1's state (CG4, CG5, CR3 active) under scenario 2's preferences (the README's).
fn example_1() -> (MupFramework, State) {
    common::frailty_scenario_2(|id| ["CG4", "CG5", "CR3"].contains(&id))
}

fn indices(f: &MupFramework, ids: &[&str]) -> Vec<usize> {
    ids.iter()
        .map(|a| f.qbaf().index_of(a).expect("known id"))
        .collect()
}

/// Two options in conflict; `n` further arguments, each with one or two relations to earlier ones,
/// base scores drawn from a fixed seed.
fn generated(n: usize, seed: u64) -> (MupFramework, State) {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let total = n + 2;
    let id = |i: usize| format!("a{i}");
    let mut b = Qbaf::builder();
    for i in 0..total {
        let w = if i < 2 {
            0.5
        } else {
            rng.random_range(0.1..0.9)
        };
        b = b.argument(&id(i), w).expect("argument");
    }
    for v in 2..total {
        // Most arguments speak to an option or to one of the last few arguments before them, so
        // the graph is deep and wide like a ward's.
        let t = if rng.random_bool(0.3) {
            rng.random_range(0..2)
        } else {
            rng.random_range(v.saturating_sub(8)..v)
        };
        let kind = |r: &mut rand_pcg::Pcg64| {
            if r.random_bool(0.5) {
                RelationKind::Attack
            } else {
                RelationKind::Support
            }
        };
        b = b
            .relation(kind(&mut rng), &id(v), &id(t))
            .expect("relation");
        let t2 = rng.random_range(0..v);
        if t2 != t && rng.random_bool(0.3) {
            b = b
                .relation(kind(&mut rng), &id(v), &id(t2))
                .expect("relation");
        }
    }
    let users = vec!["u1".to_string(), "u2".to_string()];
    let f = MupFramework::new(
        b.build(),
        vec![0, 1],
        vec![ArgumentInfo::default(); total],
        users.clone(),
    )
    .expect("valid framework");
    let mut profile = Profile::new(users, 2);
    profile.set(0, 0, Sign::Plus);
    profile.set(0, 1, Sign::Minus);
    profile.set(1, 0, Sign::Minus);
    profile.set(1, 1, Sign::Plus);
    let state = State {
        explicit: (0..total).map(|i| i >= 2).collect(),
        base: f.qbaf().base_scores().to_vec(),
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    };
    (f, state)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("unknowns");
    g.sample_size(30).warm_up_time(Duration::from_secs(1));

    let (f, s) = example_1();
    for (name, ids) in [
        ("frailty_T2-T5", &["T2", "T3", "T4", "T5"][..]),
        (
            "frailty_all_8_task_observations",
            &["T2", "T3", "T4", "T5", "T6", "T7", "T8", "T2b"][..],
        ),
    ] {
        let u = indices(&f, ids);
        let c0 = unknown::completions(&f, &s, &u, None, 20).expect("analysable");
        eprintln!(
            "{name}: enumerated {}, determined {}, outcomes {}, relevant {}",
            c0.enumerated.len(),
            c0.determined,
            c0.outcomes.len(),
            c0.relevant.len()
        );
        g.bench_function(format!("{name}/completions"), |b| {
            b.iter(|| unknown::completions(&f, &s, black_box(&u), None, 20).expect("analysable"))
        });
        g.bench_function(format!("{name}/next"), |b| {
            b.iter(|| unknown::next(&f, black_box(&c0)))
        });
    }

    // 40 arguments with the first 20 non-options unknown (the rest active).
    let (f20, mut s20) = generated(40, 7);
    let u20: Vec<usize> = (2..22).collect();
    for &a in &u20 {
        s20.explicit[a] = false;
    }
    let c20 = unknown::completions(&f20, &s20, &u20, None, 20).expect("analysable");
    eprintln!(
        "generated_20: enumerated {}, determined {}, outcomes {}, relevant {}",
        c20.enumerated.len(),
        c20.determined,
        c20.outcomes.len(),
        c20.relevant.len()
    );
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("generated_20_unknowns/completions", |b| {
        b.iter(|| unknown::completions(&f20, &s20, black_box(&u20), None, 20).expect("analysable"))
    });
    g.bench_function("generated_20_unknowns/next", |b| {
        b.iter(|| unknown::next(&f20, black_box(&c20)))
    });
    g.finish();

    let mut g = c.benchmark_group("margin");
    g.sample_size(30).warm_up_time(Duration::from_secs(1));
    let e = f.evaluate(&s);
    let m = robustness::margin(&f, &s, &e, None);
    eprintln!("frailty example 1: lower {} upper {:?}", m.lower, m.upper);
    g.bench_function("frailty_example_1", |b| {
        b.iter(|| robustness::margin(&f, &s, black_box(&e), None))
    });
    let (f200, s200) = generated(198, 11);
    let e200 = f200.evaluate(&s200);
    let m = robustness::margin(&f200, &s200, &e200, None);
    eprintln!(
        "generated_200: selected {:?}, lower {} upper {:?}",
        e200.decision.selected, m.lower, m.upper
    );
    g.sample_size(10);
    g.bench_function("generated_200_arguments", |b| {
        b.iter(|| robustness::margin(&f200, &s200, black_box(&e200), None))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
