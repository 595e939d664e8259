//! Sensitivity analysis (SPEC §7): counts checked against hand enumeration and against an
//! independent brute force that really removes inactive arguments; the Gray-code enumeration checked
//! against per-pattern evaluation on random frameworks; the paper's two scenarios.

use std::collections::BTreeMap;

use proptest::prelude::*;

use mupqbaf::analysis::{self, Enumeration, Method};
use mupqbaf::api::analysis::{
    AnalysisLimits, CombinationsRequest, CombinationsResponse, SweepRequest, combinations, sweep,
};
use mupqbaf::api::dto::{Preferences, parse_preferences};
use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::mup::{
    Activation, ArgumentInfo, DecisionStatus, MupFramework, Profile, Sign, State, TiePolicy, mupcr,
};
use mupqbaf::qbaf::{Qbaf, RelationKind, SemanticsKind};

// ---------------------------------------------------------------------------------------------
// Independent brute force: per pattern, resolve activation by fixpoint, drop inactive arguments
// and their relations, solve what is left in topological order, decide with MUPCR.

/// Counts per outcome (options, then ties), per condition, and Σd, Σd² of σ(o₁) − σ(o₂).
#[derive(Debug, Default, PartialEq)]
struct Brute {
    patterns: u64,
    counts: Vec<u64>,
    conditions: Vec<(u64, Vec<u64>)>,
    sum: f64,
    sum_sq: f64,
}

fn brute(
    f: &MupFramework,
    state: &State,
    free: &[usize],
    removed: &[bool],
    conditions: &[usize],
) -> Brute {
    let q = f.qbaf();
    let n = q.len();
    let mut incoming: Vec<Vec<(RelationKind, usize)>> = vec![Vec::new(); n];
    for r in q.relations() {
        incoming[r.to].push((r.kind, r.from));
    }
    // Kahn's algorithm, written out again here on purpose.
    let mut indeg: Vec<usize> = incoming.iter().map(Vec::len).collect();
    let mut order: Vec<usize> = (0..n).filter(|&a| indeg[a] == 0).collect();
    let mut head = 0;
    while head < order.len() {
        let a = order[head];
        head += 1;
        for r in q.relations().iter().filter(|r| r.from == a) {
            indeg[r.to] -= 1;
            if indeg[r.to] == 0 {
                order.push(r.to);
            }
        }
    }
    assert_eq!(order.len(), n, "acyclic");
    let ids = f.option_ids();
    let m = f.options().len();
    let mut out = Brute {
        counts: vec![0; m + 1],
        conditions: vec![(0, vec![0; m + 1]); conditions.len()],
        ..Brute::default()
    };
    for mask in 0..1u64 << free.len() {
        let mut explicit = state.explicit.clone();
        for (k, &a) in free.iter().enumerate() {
            explicit[a] = mask >> k & 1 == 1;
        }
        let mut active = vec![false; n];
        loop {
            let mut changed = false;
            for a in 0..n {
                let on = !removed[a]
                    && (f.is_option(a)
                        || explicit[a]
                        || (f.info(a).activation == Activation::AnySupporter
                            && incoming[a]
                                .iter()
                                .any(|&(k, s)| k == RelationKind::Support && active[s])));
                if on != active[a] {
                    active[a] = on;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut sigma = vec![0.0; n];
        for &a in &order {
            if !active[a] {
                continue;
            }
            let side = |kind| -> Vec<f64> {
                incoming[a]
                    .iter()
                    .filter(|&&(k, s)| k == kind && active[s])
                    .map(|&(_, s)| sigma[s])
                    .collect()
            };
            let (att, sup) = (side(RelationKind::Attack), side(RelationKind::Support));
            sigma[a] = state.semantics.strength(state.base[a], &att, &sup);
        }
        let strengths: Vec<f64> = f.options().iter().map(|&o| sigma[o]).collect();
        let s = mupcr(&strengths, &state.profile, &TiePolicy::Report, &ids);
        let outcome = if s.status == DecisionStatus::Tie {
            m
        } else {
            s.selected.unwrap()
        };
        out.patterns += 1;
        out.counts[outcome] += 1;
        for (c, &a) in out.conditions.iter_mut().zip(conditions) {
            if active[a] {
                c.0 += 1;
                c.1[outcome] += 1;
            }
        }
        if m == 2 {
            let d = strengths[0] - strengths[1];
            out.sum += d;
            out.sum_sq += d * d;
        }
    }
    out
}

impl Brute {
    fn mean(&self) -> f64 {
        self.sum / self.patterns as f64
    }
    fn std(&self) -> f64 {
        let m = self.mean();
        (self.sum_sq / self.patterns as f64 - m * m).max(0.0).sqrt()
    }
}

// ---------------------------------------------------------------------------------------------
// The paper's frailty template and scenarios.

fn frailty() -> MupFramework {
    builtin_frameworks()[0].compile().unwrap()
}

fn idx(f: &MupFramework, id: &str) -> usize {
    f.qbaf().index_of(id).unwrap()
}

fn ids(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// A session with nothing explicitly active, every base score 0.5, quadratic energy.
fn session(f: &MupFramework, prefs: &str) -> State {
    let prefs: Preferences = serde_json::from_str(prefs).unwrap();
    let profile = parse_preferences(&prefs, f.users(), &f.option_ids(), "preferences", false)
        .expect("valid preferences");
    State {
        explicit: vec![false; f.qbaf().len()],
        base: f.qbaf().base_scores().to_vec(),
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    }
}

/// Scenario 1: the caregiver is against repeating, the care recipient for it.
const SCENARIO_1: &str =
    r#"{"caregiver": {"r": "-", "not_r": "+"}, "care_recipient": {"r": "+", "not_r": "-"}}"#;
/// Scenario 2: the preferences reversed.
const SCENARIO_2: &str =
    r#"{"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}"#;
const SCENARIO_1_VARY: [&str; 7] = ["CG1", "CR1", "CR2", "T2", "T3", "T4", "T5"];
const RISK_OF_FALLING: [&str; 5] = ["T1", "T2", "T3", "T4", "T5"];

fn run(f: &MupFramework, s: &State, req: CombinationsRequest) -> CombinationsResponse {
    combinations(f, s, &req, &AnalysisLimits::default()).unwrap()
}

fn indices(f: &MupFramework, list: &[String]) -> Vec<usize> {
    list.iter().map(|a| idx(f, a)).collect()
}

/// The response agrees with the brute force on every count, and on the difference statistics.
fn assert_matches_brute(f: &MupFramework, s: &State, r: &CombinationsResponse, removed: &[&str]) {
    let mut gone = vec![false; f.qbaf().len()];
    for a in removed {
        gone[idx(f, a)] = true;
    }
    let conds: Vec<String> = r.conditions.keys().cloned().collect();
    let b = brute(f, s, &indices(f, &r.varied), &gone, &indices(f, &conds));
    assert_eq!(r.patterns, b.patterns);
    let keys = ["r", "not_r", "tie"];
    for (k, key) in keys.iter().enumerate() {
        assert_eq!(r.outcomes[*key], b.counts[k], "{key}");
        let pct = b.counts[k] as f64 * 100.0 / b.patterns as f64;
        assert!((r.percent[*key] - pct).abs() < 1e-12);
    }
    for (c, (id, stats)) in r.conditions.iter().enumerate() {
        assert_eq!(stats.patterns, b.conditions[c].0, "{id}");
        for (k, key) in keys.iter().enumerate() {
            assert_eq!(stats.outcomes[*key], b.conditions[c].1[k], "{id} {key}");
        }
    }
    // Sums of up to 2^18 terms in different orders: agreement to 1e-9 is far above the rounding.
    let d = r.difference.unwrap();
    assert!(
        (d.mean - b.mean()).abs() < 1e-9,
        "{} vs {}",
        d.mean,
        b.mean()
    );
    assert!((d.std - b.std()).abs() < 1e-9, "{} vs {}", d.std, b.std());
}

fn table_row(label: &str, patterns: u64, percent: &BTreeMap<String, f64>) -> String {
    format!(
        "{label}: n={patterns} R={:.2}% N-R={:.2}% Tie={:.2}%",
        percent["r"], percent["not_r"], percent["tie"]
    )
}

#[test]
fn scenario_1_all_combinations_and_t1_active() {
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&SCENARIO_1_VARY)),
            remove: None,
            condition_on: Some(ids(&["T1"])),
        },
    );
    assert_eq!(r.patterns, 128);
    assert_eq!(r.varied, ids(&SCENARIO_1_VARY));
    assert!(r.ignored.is_empty());
    // T1 follows T2-T5: active unless all four are off.
    assert_eq!(r.conditions["T1"].patterns, 120);
    assert_eq!(r.outcomes.values().sum::<u64>(), 128);
    assert_matches_brute(&f, &s, &r, &[]);
    eprintln!("{}", table_row("scenario 1, all", r.patterns, &r.percent));
    let t1 = &r.conditions["T1"];
    eprintln!("{}", table_row("scenario 1, T1", t1.patterns, &t1.percent));
}

#[test]
fn scenario_1_without_risk_of_falling_by_hand() {
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&SCENARIO_1_VARY)),
            remove: Some(ids(&RISK_OF_FALLING)),
            condition_on: None,
        },
    );
    // CR1 only attacks T1, which is gone: it is not enumerated.
    assert_eq!(r.varied, ids(&["CG1", "CR2"]));
    assert_eq!(r.ignored, ids(&["CR1"]));
    assert_eq!(r.patterns, 4);
    // CG1 (against r) and CR2 (for r) mirror each other: neither or both → tie, one alone decides.
    assert_eq!(
        (r.outcomes["r"], r.outcomes["not_r"], r.outcomes["tie"]),
        (1, 1, 2)
    );
    assert_eq!(r.percent["tie"], 50.0);
    // d ∈ {0, 0.2, −0.2, 0}: σ = 0.5 ± 0.5·0.2 = 0.6 / 0.4 → d = ±0.2; mean 0, std √0.02.
    let d = r.difference.unwrap();
    assert!(d.mean.abs() < 1e-15);
    assert!((d.std - 0.02f64.sqrt()).abs() < 1e-12, "{}", d.std);
    assert_matches_brute(&f, &s, &r, &RISK_OF_FALLING);
    eprintln!(
        "{}",
        table_row("scenario 1, without risk", r.patterns, &r.percent)
    );
}

/// Scenario 2's free arguments: the paper's counts (2^18, T1 in 245760, 8192 without the risk of
/// falling) pin them down with this template: every free argument except CG1 and CR2. CR1 has to
/// be among them (17 arguments without it); it is the one that drops out with T1-T5.
fn scenario_2_vary(f: &MupFramework) -> Vec<String> {
    let s = session(f, SCENARIO_2);
    let all = run(f, &s, CombinationsRequest::default()).varied;
    all.into_iter()
        .filter(|a| a != "CG1" && a != "CR2")
        .collect()
}

#[test]
fn scenario_2_counts_against_brute_force() {
    let f = frailty();
    let s = session(&f, SCENARIO_2);
    let vary = scenario_2_vary(&f);
    assert_eq!(vary.len(), 18);
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(vary.clone()),
            remove: None,
            condition_on: Some(ids(&["T1"])),
        },
    );
    assert_eq!(r.patterns, 262_144);
    assert_eq!(r.conditions["T1"].patterns, 245_760);
    assert_matches_brute(&f, &s, &r, &[]);
    // The service took the factored path; the Gray-code walk over all 2^18 patterns agrees.
    let e = Enumeration {
        free: indices(&f, &r.varied),
        removed: vec![false; f.qbaf().len()],
        conditions: vec![idx(&f, "T1")],
    };
    let factored = analysis::enumerate(&f, &s, &e, &());
    let gray = analysis::enumerate_with(&f, &s, &e, Method::GrayCode, &());
    assert!(factored.factored && !gray.factored);
    assert_eq!(factored.all.counts, gray.all.counts);
    assert_eq!(factored.conditions, {
        let mut c = gray.conditions.clone();
        // Same counts; the difference sums differ only in summation order.
        for (a, b) in c.iter_mut().zip(&factored.conditions) {
            assert!((a.mean().unwrap() - b.mean().unwrap()).abs() < 1e-12);
            *a = b.clone();
        }
        c
    });
    eprintln!("{}", table_row("scenario 2, all", r.patterns, &r.percent));
    let t1 = &r.conditions["T1"];
    eprintln!("{}", table_row("scenario 2, T1", t1.patterns, &t1.percent));

    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(vary),
            remove: Some(ids(&RISK_OF_FALLING)),
            condition_on: None,
        },
    );
    assert_eq!(r.patterns, 8192);
    assert_eq!(r.ignored, ids(&["CR1"]));
    assert_matches_brute(&f, &s, &r, &RISK_OF_FALLING);
    eprintln!(
        "{}",
        table_row("scenario 2, without risk", r.patterns, &r.percent)
    );
}

#[test]
fn default_vary_is_every_free_argument_with_a_path() {
    let f = frailty();
    let s = session(&f, SCENARIO_2);
    let r = run(&f, &s, CombinationsRequest::default());
    // 21 non-option arguments, T1 derived.
    assert_eq!(r.varied.len(), 20);
    assert!(!r.varied.contains(&"T1".to_string()));
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            remove: Some(ids(&["T1"])),
            ..Default::default()
        },
    );
    // Without T1, CR1 and T2-T5 reach no option.
    assert_eq!(r.ignored, ids(&["T2", "T3", "T4", "T5", "CR1"]));
    assert_eq!(r.patterns, 1 << 15);
}

#[test]
fn session_activation_and_base_scores_are_kept_outside_vary() {
    let f = frailty();
    let mut s = session(&f, SCENARIO_1);
    // CG1 (against r) explicitly active at 0.9, only CR2 (for r) varied.
    s.explicit[idx(&f, "CG1")] = true;
    s.base[idx(&f, "CG1")] = 0.9;
    let req = CombinationsRequest {
        vary: Some(ids(&["CR2"])),
        ..Default::default()
    };
    let r = run(&f, &s, req.clone());
    // CR2 at 0.5 cannot outweigh CG1 at 0.9: not_r in both patterns.
    assert_eq!(
        (r.patterns, r.outcomes["not_r"], r.outcomes["r"]),
        (2, 2, 0)
    );
    s.base[idx(&f, "CR2")] = 0.9;
    let r = run(&f, &s, req);
    // Now CR2 on balances CG1 exactly: one tie.
    assert_eq!((r.outcomes["not_r"], r.outcomes["tie"]), (1, 1));
}

/// A sweep over scenario 1's free arguments, conditioned on T1.
fn scenario_1_sweep(argument: &str, from: f64, to: f64, step: f64) -> SweepRequest {
    SweepRequest {
        argument: argument.into(),
        from,
        to,
        step,
        vary: Some(ids(&SCENARIO_1_VARY)),
        remove: None,
        condition_on: Some(ids(&["T1"])),
    }
}

#[test]
fn sweep_of_t1_in_scenario_1() {
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let req = scenario_1_sweep("T1", 0.0, 1.0, 0.05);
    let r = sweep(&f, &s, &req, &AnalysisLimits::default()).unwrap();
    assert_eq!(r.points.len(), 21);
    assert_eq!(r.points[20].base_score, 1.0);
    // The point at 0.5 is the plain combination analysis.
    let plain = run(&f, &s, req.combinations());
    assert_eq!(r.points[10].result, plain);
    // T1 attacks r and supports not_r: a stronger T1 never helps r (paper Fig. sensitivity).
    for w in r.points.windows(2) {
        assert!(w[1].result.outcomes["r"] <= w[0].result.outcomes["r"]);
        let (a, b) = (w[0].result.difference, w[1].result.difference);
        assert!(b.unwrap().mean < a.unwrap().mean);
    }
    // Patterns without T1 do not depend on its base score.
    let without = |p: &mupqbaf::api::analysis::SweepPoint| {
        p.result.outcomes["r"] - p.result.conditions["T1"].outcomes["r"]
    };
    assert!(r.points.iter().all(|p| without(p) == without(&r.points[0])));
    // The sweep does not touch the session's state.
    assert_eq!(s, session(&f, SCENARIO_1));
}

// ---------------------------------------------------------------------------------------------
// Small frameworks by hand.

/// Options o1, o2 (no users: NC.1, candidates O); a supports o1, b attacks o1; s1, s2 support the
/// derived d, which attacks o2.
fn small() -> MupFramework {
    let q = Qbaf::builder()
        .argument("o1", 0.5)
        .unwrap()
        .argument("o2", 0.5)
        .unwrap()
        .argument("a", 0.5)
        .unwrap()
        .argument("b", 0.5)
        .unwrap()
        .argument("d", 0.5)
        .unwrap()
        .argument("s1", 0.5)
        .unwrap()
        .argument("s2", 0.5)
        .unwrap()
        .support("a", "o1")
        .unwrap()
        .attack("b", "o1")
        .unwrap()
        .attack("d", "o2")
        .unwrap()
        .support("s1", "d")
        .unwrap()
        .support("s2", "d")
        .unwrap()
        .build();
    let mut info = vec![ArgumentInfo::default(); 7];
    info[4].activation = Activation::AnySupporter;
    MupFramework::new(q, vec![0, 1], info, vec![]).unwrap()
}

fn plain_state(f: &MupFramework) -> State {
    State {
        explicit: vec![false; f.qbaf().len()],
        base: f.qbaf().base_scores().to_vec(),
        profile: Profile::new(vec![], f.options().len()),
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::First,
    }
}

#[test]
fn two_arguments_by_hand() {
    let f = small();
    let s = plain_state(&f);
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&["a", "b"])),
            ..Default::default()
        },
    );
    // {} tie, {a} o1 (0.6 vs 0.5), {b} o2 (0.4 vs 0.5), {a, b} tie; the `first` tie policy does
    // not turn ties into selections.
    assert_eq!(
        (r.outcomes["o1"], r.outcomes["o2"], r.outcomes["tie"]),
        (1, 1, 2)
    );
    // d = 0, 0.1, −0.1, 0: mean 0, population std √(0.02/4).
    let d = r.difference.unwrap();
    assert!(d.mean.abs() < 1e-15);
    assert!((d.std - 0.005f64.sqrt()).abs() < 1e-12);
}

#[test]
fn derived_argument_follows_its_supporters() {
    let f = small();
    let s = plain_state(&f);
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&["s1", "s2"])),
            condition_on: Some(ids(&["d", "o1", "s1"])),
            ..Default::default()
        },
    );
    // d is active in 3 of 4 patterns and then weakens o2 (0.6 attacks: o1 wins); else a tie.
    assert_eq!(r.conditions["d"].patterns, 3);
    assert_eq!(r.conditions["d"].outcomes["o1"], 3);
    assert_eq!((r.outcomes["o1"], r.outcomes["tie"]), (3, 1));
    assert_eq!(r.conditions["d"].percent["o1"], 100.0);
    assert_eq!(r.conditions["o1"].patterns, 4);
    assert_eq!(r.conditions["s1"].patterns, 2);
    // Explicitly activating d makes it active whatever its supporters do.
    let mut s = plain_state(&f);
    s.explicit[idx(&f, "d")] = true;
    let r = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&["s1", "s2"])),
            condition_on: Some(ids(&["d"])),
            ..Default::default()
        },
    );
    assert_eq!(r.conditions["d"].patterns, 4);
    // Removing s1 leaves d to s2 alone.
    let r = run(
        &f,
        &plain_state(&f),
        CombinationsRequest {
            vary: Some(ids(&["s1", "s2"])),
            remove: Some(ids(&["s1"])),
            condition_on: Some(ids(&["d", "s1"])),
        },
    );
    assert_eq!(r.varied, ids(&["s2"]));
    assert_eq!(r.conditions["d"].patterns, 1);
    assert_eq!(r.conditions["s1"].patterns, 0);
    assert_eq!(r.conditions["s1"].percent["o1"], 0.0);
    assert_eq!(r.conditions["s1"].difference, None);
}

#[test]
fn no_difference_without_exactly_two_options() {
    let q = Qbaf::builder()
        .argument("x", 0.5)
        .unwrap()
        .argument("y", 0.5)
        .unwrap()
        .argument("z", 0.5)
        .unwrap()
        .argument("a", 0.5)
        .unwrap()
        .support("a", "y")
        .unwrap()
        .build();
    let f = MupFramework::new(q, vec![0, 1, 2], vec![], vec![]).unwrap();
    let r = run(&f, &plain_state(&f), CombinationsRequest::default());
    assert_eq!(r.difference, None);
    // {} is a three-way tie, {a} selects y.
    assert_eq!(
        (
            r.outcomes["x"],
            r.outcomes["y"],
            r.outcomes["z"],
            r.outcomes["tie"]
        ),
        (0, 1, 0, 1)
    );
}

#[test]
fn invalid_requests_are_422_naming_the_field() {
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let limits = AnalysisLimits::default();
    let bad = |req: CombinationsRequest| combinations(&f, &s, &req, &limits).unwrap_err();
    let p = bad(CombinationsRequest {
        vary: Some(ids(&["CG1", "nope"])),
        ..Default::default()
    });
    assert_eq!(
        (
            mupqbaf::api::Problem::from(&p).status,
            p.field.as_deref(),
            p.argument.as_deref()
        ),
        (422, Some("vary[1]"), Some("nope"))
    );
    let p = bad(CombinationsRequest {
        vary: Some(ids(&["r"])),
        ..Default::default()
    });
    assert_eq!(
        (
            mupqbaf::api::Problem::from(&p).status,
            p.argument.as_deref()
        ),
        (422, Some("r"))
    );
    let p = bad(CombinationsRequest {
        vary: Some(ids(&["T1"])),
        ..Default::default()
    });
    assert_eq!(
        (p.field.as_deref(), p.argument.as_deref()),
        (Some("vary[0]"), Some("T1"))
    );
    let p = bad(CombinationsRequest {
        remove: Some(ids(&["not_r"])),
        ..Default::default()
    });
    assert_eq!(p.field.as_deref(), Some("remove[0]"));
    let p = bad(CombinationsRequest {
        condition_on: Some(ids(&["T9"])),
        ..Default::default()
    });
    assert_eq!(p.field.as_deref(), Some("condition_on[0]"));
    let p = bad(CombinationsRequest {
        vary: Some(ids(&["CG1", "CG1"])),
        ..Default::default()
    });
    assert_eq!(p.field.as_deref(), Some("vary[1]"));
    // 2^20 patterns against a limit of 2^19.
    let small_limit = AnalysisLimits {
        max_patterns: 1 << 19,
        ..limits
    };
    let p = combinations(&f, &s, &CombinationsRequest::default(), &small_limit).unwrap_err();
    assert_eq!(
        (mupqbaf::api::Problem::from(&p).status, p.field.as_deref()),
        (422, Some("vary"))
    );
    assert_eq!(p.arguments.map(|a| a.len()), Some(20));

    let sweep_req = |argument: &str, from: f64, to: f64, step: f64| SweepRequest {
        argument: argument.into(),
        from,
        to,
        step,
        vary: Some(ids(&["CG1"])),
        remove: Some(ids(&["T5"])),
        condition_on: None,
    };
    let bad_sweep = |r: SweepRequest| sweep(&f, &s, &r, &limits).unwrap_err();
    for (req, field) in [
        (sweep_req("T1", 0.0, 1.0, 0.0), "step"),
        (sweep_req("T1", 0.0, 1.0, -0.1), "step"),
        (sweep_req("T1", 0.0, 1.0, 0.0001), "step"),
        (sweep_req("T1", -0.5, 1.0, 0.1), "from"),
        (sweep_req("T1", 0.0, 1.5, 0.1), "to"),
        (sweep_req("T1", 0.8, 0.2, 0.1), "from"),
        (sweep_req("zz", 0.0, 1.0, 0.1), "argument"),
        (sweep_req("r", 0.0, 1.0, 0.1), "argument"),
        (sweep_req("T5", 0.0, 1.0, 0.1), "argument"),
    ] {
        let p = bad_sweep(req.clone());
        assert_eq!(
            (mupqbaf::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some(field)),
            "{req:?}"
        );
    }
    // Exactly 1001 points is allowed.
    assert_eq!(
        sweep(&f, &s, &sweep_req("CG1", 0.0, 1.0, 0.001), &limits)
            .unwrap()
            .points
            .len(),
        1001
    );
    // The whole sweep is bounded too: 21 points × 2 patterns = 42 against a total limit of 40.
    let small_sweep = AnalysisLimits {
        max_sweep_patterns: 40,
        ..limits
    };
    let p = sweep(&f, &s, &sweep_req("CG1", 0.0, 1.0, 0.05), &small_sweep).unwrap_err();
    assert_eq!(
        (mupqbaf::api::Problem::from(&p).status, p.field.as_deref()),
        (422, Some("step"))
    );
    assert!(p.detail.contains("42"), "{}", p.detail);
    let ok = AnalysisLimits {
        max_sweep_patterns: 42,
        ..limits
    };
    assert_eq!(
        sweep(&f, &s, &sweep_req("CG1", 0.0, 1.0, 0.05), &ok)
            .unwrap()
            .points
            .len(),
        21
    );
}

#[test]
fn requests_deny_unknown_fields_and_sweep_takes_the_combination_fields() {
    let r: SweepRequest = serde_json::from_str(
        r#"{"argument":"T1","from":0,"to":1,"step":0.5,"vary":["CG1"],"condition_on":["T1"]}"#,
    )
    .unwrap();
    assert_eq!(r.vary, Some(ids(&["CG1"])));
    assert!(
        serde_json::from_str::<SweepRequest>(
            r#"{"argument":"T1","from":0,"to":1,"step":0.5,"extra":1}"#
        )
        .is_err()
    );
    assert!(serde_json::from_str::<CombinationsRequest>(r#"{"varied":["CG1"]}"#).is_err());
    // A sweep point carries the combination fields next to its base score.
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let out = sweep(&f, &s, &r, &AnalysisLimits::default()).unwrap();
    let json = serde_json::to_value(&out).unwrap();
    let p0 = &json["points"][0];
    assert_eq!(p0["base_score"], 0.0);
    assert_eq!(p0["patterns"], 2);
    assert!(p0["outcomes"]["tie"].is_u64());
    assert!(p0["conditions"]["T1"]["percent"].is_object());
    assert!(p0["difference"]["std"].is_f64());
}

// ---------------------------------------------------------------------------------------------
// Random frameworks: the Gray-code enumeration equals per-pattern evaluation and the brute force.

#[derive(Clone, Debug)]
struct Case {
    options: usize,
    /// Per non-option argument: base score, derived, explicitly active, removed, varied.
    args: Vec<(f64, bool, bool, bool, bool)>,
    /// (from argument k, to: option or lower argument, attack?)
    edges: Vec<(usize, usize, bool)>,
    semantics: SemanticsKind,
    prefs: Vec<Vec<Sign>>,
}

fn case() -> impl Strategy<Value = Case> {
    // Base scores on a coarse grid so that exact ties are frequent.
    let base = prop::sample::select(vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    let sign = prop::sample::select(vec![Sign::Plus, Sign::Minus, Sign::Zero]);
    (1usize..=3, 1usize..=9).prop_flat_map(move |(m, n)| {
        let args = prop::collection::vec(
            (
                base.clone(),
                prop::bool::weighted(0.2),
                prop::bool::weighted(0.3),
                prop::bool::weighted(0.15),
                prop::bool::weighted(0.8),
            ),
            n,
        );
        // Each argument k gets 1-3 out-edges to nodes below it (options are 0..m, argument j is
        // m + j), so every argument has a path to an option and the graph is acyclic.
        let edges = (0..n)
            .map(|k| {
                prop::collection::vec((0..m + k, any::<bool>()), 1..=3)
                    .prop_map(move |v| v.into_iter().map(|(t, att)| (k, t, att)).collect())
            })
            .collect::<Vec<_>>()
            .prop_map(|v: Vec<Vec<(usize, usize, bool)>>| v.concat());
        let prefs = prop::collection::vec(prop::collection::vec(sign.clone(), m), 0..=3);
        (
            Just(m),
            args,
            edges,
            prop::sample::select(SemanticsKind::ALL.to_vec()),
            prefs,
        )
            .prop_map(|(options, args, edges, semantics, prefs)| Case {
                options,
                args,
                edges,
                semantics,
                prefs,
            })
    })
}

fn build(c: &Case) -> (MupFramework, State, Vec<usize>, Vec<bool>) {
    let m = c.options;
    let mut b = Qbaf::builder();
    for o in 0..m {
        b = b.argument(&format!("o{o}"), 0.5).unwrap();
    }
    for (k, a) in c.args.iter().enumerate() {
        b = b.argument(&format!("a{k}"), a.0).unwrap();
    }
    let name = |i: usize| {
        if i < m {
            format!("o{i}")
        } else {
            format!("a{}", i - m)
        }
    };
    let mut seen = std::collections::HashSet::new();
    for &(k, t, att) in &c.edges {
        if seen.insert((k, t)) {
            let kind = if att {
                RelationKind::Attack
            } else {
                RelationKind::Support
            };
            b = b.relation(kind, &format!("a{k}"), &name(t)).unwrap();
        }
    }
    let q = b.build();
    let mut info = vec![ArgumentInfo::default(); m];
    let mut explicit = vec![false; m];
    let mut removed = vec![false; m];
    let mut vary = Vec::new();
    for (k, a) in c.args.iter().enumerate() {
        info.push(ArgumentInfo {
            activation: if a.1 {
                Activation::AnySupporter
            } else {
                Activation::Explicit
            },
            ..Default::default()
        });
        explicit.push(a.2);
        removed.push(a.3);
        if !a.1 && a.4 {
            vary.push(m + k);
        }
    }
    let users: Vec<String> = (0..c.prefs.len()).map(|u| format!("u{u}")).collect();
    let mut profile = Profile::new(users.clone(), m);
    for (u, row) in c.prefs.iter().enumerate() {
        for (o, &s) in row.iter().enumerate() {
            profile.set(u, o, s);
        }
    }
    let base = q.base_scores().to_vec();
    let f = MupFramework::new(q, (0..m).collect(), info, users).unwrap();
    let state = State {
        explicit,
        base,
        profile,
        semantics: c.semantics,
        tie_policy: TiePolicy::Report,
    };
    (f, state, vary, removed)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn every_method_equals_per_pattern_evaluation(c in case()) {
        let (f, state, vary, removed) = build(&c);
        let (free, ignored) = analysis::split_free(&f, &removed, Some(&vary));
        let n = f.qbaf().len();
        // Conditioning on everything checks every argument's activation pattern by pattern, but
        // ties all groups together; without conditions the factored enumeration gets its chance.
        let e = Enumeration { free: free.clone(), removed: removed.clone(), conditions: (0..n).collect() };
        let slow = analysis::per_pattern(&f, &state, &e);
        // Conditions on the derived arguments and the options only.
        let derived = (0..n)
            .filter(|&a| f.is_option(a) || f.info(a).activation == Activation::AnySupporter)
            .collect();
        for few in [vec![], derived] {
            let e = Enumeration { conditions: few, ..e.clone() };
            let reference = analysis::per_pattern(&f, &state, &e);
            for strategy in [Method::Factored, Method::Auto] {
                let out = analysis::enumerate_with(&f, &state, &e, strategy, &());
                prop_assert_eq!(&out.all.counts, &reference.all.counts, "{:?}", strategy);
                for (a, b) in out.conditions.iter().zip(&reference.conditions) {
                    prop_assert_eq!(a.patterns, b.patterns, "{:?}", strategy);
                    prop_assert_eq!(&a.counts, &b.counts, "{:?}", strategy);
                }
                if out.two_options {
                    prop_assert!((out.all.mean().unwrap() - slow.all.mean().unwrap()).abs() < 1e-12);
                    prop_assert!((out.all.std().unwrap() - slow.all.std().unwrap()).abs() < 1e-9);
                }
            }
        }
        let mut fast = None;
        for strategy in [Method::GrayCode, Method::Factored, Method::Auto] {
            let out = analysis::enumerate_with(&f, &state, &e, strategy, &());
            prop_assert_eq!(&out.all.counts, &slow.all.counts, "{:?}", strategy);
            prop_assert_eq!(out.all.patterns, slow.all.patterns);
            for (a, b) in out.conditions.iter().zip(&slow.conditions) {
                prop_assert_eq!(a.patterns, b.patterns, "{:?}", strategy);
                prop_assert_eq!(&a.counts, &b.counts, "{:?}", strategy);
            }
            // Same strengths summed in another order (and with weights): 1e-12 is far above the
            // rounding of ≤ 2^9 terms.
            if out.two_options {
                prop_assert!((out.all.mean().unwrap() - slow.all.mean().unwrap()).abs() < 1e-12);
                prop_assert!((out.all.std().unwrap() - slow.all.std().unwrap()).abs() < 1e-9);
            }
            fast = Some(out);
        }
        let fast = fast.unwrap();
        let b = brute(&f, &state, &free, &removed, &e.conditions);
        prop_assert_eq!(&fast.all.counts, &b.counts);
        for (a, c) in fast.conditions.iter().zip(&b.conditions) {
            prop_assert_eq!(a.patterns, c.0);
            prop_assert_eq!(&a.counts, &c.1);
        }
        // Ignored arguments cannot change an outcome: enumerating them as well only multiplies.
        let mut with_ignored = free.clone();
        with_ignored.extend(&ignored);
        let b2 = brute(&f, &state, &with_ignored, &removed, &[]);
        let k = 1u64 << ignored.len();
        prop_assert_eq!(b2.counts, b.counts.iter().map(|c| c * k).collect::<Vec<_>>());
    }
}

// ---------------------------------------------------------------------------------------------
// The command line and the plot.

fn mupqbaf(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `mupqbaf analyze <what>` on scenario 1's free arguments, then `extra`.
fn scenario_1_cli(what: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["analyze", what, "--framework", "frailty-repeat"];
    args.extend([
        "--preferences",
        SCENARIO_1,
        "--vary",
        "CG1,CR1,CR2,T2,T3,T4,T5",
    ]);
    args.extend(extra);
    mupqbaf(&args)
}

#[test]
fn cli_combinations_json_is_the_service_response() {
    let out = scenario_1_cli("combinations", &["--condition-on", "T1", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = frailty();
    let expected = run(
        &f,
        &session(&f, SCENARIO_1),
        CombinationsRequest {
            vary: Some(ids(&SCENARIO_1_VARY)),
            remove: Some(vec![]),
            condition_on: Some(ids(&["T1"])),
        },
    );
    // Both through the same JSON text and parser: serde_json's float parsing is not exact.
    let expected: serde_json::Value =
        serde_json::from_str(&serde_json::to_string(&expected).unwrap()).unwrap();
    assert_eq!(r, expected);
    // The table names every outcome column and the condition row.
    let out = scenario_1_cli("combinations", &["--remove", "T1,T2,T3,T4,T5"]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("ignored: CR1"), "{table}");
    assert!(table.contains("not_r %"), "{table}");
    let all = table
        .lines()
        .find(|l| l.starts_with("all patterns"))
        .unwrap();
    let cells: Vec<&str> = all.split_whitespace().collect();
    assert_eq!(&cells[2..6], ["4", "25.00", "25.00", "50.00"], "{all}");
}

#[test]
fn cli_errors_are_problem_documents() {
    let out = mupqbaf(&[
        "analyze",
        "combinations",
        "--framework",
        "frailty-repeat",
        "--vary",
        "T1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let p: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(
        (p["status"].as_u64(), p["argument"].as_str()),
        (Some(422), Some("T1"))
    );
    let out = mupqbaf(&[
        "analyze",
        "combinations",
        "--framework",
        "/nonexistent.json",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// The text of every `<text>` element of an SVG, which must be well-formed XML with an `svg` root.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_string())
        .collect()
}

/// Scenario 1's sweep of T1's base score over [0, 1] conditioned on T1, plotted to `path`.
fn scenario_1_t1_plot(step: &str, path: &std::path::Path) -> std::process::Output {
    scenario_1_cli(
        "sweep",
        &[
            "--condition-on",
            "T1",
            "--argument",
            "T1",
            "--from",
            "0",
            "--to",
            "1",
            "--step",
            step,
            "--plot",
            path.to_str().unwrap(),
        ],
    )
}

#[test]
fn cli_sweep_plot_is_svg_with_the_expected_series() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.svg");
    let out = scenario_1_t1_plot("0.25", &path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert_eq!(table.lines().filter(|l| l.starts_with("0.5000")).count(), 2);
    let svg = std::fs::read_to_string(&path).unwrap();
    let texts = svg_texts(&svg);
    let doc = roxmltree::Document::parse(&svg).unwrap();
    for expected in [
        "σ(Repeat the test) − σ(Do not repeat the test), all patterns",
        "σ(Repeat the test) − σ(Do not repeat the test), T1 active",
        "σ(Repeat the test) − σ(Do not repeat the test), T1 inactive",
        "Outcomes (%), all patterns",
        "Outcomes (%), T1 active",
        "Outcomes (%), T1 inactive",
        "base score of Risk of falling detected",
        "Repeat the test",
        "Do not repeat the test",
        "tie",
        "mean ± 1 std of σ(Repeat the test) − σ(Do not repeat the test)",
    ] {
        assert!(
            texts.iter().any(|t| t == expected),
            "{expected:?} in {texts:?}"
        );
    }
    // Options appear by label; their ids only in the legend's tooltips.
    assert!(!texts.iter().any(|t| t == "r" || t == "not_r"));
    let titles: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("title"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(titles, ["r", "not_r", "tie", "σ(r) − σ(not_r)"]);
    // One ± std band per group (its own panel), then three stacked outcomes in each of the three
    // percentage panels.
    let polygons = doc
        .descendants()
        .filter(|n| n.has_tag_name("polygon"))
        .count();
    assert_eq!(polygons, 3 + 3 * 3);
    // Three mean lines over the 5 grid points.
    let lines: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| {
            n.attribute("points")
                .is_some_and(|p| p.split_whitespace().count() == 5)
        })
        .collect();
    assert_eq!(lines.len(), 3);
}

#[test]
fn the_committed_sweep_plot_is_what_the_guide_command_draws() {
    // docs/GUIDE.md's `analyze sweep ... --plot docs/sweep-t1.svg`: same input, same bytes, so a
    // change to the drawing shows up here and the committed picture is regenerated with it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.svg");
    let out = scenario_1_t1_plot("0.05", &path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let drawn = std::fs::read_to_string(&path).unwrap();
    let committed = include_str!("../docs/sweep-t1.svg");
    assert!(
        drawn == committed,
        "docs/sweep-t1.svg is stale: rerun docs/GUIDE.md's sweep command with --plot docs/sweep-t1.svg"
    );
}

#[test]
fn cli_combinations_plot_is_table_1_drawn_and_the_committed_one() {
    // docs/GUIDE.md's `analyze combinations ... --plot docs/combinations-t1.svg`.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("combinations.svg");
    let out = scenario_1_cli(
        "combinations",
        &["--condition-on", "T1", "--plot", path.to_str().unwrap()],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&path).unwrap();
    let texts = svg_texts(&svg);
    // Table 1's scenario 1 counts; T1 inactive is the complement (128 − 120).
    for caption in [
        "all patterns (128 patterns)",
        "T1 active (120 patterns)",
        "T1 inactive (8 patterns)",
    ] {
        assert_eq!(
            texts.iter().filter(|t| *t == caption).count(),
            2,
            "{caption} in {texts:?}"
        );
    }
    assert!(
        svg == include_str!("../docs/combinations-t1.svg"),
        "docs/combinations-t1.svg is stale: rerun docs/GUIDE.md's combinations command with --plot"
    );
}

#[test]
fn plot_complement_of_a_condition() {
    // The "inactive" group is derived from the totals and the condition: check it against a
    // direct enumeration of the patterns where T1 is off (T2-T5 all off: only CG1, CR1, CR2 vary).
    let f = frailty();
    let s = session(&f, SCENARIO_1);
    let req = scenario_1_sweep("CG1", 0.5, 0.5, 0.1);
    let r = sweep(&f, &s, &req, &AnalysisLimits::default()).unwrap();
    let plot = r.plot(&f);
    let inactive = plot
        .groups
        .iter()
        .find(|g| g.label == "T1 inactive")
        .unwrap();
    let direct = run(
        &f,
        &s,
        CombinationsRequest {
            vary: Some(ids(&["CG1", "CR1", "CR2"])),
            ..Default::default()
        },
    );
    let (m, sd) = inactive.difference[0].unwrap();
    let d = direct.difference.unwrap();
    assert!(
        (m - d.mean).abs() < 1e-12 && (sd - d.std).abs() < 1e-9,
        "{m} {sd} {d:?}"
    );
    for (k, key) in ["r", "not_r", "tie"].iter().enumerate() {
        assert!((inactive.percent[k][0] - direct.percent[*key]).abs() < 1e-9);
    }
}
