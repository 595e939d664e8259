//! Hand-worked reference cases for `quadratic_energy`, `df_quad` and `euler_based`, evaluated through
//! the request API (`api::evaluate::evaluate`, what `mupqbaf evaluate` runs). They stand in for the
//! Uncertainpy / QBAF-Py reference vectors and pin those libraries' conventions:
//! - DF-QuAD without attackers or supporters: v_att = v_sup = 0 (empty product 1), σ = τ.
//! - Euler-based at τ = 0: 1 − (1 − 0)/(1 + 0) = 0 whatever the aggregate; at τ = 1 always 1.
//! - Quadratic energy at E = 0 takes the attack branch, which also gives τ.
//! - Cyclic graphs: the continuous model dσ/dt = f(σ) − σ from σ(0) = τ with classic RK4, stopping as
//!   Uncertainpy's `approximate_solution` does (after a step whose averaged slope
//!   (k1 + 2k2 + 2k3 + k4)/6 is below ε in every argument).
//!
//! Acyclic expectations are closed forms written out by hand below (1e-12); cyclic ones solve the
//! fixed-point equations independently, by bisection or by solving the linear system (1e-6).

use mupqbaf::api::evaluate::{EvaluateRequest, EvaluateResponse, evaluate, parse_json};
use mupqbaf::qbaf::{Qbaf, SemanticsKind, SolverOptions, Topology};
use serde_json::{Value, json};

/// Acyclic: the closed forms below and the topological pass use the same operations up to
/// reassociation, so they agree to rounding; 1e-12 leaves room for that and nothing else.
const ACYCLIC: f64 = 1e-12;
/// Cyclic: the solver stops at max |dσ/dt| < 1e-10; the reference libraries are compared at 1e-6.
const CYCLIC: f64 = 1e-6;

/// Evaluates `{"arguments": [[id, τ], ...], "relations": [[kind, from, to], ...]}` under `semantics`.
fn run(semantics: &str, args: &[(&str, f64)], rels: &[(&str, &str, &str)]) -> EvaluateResponse {
    let body = json!({
        "semantics": semantics,
        "arguments": args.iter().map(|(id, s)| json!({"id": id, "base_score": s})).collect::<Vec<Value>>(),
        "relations": rels.iter().map(|(k, f, t)| json!({"type": k, "from": f, "to": t})).collect::<Vec<Value>>(),
    });
    let req: EvaluateRequest = parse_json(body.to_string().as_bytes()).unwrap();
    evaluate(&req).unwrap()
}

fn close(r: &EvaluateResponse, id: &str, expected: f64, tol: f64) {
    let got = r.strengths[id];
    assert!(
        (got - expected).abs() <= tol,
        "{}: σ({id}) = {got}, expected {expected}",
        r.semantics
    );
}

// Influence functions written out independently (Potyka's modular form).
fn qe(w: f64, e: f64) -> f64 {
    let h = e * e / (1.0 + e * e);
    if e > 0.0 {
        w + (1.0 - w) * h
    } else {
        w - w * h
    }
}
fn dfq(w: f64, v_att: f64, v_sup: f64) -> f64 {
    // Rago et al. 2016: v = 1 − Π(1 − σ) per side; w moves towards 1 (or 0) by |v_sup − v_att|.
    if v_sup >= v_att {
        w + (1.0 - w) * (v_sup - v_att)
    } else {
        w - w * (v_att - v_sup)
    }
}
fn euler(w: f64, e: f64) -> f64 {
    1.0 - (1.0 - w * w) / (1.0 + w * e.exp())
}

// ----------------------------------------------------------------------------------------------------
// Acyclic graphs
// ----------------------------------------------------------------------------------------------------

#[test]
fn quadratic_energy_acyclic() {
    // a (0.8) supports b (0.3); b attacks c (0.6); c and a support d (0.0) and e (1.0) attacks it;
    // a attacks f (1.0).
    let args = [
        ("a", 0.8),
        ("b", 0.3),
        ("c", 0.6),
        ("d", 0.0),
        ("e", 1.0),
        ("f", 1.0),
    ];
    let rels = [
        ("support", "a", "b"),
        ("attack", "b", "c"),
        ("support", "c", "d"),
        ("support", "a", "d"),
        ("attack", "e", "d"),
        ("attack", "a", "f"),
    ];
    let r = run("quadratic_energy", &args, &rels);
    assert_eq!((r.converged, r.iterations), (true, 1));
    let a = 0.8;
    // E(b) = 0.8: h = 0.64/1.64 = 16/41; σ(b) = 0.3 + 0.7·16/41.
    let b = 0.3 + 0.7 * 16.0 / 41.0;
    close(&r, "b", b, ACYCLIC);
    close(&r, "b", 0.573_170_731_707_317, ACYCLIC);
    // E(c) = −σ(b): σ(c) = 0.6 − 0.6·b²/(1 + b²).
    let c = 0.6 - 0.6 * b * b / (1.0 + b * b);
    close(&r, "c", c, ACYCLIC);
    // E(d) = σ(c) + 0.8 − 1 > 0 with τ = 0: σ(d) = E²/(1 + E²), support lifts a zero base score.
    let e = c + a - 1.0;
    assert!(e > 0.0);
    close(&r, "d", e * e / (1.0 + e * e), ACYCLIC);
    close(&r, "e", 1.0, 0.0);
    // τ = 1 attacked by 0.8: σ(f) = 1 − 0.64/1.64 = 25/41.
    close(&r, "f", 25.0 / 41.0, ACYCLIC);
    assert_eq!(qe(0.7, 0.0), 0.7);
}

#[test]
fn df_quad_acyclic() {
    // x (0.5) and y (0.5) attack t (0.6), s (0.4) supports t: v_att = 1 − 0.25 = 0.75, v_sup = 0.4,
    // σ(t) = 0.6 − 0.6·0.35 = 0.39. u (0.2) has no parents: σ = τ. t supports z (0.5):
    // σ(z) = 0.5 + 0.5·0.39 = 0.695. One (1.0) supports m (0.1) with attacker x: v_sup = 1,
    // v_att = 0.5, σ(m) = 0.1 + 0.9·0.5 = 0.55. One also supports n (0.3) alone: v_sup = 1,
    // σ(n) = 1 (DF-QuAD saturates).
    let args = [
        ("x", 0.5),
        ("y", 0.5),
        ("s", 0.4),
        ("t", 0.6),
        ("u", 0.2),
        ("z", 0.5),
        ("one", 1.0),
        ("m", 0.1),
        ("n", 0.3),
    ];
    let rels = [
        ("attack", "x", "t"),
        ("attack", "y", "t"),
        ("support", "s", "t"),
        ("support", "t", "z"),
        ("support", "one", "m"),
        ("attack", "x", "m"),
        ("support", "one", "n"),
    ];
    let r = run("df_quad", &args, &rels);
    close(&r, "t", 0.39, ACYCLIC);
    close(&r, "t", dfq(0.6, 0.75, 0.4), ACYCLIC);
    close(&r, "u", 0.2, 0.0);
    close(&r, "z", 0.695, ACYCLIC);
    close(&r, "m", 0.55, ACYCLIC);
    close(&r, "n", 1.0, 0.0);
}

#[test]
fn euler_based_acyclic() {
    // s (0.5) supports a (0.5): σ(a) = 1 − 0.75/(1 + 0.5·e^0.5). a attacks b (0.7) and s supports b:
    // E(b) = 0.5 − σ(a). z (0.0) is supported by s: stays 0. o (1.0) is attacked by s: stays 1.
    let args = [("s", 0.5), ("a", 0.5), ("b", 0.7), ("z", 0.0), ("o", 1.0)];
    let rels = [
        ("support", "s", "a"),
        ("attack", "a", "b"),
        ("support", "s", "b"),
        ("support", "s", "z"),
        ("attack", "s", "o"),
    ];
    let r = run("euler_based", &args, &rels);
    let a = 1.0 - 0.75 / (1.0 + 0.5 * 0.5f64.exp());
    close(&r, "a", a, ACYCLIC);
    close(&r, "a", 0.588_897_071_408_204_5, 1e-15);
    close(&r, "b", euler(0.7, 0.5 - a), ACYCLIC);
    close(&r, "z", 0.0, 0.0);
    close(&r, "o", 1.0, 0.0);
    // E = 0 gives back τ (to rounding: (1 − w²)/(1 + w) is not formed exactly).
    close(&r, "s", 0.5, 1e-15);
}

#[test]
fn wide_fan_in_is_summed_not_averaged() {
    // Ten supporters of 0.5 each on t (0.5): E = 5 for the sum semantics.
    let mut args: Vec<(String, f64)> = (0..10).map(|i| (format!("s{i}"), 0.5)).collect();
    args.push(("t".into(), 0.5));
    let rels: Vec<(String, String, String)> = (0..10)
        .map(|i| ("support".into(), format!("s{i}"), "t".into()))
        .collect();
    let args: Vec<(&str, f64)> = args.iter().map(|(a, s)| (a.as_str(), *s)).collect();
    let rels: Vec<(&str, &str, &str)> = rels
        .iter()
        .map(|(k, f, t)| (k.as_str(), f.as_str(), t.as_str()))
        .collect();
    close(
        &run("quadratic_energy", &args, &rels),
        "t",
        0.5 + 0.5 * 25.0 / 26.0,
        ACYCLIC,
    );
    close(
        &run("euler_based", &args, &rels),
        "t",
        1.0 - 0.75 / (1.0 + 0.5 * 5f64.exp()),
        ACYCLIC,
    );
    // DF-QuAD: v_sup = 1 − 0.5^10.
    close(
        &run("df_quad", &args, &rels),
        "t",
        0.5 + 0.5 * (1.0 - 0.5f64.powi(10)),
        ACYCLIC,
    );
}

#[test]
fn squared_df_quad_uses_the_1_max_influence() {
    // SPEC §2 and QBAF-Py's SquaredDFQuAD_model: product aggregation, σ = w ± (1−w | w)·|E|/(1+|E|).
    // s (0.5) supports a (0.2): E = 0.5, σ(a) = 0.2 + 0.8·(1/3). x (0.75) attacks b (0.6):
    // E = −0.75, σ(b) = 0.6 − 0.6·(3/7). Quadratic influence would give 0.36 and 0.6·(1 − 0.36).
    let r = run(
        "squared_df_quad",
        &[("s", 0.5), ("a", 0.2), ("x", 0.75), ("b", 0.6)],
        &[("support", "s", "a"), ("attack", "x", "b")],
    );
    close(&r, "a", 0.2 + 0.8 / 3.0, ACYCLIC);
    close(&r, "b", 0.6 * 4.0 / 7.0, ACYCLIC);
}

// ----------------------------------------------------------------------------------------------------
// Cyclic graphs
// ----------------------------------------------------------------------------------------------------

/// A root of `g` on [lo, hi] where g changes sign, to 1e-15.
fn bisect(g: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let glo = g(lo);
    assert!(glo * g(hi) <= 0.0, "no sign change on [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (g(mid) <= 0.0) == (glo <= 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn quadratic_energy_cycles() {
    // Self-attack with τ = 1: x = 1 − x²/(1 + x²) = 1/(1 + x²), i.e. x³ + x − 1 = 0 (Cardano).
    let r = run("quadratic_energy", &[("a", 1.0)], &[("attack", "a", "a")]);
    assert!(r.converged && r.iterations > 1);
    let q = (0.25f64 + 1.0 / 27.0).sqrt();
    let x = (0.5 + q).cbrt() + (0.5 - q).cbrt();
    assert!((x * x * x + x - 1.0).abs() < 1e-14);
    close(&r, "a", x, CYCLIC);

    // Mutual attack a (0.8) <-> b (0.4): x = f(0.8, −y), y = f(0.4, −x); bisection on x.
    let r = run(
        "quadratic_energy",
        &[("a", 0.8), ("b", 0.4)],
        &[("attack", "a", "b"), ("attack", "b", "a")],
    );
    let yb = |x: f64| qe(0.4, -x);
    let x = bisect(|x| x - qe(0.8, -yb(x)), 0.0, 1.0);
    close(&r, "a", x, CYCLIC);
    close(&r, "b", yb(x), CYCLIC);

    // Three-cycle of attacks a -> b -> c -> a (0.9, 0.5, 0.2) with s (0.7) supporting a.
    let r = run(
        "quadratic_energy",
        &[("a", 0.9), ("b", 0.5), ("c", 0.2), ("s", 0.7)],
        &[
            ("attack", "a", "b"),
            ("attack", "b", "c"),
            ("attack", "c", "a"),
            ("support", "s", "a"),
        ],
    );
    let b_of = |a: f64| qe(0.5, -a);
    let c_of = |a: f64| qe(0.2, -b_of(a));
    let a = bisect(|a| a - qe(0.9, 0.7 - c_of(a)), 0.0, 1.0);
    close(&r, "a", a, CYCLIC);
    close(&r, "b", b_of(a), CYCLIC);
    close(&r, "c", c_of(a), CYCLIC);
    close(&r, "s", 0.7, 0.0);

    // Support 2-cycle a (0.3) <-> b (0.6).
    let r = run(
        "quadratic_energy",
        &[("a", 0.3), ("b", 0.6)],
        &[("support", "a", "b"), ("support", "b", "a")],
    );
    let a = bisect(|x| x - qe(0.3, qe(0.6, x)), 0.0, 1.0);
    close(&r, "a", a, CYCLIC);
    close(&r, "b", qe(0.6, a), CYCLIC);
}

#[test]
fn df_quad_cycles() {
    // Self-attack: x = w − w·x ⇒ x = w/(1 + w).
    let r = run("df_quad", &[("a", 0.6)], &[("attack", "a", "a")]);
    close(&r, "a", 0.6 / 1.6, CYCLIC);
    // Mutual attack a (0.8) <-> b (0.4): x = 0.8(1 − y), y = 0.4(1 − x) ⇒ x = 12/17, y = 2/17.
    let r = run(
        "df_quad",
        &[("a", 0.8), ("b", 0.4)],
        &[("attack", "a", "b"), ("attack", "b", "a")],
    );
    close(&r, "a", 12.0 / 17.0, CYCLIC);
    close(&r, "b", 2.0 / 17.0, CYCLIC);
    // a (0.2) supports b (0.5), b attacks a: x = 0.2(1 − y), y = 0.5 + 0.5x ⇒ x = 1/11, y = 6/11.
    let r = run(
        "df_quad",
        &[("a", 0.2), ("b", 0.5)],
        &[("support", "a", "b"), ("attack", "b", "a")],
    );
    close(&r, "a", 1.0 / 11.0, CYCLIC);
    close(&r, "b", 6.0 / 11.0, CYCLIC);
}

#[test]
fn euler_based_cycles() {
    // Self-attack with τ = 0.5: x = 1 − 0.75/(1 + 0.5·e^(−x)).
    let r = run("euler_based", &[("a", 0.5)], &[("attack", "a", "a")]);
    let x = bisect(|x| x - euler(0.5, -x), 0.0, 1.0);
    close(&r, "a", x, CYCLIC);
    // Mutual attack a (0.9) <-> b (0.3) with s (0.6) supporting b.
    let r = run(
        "euler_based",
        &[("a", 0.9), ("b", 0.3), ("s", 0.6)],
        &[
            ("attack", "a", "b"),
            ("attack", "b", "a"),
            ("support", "s", "b"),
        ],
    );
    let b_of = |a: f64| euler(0.3, 0.6 - a);
    let a = bisect(|a| a - euler(0.9, -b_of(a)), 0.0, 1.0);
    close(&r, "a", a, CYCLIC);
    close(&r, "b", b_of(a), CYCLIC);
}

// ----------------------------------------------------------------------------------------------------
// RK4 conventions
// ----------------------------------------------------------------------------------------------------

/// Uncertainpy's continuous solver, re-implemented from its description: σ(0) = τ; each step takes the
/// classic RK4 slopes k1..k4 of dσ/dt = f(σ) − σ, moves σ by h·(k1 + 2k2 + 2k3 + k4)/6, and stops after
/// the first step in which that averaged slope is below ε in every argument. Returns (σ, steps).
fn uncertainpy_rk4(
    base: &[f64],
    att: &[Vec<usize>],
    sup: &[Vec<usize>],
    f: impl Fn(f64, &[f64], &[f64]) -> f64,
    h: f64,
    eps: f64,
) -> (Vec<f64>, u32) {
    let n = base.len();
    let deriv = |s: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let a: Vec<f64> = att[i].iter().map(|&j| s[j]).collect();
                let p: Vec<f64> = sup[i].iter().map(|&j| s[j]).collect();
                f(base[i], &a, &p) - s[i]
            })
            .collect()
    };
    let mut s = base.to_vec();
    let mut steps = 0;
    loop {
        let k1 = deriv(&s);
        let y: Vec<f64> = (0..n).map(|i| s[i] + h / 2.0 * k1[i]).collect();
        let k2 = deriv(&y);
        let y: Vec<f64> = (0..n).map(|i| s[i] + h / 2.0 * k2[i]).collect();
        let k3 = deriv(&y);
        let y: Vec<f64> = (0..n).map(|i| s[i] + h * k3[i]).collect();
        let k4 = deriv(&y);
        let mut max = 0.0f64;
        for i in 0..n {
            let d = (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
            max = max.max(d.abs());
            s[i] += h * d;
        }
        steps += 1;
        if max < eps {
            return (s, steps);
        }
    }
}

#[test]
fn rk4_stops_like_uncertainpy() {
    // Mutual attack plus a supported third argument; compared at a loose ε where the stopping rule
    // decides the result to ~1e-4, so any difference in the rule shows. Same arithmetic up to the order
    // of summation inside an aggregate: 1e-12.
    let q = Qbaf::builder()
        .argument("a", 0.8)
        .unwrap()
        .argument("b", 0.4)
        .unwrap()
        .argument("c", 0.5)
        .unwrap()
        .attack("a", "b")
        .unwrap()
        .attack("b", "a")
        .unwrap()
        .support("b", "c")
        .unwrap()
        .build();
    let att = vec![vec![1], vec![0], vec![]];
    let sup = vec![vec![], vec![], vec![1]];
    let t = Topology::new(&q);
    for (kind, h, eps) in [
        (SemanticsKind::QuadraticEnergy, 0.1, 1e-4),
        (SemanticsKind::QuadraticEnergy, 0.01, 1e-3),
        (SemanticsKind::DfQuad, 0.1, 1e-4),
        (SemanticsKind::EulerBased, 0.1, 1e-4),
        (SemanticsKind::QuadraticEnergy, 0.1, 1e-10),
    ] {
        let (want, steps) = uncertainpy_rk4(
            q.base_scores(),
            &att,
            &sup,
            |w, a, s| kind.strength(w, a, s),
            h,
            eps,
        );
        let opts = SolverOptions {
            step: h,
            epsilon: eps,
            ..SolverOptions::default()
        };
        let got = t.solve(kind, q.base_scores(), None, &opts);
        assert!(got.converged, "{kind}");
        assert_eq!(got.iterations, steps, "{kind} h={h} ε={eps}");
        for (i, (g, w)) in got.strengths.iter().zip(&want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12,
                "{kind} h={h} ε={eps} {i}: {g} vs {w}"
            );
        }
    }
}

#[test]
fn rk4_takes_at_least_one_step() {
    // A self-attack at τ = 0 is already at its fixed point σ = 0: one step with zero slope.
    let r = run("quadratic_energy", &[("a", 0.0)], &[("attack", "a", "a")]);
    assert!(r.converged);
    assert_eq!(r.iterations, 1);
    close(&r, "a", 0.0, 0.0);
}
