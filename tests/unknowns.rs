//! Issue 25 on random MUP-QBAFs: the unknown-observation analysis against brute-force enumeration
//! of completions (determined, outcome counts and probabilities, relevance by its definition), the
//! robustness bracket (sampled perturbations inside `lower` never change the outcome, the `upper`
//! perturbation always does), and every base score extraction function against the properties the
//! paper states. Ends with Example 1 of the paper with T2-T5 unknown, printed for the closing note.

use mupqbaf::analysis::unknown::{self, Outcome};
use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::explain::robustness;
use mupqbaf::mup::extraction::{Extraction, PreferenceOrder};
use mupqbaf::mup::{Activation, ArgumentInfo, MupFramework, Profile, Sign, State, TiePolicy};
use mupqbaf::qbaf::{Qbaf, RelationKind, SemanticsKind};
use proptest::collection::vec;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

/// One non-option: (target, attack?, optional second (target, attack?), role).
type ArgSeed = (
    prop::sample::Index,
    bool,
    Option<(prop::sample::Index, bool)>,
    u8,
);

/// A random framework: `k` options, then non-options each with a relation to an earlier argument
/// (so every argument has a path to an option) and maybe a second; roles per non-option.
#[derive(Clone, Debug)]
struct Seed {
    k: usize,
    base: Vec<f64>,
    /// Per non-option: (target, attack?, optional second (target, attack?), role).
    args: Vec<ArgSeed>,
    signs: Vec<u8>,
    semantics: SemanticsKind,
    priors: Vec<f64>,
}

/// Roles of a non-option argument.
const EXPLICIT: u8 = 0;
const UNKNOWN: u8 = 1;
const DERIVED: u8 = 2;
// 3: inactive (neither explicit nor unknown).

fn seed(max_args: usize) -> impl Strategy<Value = Seed> {
    (2..=3usize, 1..=max_args)
        .prop_flat_map(|(k, m)| {
            (
                Just(k),
                vec(
                    prop_oneof![Just(0.0), Just(1.0), Just(0.5), 0.0..=1.0f64],
                    k + m,
                ),
                vec(
                    (
                        any::<prop::sample::Index>(),
                        any::<bool>(),
                        prop::option::weighted(0.4, (any::<prop::sample::Index>(), any::<bool>())),
                        0..4u8,
                    ),
                    m,
                ),
                vec(0..3u8, 2 * k),
                prop::sample::select(SemanticsKind::ALL.to_vec()),
                vec(0.0..=1.0f64, m),
            )
        })
        .prop_map(|(k, base, args, signs, semantics, priors)| Seed {
            k,
            base,
            args,
            signs,
            semantics,
            priors,
        })
}

fn id(i: usize) -> String {
    format!("a{i}")
}

/// The framework, the state, the unknowns (argument indices) and their priors.
fn build(s: &Seed) -> (MupFramework, State, Vec<usize>, Vec<f64>) {
    let n = s.k + s.args.len();
    let mut b = Qbaf::builder();
    for (i, &w) in s.base.iter().enumerate() {
        b = b.argument(&id(i), w).expect("valid argument");
    }
    let kind = |att: bool| {
        if att {
            RelationKind::Attack
        } else {
            RelationKind::Support
        }
    };
    for (j, (t, att, second, _)) in s.args.iter().enumerate() {
        let v = s.k + j;
        let t = t.index(v);
        b = b.relation(kind(*att), &id(v), &id(t)).expect("relation");
        if let Some((t2, att2)) = second {
            let t2 = t2.index(v);
            if t2 != t {
                b = b.relation(kind(*att2), &id(v), &id(t2)).expect("relation");
            }
        }
    }
    let q = b.build();
    let mut info = vec![ArgumentInfo::default(); n];
    let mut explicit = vec![false; n];
    let mut unknown = Vec::new();
    let mut priors = Vec::new();
    for (j, (.., role)) in s.args.iter().enumerate() {
        let v = s.k + j;
        match *role {
            EXPLICIT => explicit[v] = true,
            UNKNOWN => {
                unknown.push(v);
                priors.push(s.priors[j]);
            }
            DERIVED => info[v].activation = Activation::AnySupporter,
            _ => {}
        }
    }
    let users = vec!["u1".to_string(), "u2".to_string()];
    let f = MupFramework::new(q, (0..s.k).collect(), info, users.clone()).expect("valid framework");
    let mut profile = Profile::new(users, s.k);
    for (i, &g) in s.signs.iter().enumerate() {
        let sign = [Sign::Plus, Sign::Zero, Sign::Minus][g as usize];
        profile.set(i / s.k, i % s.k, sign);
    }
    let state = State {
        explicit,
        base: f.qbaf().base_scores().to_vec(),
        profile,
        semantics: s.semantics,
        tie_policy: TiePolicy::Report,
    };
    (f, state, unknown, priors)
}

/// The outcome of one completion, from a full evaluation.
fn decide(f: &MupFramework, state: &State, unknown: &[usize], mask: u64) -> Outcome {
    let mut s = state.clone();
    for (k, &a) in unknown.iter().enumerate() {
        s.explicit[a] = mask >> k & 1 == 1;
    }
    Outcome::of(&f.evaluate(&s).selection)
}

fn cfg(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(cfg(600))]

    /// determined, the outcome counts and probabilities, and relevance agree with evaluating every
    /// completion from scratch; relevance is checked against its definition (two completions that
    /// differ only in the unknown decide differently).
    #[test]
    fn completions_agree_with_brute_force(s in seed(9)) {
        let (f, state, unknown, priors) = build(&s);
        let c = unknown::completions(&f, &state, &unknown, Some(&priors), 20).expect("analysable");
        let total = 1u64 << unknown.len();
        let brute: Vec<Outcome> = (0..total).map(|m| decide(&f, &state, &unknown, m)).collect();
        let mut distinct = brute.clone();
        distinct.sort();
        distinct.dedup();
        prop_assert_eq!(c.determined, distinct.len() == 1);
        prop_assert_eq!(c.outcomes.len(), distinct.len());
        for o in &c.outcomes {
            let count = brute.iter().filter(|b| **b == o.outcome).count() as u64;
            prop_assert_eq!(o.completions, count, "{:?}", o.outcome);
            let p: f64 = (0..total)
                .filter(|&m| brute[m as usize] == o.outcome)
                .map(|m| {
                    priors.iter().enumerate().map(|(k, &p)| if m >> k & 1 == 1 { p } else { 1.0 - p }).product::<f64>()
                })
                .sum();
            // Sums of at most 2^9 products, in another order: a few ulps each.
            prop_assert!((o.probability.expect("priors given") - p).abs() < 1e-12);
        }
        for (k, &a) in unknown.iter().enumerate() {
            let bit = 1u64 << k;
            let relevant = (0..total).any(|m| m & bit == 0 && brute[m as usize] != brute[(m | bit) as usize]);
            prop_assert_eq!(c.relevant.contains(&a), relevant, "unknown {}", a);
        }
        // Observing the first ranked unknown settles the decision with the stated probability.
        if let Some(first) = unknown::next(&f, &c).first() {
            let k = unknown.iter().position(|&u| u == first.argument).expect("an unknown");
            let side = |on: bool| {
                let mut v: Vec<&Outcome> = (0..total)
                    .filter(|m| (m >> k & 1 == 1) == on)
                    .map(|m| &brute[m as usize])
                    .collect();
                v.sort();
                v.dedup();
                v.len()
            };
            let p = priors[k];
            let want = if side(true) == 1 { p } else { 0.0 } + if side(false) == 1 { 1.0 - p } else { 0.0 };
            prop_assert!((first.p_determined - want).abs() < 1e-12);
        }
    }

    /// Sampled perturbations of at most `lower` never change the outcome; the `upper`
    /// perturbation always does, and changes no base score by more than `upper`.
    #[test]
    fn robustness_bracket_holds(s in seed(12), sample_seed in any::<u64>()) {
        let (f, state, _, _) = build(&s);
        let e = f.evaluate(&state);
        let m = robustness::margin(&f, &state, &e, None);
        let current = Outcome::of(&e.selection);
        prop_assert!((0.0..=1.0).contains(&m.lower));
        let chosen: Vec<usize> = (0..state.base.len())
            .filter(|&a| e.active[a] && !f.is_option(a))
            .collect();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(sample_seed);
        if m.lower > 0.0 {
            for i in 0..64 {
                let mut t = state.clone();
                for &a in &chosen {
                    // Corners first (where interval propagation is tight), then uniform draws.
                    let d = if i < 2 {
                        if (i + a) % 2 == 0 { m.lower } else { -m.lower }
                    } else {
                        rng.random_range(-m.lower..=m.lower)
                    };
                    t.base[a] = (t.base[a] + d).clamp(0.0, 1.0);
                }
                prop_assert_eq!(Outcome::of(&f.evaluate(&t).selection), current.clone(), "draw {}", i);
            }
        }
        if let Some(upper) = m.upper {
            prop_assert!(m.lower <= upper);
            let mut t = state.clone();
            for &(a, v) in &m.perturbation {
                prop_assert!((v - state.base[a]).abs() <= upper + 1e-15);
                t.base[a] = v;
            }
            let after = Outcome::of(&f.evaluate(&t).selection);
            prop_assert_ne!(after.clone(), current);
            prop_assert_eq!(Some(after), m.flips_to);
        }
    }

    /// Every extraction function gives scores in [0, 1], equal scores to equal ranks and strictly
    /// greater scores to strictly stronger arguments (for orders of up to 64 ids, the parser's limit).
    #[test]
    fn extraction_respects_the_order(
        rels in vec(0..3u8, 0..64),
        lo in 0.0..0.5f64,
        hi in 0.5..=1.0f64,
        a in 0.01..5.0f64,
        gap in 0.01..5.0f64,
    ) {
        let mut text = id(0);
        for (i, r) in rels.iter().enumerate() {
            text.push_str([" = ", " > ", " >> "][*r as usize]);
            text.push_str(&id(i + 1));
        }
        let order = PreferenceOrder::parse(&text).expect("valid order");
        prop_assert_eq!(order.to_string(), text.clone());
        let functions = [
            Extraction::FromRank,
            Extraction::FromRankEdged { t_min: lo, t_max: hi },
            Extraction::default(),
            Extraction::FromRankEdgedAB { a, b: a + gap },
            Extraction::Linear,
            Extraction::Inverse,
            Extraction::InverseQuadratic,
            Extraction::InverseCubic,
            Extraction::Tanh,
            Extraction::Sigmoid,
        ];
        for fun in functions {
            let scores = order.base_scores(fun);
            for (i, x) in order.items.iter().enumerate() {
                let sx = scores[i].1;
                prop_assert!((0.0..=1.0).contains(&sx), "{} {}", fun, sx);
                for (j, y) in order.items.iter().enumerate() {
                    let sy = scores[j].1;
                    if x.rank == y.rank {
                        prop_assert_eq!(sx, sy);
                    } else if x.rank < y.rank && order.total() > 1 {
                        prop_assert!(sx > sy, "{}: rank {} {} vs rank {} {}", fun, x.rank, sx, y.rank, sy);
                    }
                }
            }
        }
    }
}

/// The frailty template with Example 1's state (CG4, CG5, CR3 active; the caregiver for repeating,
/// the care recipient against, as in the README quick start).
fn example_1() -> (MupFramework, State) {
    let f = builtin_frameworks()
        .into_iter()
        .find(|s| s.id == "frailty-repeat")
        .expect("built-in framework")
        .compile()
        .expect("valid template");
    let q = f.qbaf();
    let explicit = q
        .ids()
        .iter()
        .map(|id| ["CG4", "CG5", "CR3"].contains(&id.as_str()))
        .collect();
    let mut profile = Profile::new(f.users().to_vec(), 2);
    let user = |u: &str| f.users().iter().position(|x| x == u).expect("user");
    profile.set(user("caregiver"), 0, Sign::Plus);
    profile.set(user("caregiver"), 1, Sign::Minus);
    profile.set(user("care_recipient"), 0, Sign::Minus);
    profile.set(user("care_recipient"), 1, Sign::Plus);
    let state = State {
        explicit,
        base: q.base_scores().to_vec(),
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    };
    (f, state)
}

/// Example 1 with T2-T5 unknown: any one of them brings in the risk of falling (T1) and with it
/// "do not repeat"; only all four absent leaves "repeat". Printed for the issue's closing note
/// (`cargo test --test integration unknowns::example_1 -- --nocapture`).
#[test]
fn example_1_with_t2_to_t5_unknown() {
    let (f, state) = example_1();
    let q = f.qbaf();
    let ids = ["T2", "T3", "T4", "T5"];
    let unknown: Vec<usize> = ids.iter().map(|i| q.index_of(i).expect("id")).collect();
    let c = unknown::completions(&f, &state, &unknown, None, 20).expect("analysable");
    let name = |o: &Outcome| match o {
        Outcome::Selected(k) => f.option_ids()[*k].to_string(),
        Outcome::Tie(_) => "tie".into(),
    };
    println!("determined: {}", c.determined);
    for o in &c.outcomes {
        println!(
            "outcome {}: {} of 16 completions",
            name(&o.outcome),
            o.completions
        );
    }
    let relevant: Vec<&str> = c.relevant.iter().map(|&a| q.id(a).as_str()).collect();
    println!("relevant: {relevant:?}");
    let next = unknown::next(&f, &c);
    for k in &next {
        println!(
            "next {}: P(determined) {:.3}, expected outcomes {:.3}: {}",
            q.id(k.argument),
            k.p_determined,
            k.expected_outcomes,
            k.sentence
        );
    }
    let e = f.evaluate(&state);
    let m = robustness::margin(&f, &state, &e, None);
    println!(
        "selected (unknowns inactive): {:?}; margin lower {:.6}, upper {:?}; {}",
        e.decision.selected, m.lower, m.upper, m.sentence
    );

    assert!(!c.determined);
    let got: Vec<(String, u64)> = c
        .outcomes
        .iter()
        .map(|o| (name(&o.outcome), o.completions))
        .collect();
    assert_eq!(got, [("not_r".to_string(), 15), ("r".to_string(), 1)]);
    assert_eq!(relevant, ids);
    // Each observation settles it only when it holds: P = 1/2 without priors, and otherwise both
    // outcomes stay possible (1/2·1 + 1/2·2 = 1.5 expected).
    assert_eq!(next.len(), 4);
    for k in &next {
        assert!((k.p_determined - 0.5).abs() < 1e-12);
        assert!((k.expected_outcomes - 1.5).abs() < 1e-12);
    }
    assert_eq!(
        next[1].sentence,
        "Whether \"Lost balance in the SPPB standing-balance test\" holds settles it only if it \
         does: the robot would then choose \"Do not repeat the test\"; if not, 2 outcomes stay possible."
    );
    assert_eq!(e.decision.selected.as_deref(), Some("r"));
    assert!(m.lower > 0.0 && m.upper.is_some_and(|u| u >= m.lower));
}

/// `POST /v1/evaluate` with `unknown`, `next` and `robustness` on a real server: the answer (and a
/// 422 naming the field) conform to the committed OpenAPI document.
#[tokio::test]
async fn evaluate_with_unknowns_over_http() {
    use mupqbaf::http::{AppState, Config};
    let dir = tempfile::tempdir().expect("temporary directory");
    let state = AppState::open(Config {
        database: dir.path().join("unknowns.db"),
        ..Config::default()
    })
    .await
    .expect("database opens");
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("a port");
    let base = format!("http://{}", listener.local_addr().expect("address"));
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(mupqbaf::http::serve(listener, state, async {
        let _ = rx.await;
    }));
    let client = reqwest::Client::new();
    let post = |body: serde_json::Value| {
        let client = client.clone();
        let url = format!("{base}/v1/evaluate");
        async move {
            let r = client.post(url).json(&body).send().await.expect("answer");
            let status = r.status().as_u16();
            let ct = r
                .headers()
                .get("content-type")
                .and_then(|v| v.to_str().ok())
                .unwrap_or("")
                .to_string();
            let text = r.text().await.expect("body");
            crate::support::openapi::assert_conforms("POST", "/v1/evaluate", status, &ct, &text);
            let body: serde_json::Value = serde_json::from_str(&text).expect("JSON");
            (status, body)
        }
    };
    let mut body: serde_json::Value =
        serde_json::from_str(include_str!("../examples/evaluate-example1.json")).expect("example");
    body["unknown"] = serde_json::json!(["T3"]);
    body["p_active"] = serde_json::json!([0.25]);
    body["next"] = serde_json::json!(true);
    body["robustness"] = serde_json::json!(true);
    let (status, r) = post(body.clone()).await;
    assert_eq!(status, 200, "{r}");
    assert_eq!(r["determined"], false);
    assert_eq!(r["relevant"], serde_json::json!(["T3"]));
    assert_eq!(r["next"][0]["argument"], "T3");
    assert!((r["outcomes"][0]["probability"].as_f64().expect("p") - 0.75).abs() < 1e-12);
    assert!(r["margin"]["lower"].as_f64().is_some());
    body["unknown"] = serde_json::json!(["T3", "nope"]);
    body["p_active"] = serde_json::json!([0.25, 0.5]);
    let (status, p) = post(body).await;
    assert_eq!(status, 422);
    assert_eq!(p["field"], "unknown[1]");
    let _ = tx.send(());
    task.await.expect("server task").expect("clean shutdown");
}
