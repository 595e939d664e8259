//! Relation Attribution Explanations (SPEC §6): exact values against a deliberately naive 2^n
//! reference, the Shapley axioms, sampling against exact values, the paper's scenario 2, and
//! counterfactuals checked by re-evaluating at `to`.

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::explain::{
    Counterfactual, ExplainOptions, Explanation, Method, explain_decision, explain_qbaf,
};
use mupqbaf::mup::{
    ArgumentInfo, DecisionStatus, Evaluation, MupFramework, Profile, Sign, State, TiePolicy,
};
use mupqbaf::qbaf::{Qbaf, RelationKind, SemanticsKind};
use proptest::prelude::*;

/// The Shapley value straight from its definition: every coalition of *all* relations (null players
/// included) solved from scratch with the general solver.
fn naive(q: &Qbaf, kind: SemanticsKind, topic: usize) -> Vec<f64> {
    let n = q.relations().len();
    let v: Vec<f64> = (0..1u32 << n)
        .map(|m| q.with_relations(|i| m >> i & 1 == 1).solve(kind).strengths[topic])
        .collect();
    let fact = |k: usize| (1..=k).map(|x| x as f64).product::<f64>();
    (0..n)
        .map(|i| {
            (0..1u32 << n)
                .filter(|m| m >> i & 1 == 0)
                .map(|m| {
                    let s = m.count_ones() as usize;
                    fact(s) * fact(n - s - 1) / fact(n) * (v[(m | 1 << i) as usize] - v[m as usize])
                })
                .sum()
        })
        .collect()
}

/// (from, to, is an attack) by argument index.
type Rels = Vec<(usize, usize, bool)>;

fn build(base: &[f64], rels: &[(usize, usize, bool)]) -> Qbaf {
    let mut b = Qbaf::builder();
    for (i, &s) in base.iter().enumerate() {
        b = b.argument(&format!("a{i}"), s).unwrap();
    }
    for &(f, t, att) in rels {
        let kind = if att {
            RelationKind::Attack
        } else {
            RelationKind::Support
        };
        b = b
            .relation(kind, &format!("a{f}"), &format!("a{t}"))
            .unwrap();
    }
    b.build()
}

fn contributions(e: &Explanation, topic: &str) -> Vec<f64> {
    e.relations.iter().map(|r| r.contributions[topic]).collect()
}

fn explain(q: &Qbaf, kind: SemanticsKind, topic: usize, opts: &ExplainOptions) -> Explanation {
    let info = vec![ArgumentInfo::default(); q.len()];
    explain_qbaf(q, &info, kind, &[topic], opts)
}

/// Random acyclic QBAFs: relations point from lower to higher indices, at most 9 of them.
fn acyclic() -> impl Strategy<Value = (Vec<f64>, Rels, usize, usize)> {
    (2usize..=7).prop_flat_map(|n| {
        (
            prop::collection::vec(0.0..=1.0f64, n),
            prop::collection::vec((0..n, 0..n, any::<bool>()), 0..=12),
            0..n,
            0..SemanticsKind::ALL.len(),
        )
            .prop_map(|(base, raw, topic, k)| {
                let mut rels: Rels = Vec::new();
                for (a, b, att) in raw {
                    let (f, t) = (a.min(b), a.max(b));
                    if f != t && !rels.iter().any(|r| (r.0, r.1) == (f, t)) && rels.len() < 9 {
                        rels.push((f, t, att));
                    }
                }
                (base, rels, topic, k)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Exact RAE equals the definition to 1e-12 (both are sums of a few hundred terms of size ≤ 1
    /// in double precision, so 1e-12 leaves room only for rounding), and satisfies efficiency and
    /// the null-player axiom.
    #[test]
    fn exact_matches_naive_reference((base, rels, topic, k) in acyclic()) {
        let kind = SemanticsKind::ALL[k];
        let q = build(&base, &rels);
        let e = explain(&q, kind, topic, &ExplainOptions::default());
        prop_assert_eq!(e.method, Method::Exact);
        let id = format!("a{topic}");
        let got = contributions(&e, &id);
        let want = naive(&q, kind, topic);
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            prop_assert!((g - w).abs() <= 1e-12, "relation {i}: {g} vs {w} ({kind})");
        }
        let sigma = q.solve(kind).strengths[topic];
        let total: f64 = got.iter().sum();
        prop_assert!((total - (sigma - base[topic])).abs() <= 1e-12, "efficiency: {total} vs {}", sigma - base[topic]);
        // Relations whose target does not reach the topic: exactly 0.0.
        let reach = mupqbaf::explain::reaching(q.len(), q.relations(), topic);
        for (i, g) in got.iter().enumerate() {
            if !reach.contains(&i) {
                prop_assert_eq!(*g, 0.0);
            }
        }
    }
}

#[test]
fn cyclic_qbafs_match_the_naive_reference() {
    // RK4 stops at max |dσ/dt| < 1e-10 on different subgraphs in the two computations, so values
    // agree to the cyclic solver's accuracy (SPEC §2: 1e-6), not to rounding.
    let cases: Vec<(Vec<f64>, Rels)> = vec![
        (vec![0.5, 0.5], vec![(0, 1, true), (1, 0, true)]),
        (
            vec![0.9, 0.4, 0.6],
            vec![(0, 1, true), (1, 2, false), (2, 0, true), (0, 0, true)],
        ),
        (
            vec![0.3, 0.8, 0.5],
            vec![(0, 1, false), (1, 0, false), (1, 2, true)],
        ),
    ];
    for (base, rels) in cases {
        let q = build(&base, &rels);
        for kind in [SemanticsKind::QuadraticEnergy, SemanticsKind::DfQuad] {
            for topic in 0..q.len() {
                let got = contributions(
                    &explain(&q, kind, topic, &ExplainOptions::default()),
                    &format!("a{topic}"),
                );
                let want = naive(&q, kind, topic);
                for (g, w) in got.iter().zip(&want) {
                    assert!(
                        (g - w).abs() < 1e-6,
                        "{rels:?} {kind} topic {topic}: {g} vs {w}"
                    );
                }
            }
        }
    }
}

#[test]
fn many_direct_relations_use_outer_bits_and_threads() {
    // 12 direct relations (more than the inner loop takes) and 2 deeper ones: 2^14 coalitions,
    // enough for the parallel path.
    let mut base = vec![0.5];
    let mut rels = Vec::new();
    for i in 1..=12 {
        base.push(0.05 + 0.07 * i as f64);
        rels.push((i, 0, i % 3 == 0));
    }
    base.push(0.7);
    rels.push((13, 4, true));
    rels.push((13, 9, false));
    let q = build(&base, &rels);
    for kind in [SemanticsKind::QuadraticEnergy, SemanticsKind::EulerBased] {
        let got = contributions(&explain(&q, kind, 0, &ExplainOptions::default()), "a0");
        let want = naive(&q, kind, 0);
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!((g - w).abs() <= 1e-12, "{kind} relation {i}: {g} vs {w}");
        }
    }
}

#[test]
fn symmetric_relations_get_equal_values() {
    // a and b (both 0.6) support t; c (0.3) attacks t; d (0.5) attacks both a and b.
    let q = build(
        &[0.5, 0.6, 0.6, 0.3, 0.5],
        &[
            (1, 0, false),
            (2, 0, false),
            (3, 0, true),
            (4, 1, true),
            (4, 2, true),
        ],
    );
    for kind in SemanticsKind::ALL {
        let c = contributions(&explain(&q, kind, 0, &ExplainOptions::default()), "a0");
        // Interchangeable roles: a→t with b→t, d→a with d→b. The sums run in different orders,
        // hence the rounding-level tolerance.
        assert!((c[0] - c[1]).abs() < 1e-14, "{kind}: {c:?}");
        assert!((c[3] - c[4]).abs() < 1e-14, "{kind}: {c:?}");
    }
}

/// 10 arguments over two layers: 14 relations reach a0, 5 reach a1.
fn two_layers() -> Qbaf {
    let mut base = vec![0.5, 0.4];
    let mut rels = Vec::new();
    for i in 0..8 {
        base.push(0.2 + 0.09 * i as f64);
        rels.push((2 + i, 0, i % 2 == 0));
    }
    for i in 0..3 {
        rels.push((2 + 2 * i, 1, i == 1));
    }
    rels.push((1, 0, false));
    rels.push((3, 2, true));
    rels.push((5, 4, false));
    build(&base, &rels)
}

#[test]
fn sampled_estimates_are_within_four_standard_errors_of_exact() {
    // 14 reaching relations over two layers; sampling forced by exact_limit 0.
    let q = two_layers();
    let kind = SemanticsKind::QuadraticEnergy;
    let exact = contributions(&explain(&q, kind, 0, &ExplainOptions::default()), "a0");
    let opts = ExplainOptions {
        exact_limit: 0,
        ..ExplainOptions::default()
    };
    let e = explain(&q, kind, 0, &opts);
    assert_eq!(e.method, Method::Sampled);
    assert_eq!(e.seed, Some(opts.seed));
    assert!(e.samples >= 128);
    let est = contributions(&e, "a0");
    let se: Vec<f64> = e
        .relations
        .iter()
        .map(|r| r.std_error.as_ref().unwrap()["a0"])
        .collect();
    assert!(se.iter().all(|&s| s <= 0.005), "{se:?}");
    for i in 0..est.len() {
        assert!(
            (est[i] - exact[i]).abs() <= 4.0 * se[i] + 1e-12,
            "relation {i}: {} vs {} (se {})",
            est[i],
            exact[i],
            se[i]
        );
    }
    // Every permutation's marginals telescope to σ − τ, so sampled values are efficient too.
    let sigma = q.solve(kind).strengths[0];
    assert!((est.iter().sum::<f64>() - (sigma - 0.5)).abs() < 1e-9);
    // The same seed reproduces the estimate; a fixed sample count is honoured.
    assert_eq!(explain(&q, kind, 0, &opts), e);
    let fixed = ExplainOptions {
        samples: Some(1000),
        ..opts.clone()
    };
    assert_eq!(explain(&q, kind, 0, &fixed).samples, 1000);
}

#[test]
fn sampling_reaches_the_grand_coalition() {
    // DF-QuAD: t (0.5) is attacked by a (1.0) and supported by b (1.0). With both, E = 0 and σ(t) =
    // 0.5; alone each moves t fully. The marginal of a relation depends on whether it comes last,
    // which a sampler that never draws the largest coalitions would miss.
    let q = build(&[0.5, 1.0, 1.0], &[(1, 0, true), (2, 0, false)]);
    let kind = SemanticsKind::DfQuad;
    let exact = contributions(&explain(&q, kind, 0, &ExplainOptions::default()), "a0");
    // v({a}) = 0, v({b}) = 1, v(both) = 0.5: φ_a = ½(0 − 0.5) + ½(0.5 − 1) = −0.5, φ_b = +0.5.
    assert!((exact[0] + 0.5).abs() < 1e-15 && (exact[1] - 0.5).abs() < 1e-15);
    let opts = ExplainOptions {
        exact_limit: 0,
        ..ExplainOptions::default()
    };
    let est = contributions(&explain(&q, kind, 0, &opts), "a0");
    // With two players every antithetic pair is both orders: the estimate is exact.
    assert!((est[0] + 0.5).abs() < 1e-15 && (est[1] - 0.5).abs() < 1e-15);
}

/// The built-in frailty framework.
fn frailty() -> MupFramework {
    builtin_frameworks()
        .into_iter()
        .find(|s| s.id == "frailty-repeat")
        .unwrap()
        .compile()
        .unwrap()
}

/// Paper scenario 2: every argument the relation table names active (all but CG1 and CR2), base
/// 0.5, the caregiver for repeating and the care recipient against.
fn scenario2(f: &MupFramework) -> State {
    let q = f.qbaf();
    let mut explicit = vec![true; q.len()];
    for id in ["CG1", "CR2"] {
        explicit[q.index_of(id).unwrap()] = false;
    }
    let mut profile = Profile::new(f.users().to_vec(), 2);
    let cg = f.users().iter().position(|u| u == "caregiver").unwrap();
    let cr = f
        .users()
        .iter()
        .position(|u| u == "care_recipient")
        .unwrap();
    profile.set(cg, 0, Sign::Plus);
    profile.set(cg, 1, Sign::Minus);
    profile.set(cr, 0, Sign::Minus);
    profile.set(cr, 1, Sign::Plus);
    State {
        explicit,
        base: vec![0.5; q.len()],
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    }
}

/// +1 / −1 when every path from `b` to `o` has an even / odd number of attacks; 0 without a path.
fn path_sign(f: &MupFramework, b: usize, o: usize) -> i32 {
    if b == o {
        return 1;
    }
    let signs: Vec<i32> = f
        .qbaf()
        .relations()
        .iter()
        .filter(|r| r.from == b)
        .map(|r| {
            let s = path_sign(f, r.to, o);
            if r.kind == RelationKind::Attack {
                -s
            } else {
                s
            }
        })
        .filter(|&s| s != 0)
        .collect();
    assert!(
        signs.windows(2).all(|w| w[0] == w[1]),
        "mixed parity from {b}"
    );
    signs.first().copied().unwrap_or(0)
}

#[test]
fn scenario_2_is_exact_efficient_and_signed_as_the_paper() {
    let f = frailty();
    let state = scenario2(&f);
    let ev = f.evaluate(&state);
    let e = explain_decision(&f, &state, &ev, f.options(), &ExplainOptions::default());
    assert_eq!(e.method, Method::Exact);
    assert_eq!(e.samples, 0);
    assert_eq!(e.relations.len(), 26, "the paper's table has 26 relations");
    let q = f.qbaf();
    for &o in f.options() {
        let id = q.id(o).as_str();
        let c = contributions(&e, id);
        assert_eq!(c.iter().filter(|&&x| x != 0.0).count(), 19, "{id}");
        let want = ev.strengths[o] - 0.5;
        assert!(
            (c.iter().sum::<f64>() - want).abs() < 1e-12,
            "efficiency for {id}"
        );
        for r in &e.relations {
            let b = q.index_of(&r.to).unwrap();
            let kind = if r.kind == RelationKind::Attack {
                -1
            } else {
                1
            };
            let expected = kind * path_sign(&f, b, o);
            let got = r.contributions[id];
            match expected {
                0 => assert_eq!(got, 0.0, "{} {} -> {} for {id}", r.kind, r.from, r.to),
                1 => assert!(
                    got > 0.0,
                    "{} {} -> {} for {id}: {got}",
                    r.kind,
                    r.from,
                    r.to
                ),
                _ => assert!(
                    got < 0.0,
                    "{} {} -> {} for {id}: {got}",
                    r.kind,
                    r.from,
                    r.to
                ),
            }
        }
        // T2..T5 play interchangeable roles (each supports T1 with base 0.5).
        let t: Vec<f64> = ["T2", "T3", "T4", "T5"]
            .iter()
            .map(|s| {
                e.relations
                    .iter()
                    .find(|r| r.from == *s && r.to == "T1")
                    .unwrap()
                    .contributions[id]
            })
            .collect();
        assert!(t.windows(2).all(|w| (w[0] - w[1]).abs() < 1e-14), "{t:?}");
    }
    assert!(e.summary.contains("Repeat the test"), "{}", e.summary);
}

fn with_base(state: &State, a: usize, x: f64) -> State {
    let mut s = state.clone();
    s.base[a] = x;
    s
}

/// Checks every counterfactual by re-evaluating, and that omitted arguments cannot flip the decision
/// on a coarse grid.
fn check_counterfactuals(f: &MupFramework, state: &State, ev: &Evaluation, cf: &[Counterfactual]) {
    let q = f.qbaf();
    let current = ev.decision.selected.clone();
    let changed = |e: &Evaluation| {
        e.decision.status == DecisionStatus::Resolved && e.decision.selected != current
    };
    for c in cf {
        match c {
            Counterfactual::BaseScore {
                argument,
                from,
                to,
                selected,
                sentence,
            } => {
                assert!(
                    sentence.starts_with("If ") && sentence.ends_with("\"."),
                    "{sentence}"
                );
                let a = q.index_of(argument).unwrap();
                assert_eq!(*from, state.base[a]);
                assert!((0.0..=1.0).contains(to));
                let at = f.evaluate(&with_base(state, a, *to));
                assert!(changed(&at), "{argument} at {to}");
                assert_eq!(at.decision.selected.as_deref(), Some(selected.as_str()));
                // Just on the other side (towards `from`) the decision has not changed yet.
                let back = to - (to - from).signum() * 1.5e-6;
                let before = f.evaluate(&with_base(state, a, back));
                assert!(!changed(&before), "{argument} at {back} already changed");
                // Nothing nearer on the grid between `from` and `to` changes it either.
                for k in 1..100 {
                    let x = from + (back - from) * k as f64 / 100.0;
                    assert!(
                        !changed(&f.evaluate(&with_base(state, a, x))),
                        "{argument} {x}"
                    );
                }
            }
            Counterfactual::Deactivate {
                argument,
                selected,
                sentence,
            } => {
                assert!(sentence.starts_with("Without "), "{sentence}");
                let a = q.index_of(argument).unwrap();
                let mut s = state.clone();
                s.explicit[a] = false;
                let e = f.evaluate(&s);
                assert!(!e.active[a], "{argument} is derived; checked separately");
                assert!(changed(&e), "removing {argument}");
                assert_eq!(e.decision.selected.as_deref(), Some(selected.as_str()));
            }
        }
    }
    for a in 0..q.len() {
        if !ev.active[a] || f.is_option(a) {
            continue;
        }
        let listed = cf.iter().any(|c| {
            matches!(c, Counterfactual::BaseScore { argument, .. } if argument == q.id(a).as_str())
        });
        if !listed {
            for k in 0..=100 {
                let e = f.evaluate(&with_base(state, a, k as f64 / 100.0));
                assert!(
                    !changed(&e),
                    "{} at {} changes but is not listed",
                    q.id(a),
                    k
                );
            }
        }
    }
}

#[test]
fn counterfactuals_of_scenario_2_hold_when_re_evaluated() {
    let f = frailty();
    let mut state = scenario2(&f);
    // Keep T1 out (explicitly and through its supporters) so deactivations are plain removals.
    for id in ["T1", "T2", "T3", "T4", "T5"] {
        state.explicit[f.qbaf().index_of(id).unwrap()] = false;
    }
    let ev = f.evaluate(&state);
    assert_eq!(ev.decision.status, DecisionStatus::Resolved);
    let e = explain_decision(
        &f,
        &state,
        &ev,
        f.options(),
        &ExplainOptions {
            counterfactuals: true,
            ..ExplainOptions::default()
        },
    );
    let cf = e.counterfactuals.as_deref().unwrap();
    assert!(!cf.is_empty());
    check_counterfactuals(&f, &state, &ev, cf);
}

/// r is supported by S and attacked by A, not_r the mirror image: a balance point.
fn balanced() -> (MupFramework, State) {
    let q = Qbaf::builder()
        .argument("r", 0.5)
        .unwrap()
        .argument("not_r", 0.5)
        .unwrap()
        .argument("S", 0.5)
        .unwrap()
        .argument("A", 0.5)
        .unwrap()
        .argument("B", 0.4)
        .unwrap()
        .support("S", "r")
        .unwrap()
        .attack("S", "not_r")
        .unwrap()
        .attack("A", "r")
        .unwrap()
        .support("A", "not_r")
        .unwrap()
        .attack("B", "S")
        .unwrap()
        .support("B", "A")
        .unwrap()
        .build();
    let f = MupFramework::new(q, vec![0, 1], vec![], vec![]).unwrap();
    let mut state = State {
        explicit: vec![true; 5],
        base: f.qbaf().base_scores().to_vec(),
        profile: Profile::new(vec![], 2),
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    };
    state.explicit[4] = false; // B out: a tie
    (f, state)
}

#[test]
fn counterfactuals_step_over_the_tie_band() {
    let (f, state) = balanced();
    let ev = f.evaluate(&state);
    assert_eq!(ev.decision.status, DecisionStatus::Tie);
    let cf = explain_decision(
        &f,
        &state,
        &ev,
        &[],
        &ExplainOptions {
            counterfactuals: true,
            ..ExplainOptions::default()
        },
    )
    .counterfactuals
    .unwrap();
    let s = cf
        .iter()
        .find_map(|c| match c {
            Counterfactual::BaseScore {
                argument,
                to,
                selected,
                ..
            } if argument == "S" => Some((*to, selected.clone())),
            _ => None,
        })
        .unwrap();
    // Near E = 0 quadratic energy is flat: the tie band is wider than 1e-6 but well below 1e-3.
    let d = (s.0 - 0.5).abs();
    assert!(d > 1e-5 && d < 1e-3, "{s:?}");
    check_counterfactuals(&f, &state, &ev, &cf);
    // Neither S nor A can be removed without breaking the tie.
    assert!(
        cf.iter()
            .any(|c| matches!(c, Counterfactual::Deactivate { argument, .. } if argument == "A"))
    );
}

#[test]
fn counterfactuals_through_indirect_paths() {
    // B attacks S (pro r) and supports A (con r): not_r wins; removing B only restores the tie,
    // which is not a change, while raising S's base score far enough makes r win.
    let (f, mut state) = balanced();
    state.explicit[4] = true;
    let ev = f.evaluate(&state);
    assert_eq!(ev.decision.selected.as_deref(), Some("not_r"));
    let cf = explain_decision(
        &f,
        &state,
        &ev,
        f.options(),
        &ExplainOptions {
            counterfactuals: true,
            ..ExplainOptions::default()
        },
    )
    .counterfactuals
    .unwrap();
    check_counterfactuals(&f, &state, &ev, &cf);
    assert!(
        !cf.iter()
            .any(|c| matches!(c, Counterfactual::Deactivate { argument, .. } if argument == "B"))
    );
    assert!(cf.iter().any(|c| matches!(c, Counterfactual::BaseScore { argument, selected, .. } if argument == "S" && selected == "r")));
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let f = frailty();
    let state = scenario2(&f);
    let ev = f.evaluate(&state);
    let run = |opts: &ExplainOptions| explain_decision(&f, &state, &ev, f.options(), opts);
    let sampled = ExplainOptions {
        exact_limit: 10,
        ..ExplainOptions::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (exact1, sampled1) = one.install(|| (run(&ExplainOptions::default()), run(&sampled)));
    // Bit-for-bit: the work is split into fixed chunks and batches, merged in order.
    assert_eq!(exact1, run(&ExplainOptions::default()));
    let s = run(&sampled);
    assert_eq!(s.method, Method::Sampled);
    assert_eq!(sampled1, s);
}

#[test]
fn mixed_topics_report_zero_std_error_for_the_exact_one() {
    // a1 has 5 reaching relations (exact under a limit of 5), a0 has 14 (sampled).
    let q = two_layers();
    let kind = SemanticsKind::QuadraticEnergy;
    let info = vec![ArgumentInfo::default(); q.len()];
    let opts = ExplainOptions {
        exact_limit: 5,
        ..ExplainOptions::default()
    };
    let e = explain_qbaf(&q, &info, kind, &[0, 1], &opts);
    assert_eq!(e.method, Method::Sampled);
    let exact_a1 = contributions(&explain(&q, kind, 1, &ExplainOptions::default()), "a1");
    for (r, want) in e.relations.iter().zip(&exact_a1) {
        let se = r.std_error.as_ref().unwrap();
        assert_eq!(se["a1"], 0.0);
        assert_eq!(r.contributions["a1"], *want);
    }
    assert!(
        e.relations
            .iter()
            .any(|r| r.std_error.as_ref().unwrap()["a0"] > 0.0)
    );
}

#[test]
fn cyclic_qbafs_can_be_sampled() {
    let q = build(
        &[0.9, 0.4, 0.6],
        &[(0, 1, true), (1, 2, false), (2, 0, true), (0, 0, true)],
    );
    let kind = SemanticsKind::QuadraticEnergy;
    let want = naive(&q, kind, 2);
    let opts = ExplainOptions {
        exact_limit: 0,
        samples: Some(200),
        ..ExplainOptions::default()
    };
    let e = explain(&q, kind, 2, &opts);
    assert_eq!((e.method, e.samples), (Method::Sampled, 200));
    for (r, w) in e.relations.iter().zip(&want) {
        let (g, se) = (r.contributions["a2"], r.std_error.as_ref().unwrap()["a2"]);
        // 4 standard errors plus the cyclic solver's accuracy.
        assert!((g - w).abs() <= 4.0 * se + 1e-6, "{g} vs {w} (se {se})");
    }
}

#[test]
fn large_cyclic_qbafs_are_sampled_within_a_bounded_budget() {
    // A ring of 20 attacks: every relation reaches a0, above the cyclic exact cap of 16, so the
    // explanation is sampled with at most 2 000 permutations instead of 2^20 RK4 solves.
    let n = 20;
    let base: Vec<f64> = (0..n).map(|i| 0.3 + 0.02 * i as f64).collect();
    let rels: Vec<(usize, usize, bool)> = (0..n).map(|i| (i, (i + 1) % n, true)).collect();
    let q = build(&base, &rels);
    let kind = SemanticsKind::QuadraticEnergy;
    let e = explain(&q, kind, 0, &ExplainOptions::default());
    assert_eq!(e.method, Method::Sampled);
    assert!(e.samples <= 2_000, "{}", e.samples);
    // Efficiency holds for every permutation, so the estimates sum to σ(a0) − τ(a0) up to rounding
    // and the cyclic solver's accuracy.
    let sigma = q.solve(kind).strengths[0];
    let total: f64 = e.relations.iter().map(|r| r.contributions["a0"]).sum();
    assert!(
        (total - (sigma - base[0])).abs() < 1e-6,
        "{total} vs {}",
        sigma - base[0]
    );
}

#[test]
fn a_tie_tells_the_robot_to_ask_for_more_arguments() {
    let (f, state) = balanced();
    let ev = f.evaluate(&state);
    let e = explain_decision(&f, &state, &ev, f.options(), &ExplainOptions::default());
    assert!(
        e.summary.starts_with("\"r\" and \"not_r\" are tied at strength 0.50, so the robot should ask the users for more arguments"),
        "{}",
        e.summary
    );
}

#[test]
fn deactivate_counterfactuals_are_changes_a_session_can_make() {
    // Paper example 1 after the balance loss: T1 is active only because T3 supports it, so
    // "deactivate T1" cannot be carried out alone; "deactivate T3" (which takes T1 with it) can.
    let f = frailty();
    let mut state = scenario2(&f);
    let q = f.qbaf();
    state.explicit = vec![false; q.len()];
    for id in ["CG4", "CG5", "CR3", "T3"] {
        state.explicit[q.index_of(id).unwrap()] = true;
    }
    let ev = f.evaluate(&state);
    assert_eq!(ev.decision.selected.as_deref(), Some("not_r"));
    let opts = ExplainOptions {
        counterfactuals: true,
        ..ExplainOptions::default()
    };
    let e = explain_decision(&f, &state, &ev, f.options(), &opts);
    let deactivated: Vec<&str> = e
        .counterfactuals
        .as_ref()
        .unwrap()
        .iter()
        .filter_map(|c| match c {
            Counterfactual::Deactivate { argument, .. } => Some(argument.as_str()),
            _ => None,
        })
        .collect();
    assert!(deactivated.contains(&"T3"), "{deactivated:?}");
    assert!(!deactivated.contains(&"T1"), "{deactivated:?}");
    // And what is listed really flips the decision when removed the way a session removes it.
    let mut without_t3 = state.clone();
    without_t3.explicit[q.index_of("T3").unwrap()] = false;
    assert_eq!(
        f.evaluate(&without_t3).decision.selected.as_deref(),
        Some("r")
    );
}
