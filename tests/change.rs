//! Change explanations checked against their definitions by brute force: on thousands of small
//! random pairs (G, G′), every subset of all the arguments (not only the candidates) is evaluated,
//! and the reported minimal sufficient, counterfactual and necessary sets must be exactly the
//! minimal sets of the definitions; explanations other than ∅ exist exactly when the order changed.
//! Then one reading of a change on every path: two evaluate bodies, a session's change (what-if,
//! and the event explanation's replay of the logged change) and the core give the same sets.

use std::collections::BTreeSet;

use mupqbaf::api::change::{
    ChangeExplanationView, ChangeRequest, evaluate_change, explain_sessions, explain_what_if,
};
use mupqbaf::api::framework::FrameworkSpec;
use mupqbaf::api::session::{ChangeSet, resolve_patch};
use mupqbaf::app::session::Session;
use mupqbaf::explain::change::{
    ChangeProblem, Side, explain_change, explain_change_until, order, semantics_strengths,
};
use mupqbaf::qbaf::{RelationKind, SemanticsKind};
use proptest::prelude::*;
use serde_json::{Value, json};

/// Up to 6 arguments; 0 and 1 are the topics (present on both sides). Relations go from a higher
/// index to a lower one, so both sides and every reversal are acyclic (one exact pass each).
fn side(n: usize) -> impl Strategy<Value = Side> {
    let present = proptest::collection::vec(any::<bool>(), n);
    // Few distinct base scores, so ties (the Equal of the order) happen too.
    let base = proptest::collection::vec(prop_oneof![Just(0.25), Just(0.5), Just(0.75)], n);
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|f| (0..f).map(move |t| (f, t))).collect();
    let kinds = proptest::collection::vec(0u8..3, pairs.len());
    (present, base, kinds).prop_map(move |(mut present, base, kinds)| {
        present[0] = true;
        present[1] = true;
        let relations = pairs
            .iter()
            .zip(kinds)
            .filter_map(|(&(f, t), k)| match k {
                1 => Some((RelationKind::Attack, f, t)),
                2 => Some((RelationKind::Support, f, t)),
                _ => None,
            })
            .collect();
        Side {
            present,
            base,
            relations,
        }
    })
}

fn problem() -> impl Strategy<Value = ChangeProblem> {
    (2usize..=6).prop_flat_map(|n| {
        (side(n), side(n)).prop_map(|(before, after)| ChangeProblem {
            before,
            after,
            topics: vec![0, 1],
        })
    })
}

fn members(mask: usize, n: usize) -> Vec<usize> {
    (0..n).filter(|&i| mask >> i & 1 == 1).collect()
}

/// The minimal masks satisfying `p` (over all 2^n subsets), as sorted argument lists.
fn minimal(p: &[bool], n: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = (0..p.len())
        .filter(|&m| p[m] && !(0..p.len()).any(|s| s != m && s & m == s && p[s]))
        .map(|m| members(m, n))
        .collect();
    out.sort_by_key(|s| (s.len(), s.clone()));
    out
}

fn sorted(mut sets: Vec<Vec<usize>>) -> Vec<Vec<usize>> {
    sets.sort_by_key(|s| (s.len(), s.clone()));
    sets
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn reported_sets_are_exactly_the_minimal_sets_of_the_definitions(p in problem()) {
        let strengths = semantics_strengths(SemanticsKind::QuadraticEnergy);
        let n = p.before.present.len();
        let size = 1usize << n;
        let full = size - 1;
        let g = order(&strengths(&p.before, &p.topics));
        let changed = g != order(&strengths(&p.after, &p.topics));
        let restored: Vec<bool> = (0..size)
            .map(|m| {
                let set: Vec<bool> = (0..n).map(|i| m >> i & 1 == 1).collect();
                order(&strengths(&p.reversal(&set), &p.topics)) == g
            })
            .collect();
        let e = explain_change(&p, &strengths);
        prop_assert_eq!(e.changed, changed);
        prop_assert!(e.coverage.exact);
        if !changed {
            // Only ∅ is an explanation when nothing changed.
            prop_assert_eq!(&e.sufficient, &vec![Vec::<usize>::new()]);
            prop_assert_eq!(&e.counterfactual, &vec![Vec::<usize>::new()]);
            prop_assert_eq!(e.necessary, Some(vec![Vec::<usize>::new()]));
            return Ok(());
        }
        let sufficient: Vec<bool> = (0..size).map(|m| !restored[full ^ m]).collect();
        let counterfactual: Vec<bool> = (0..size).map(|m| sufficient[m] && restored[m]).collect();
        let necessary: Vec<bool> = (0..size)
            .map(|m| {
                sufficient[m]
                    && !(1..size).any(|s| s & m == 0 && sufficient[s])
            })
            .collect();
        prop_assert_eq!(sorted(e.sufficient.clone()), minimal(&sufficient, n));
        prop_assert_eq!(sorted(e.counterfactual.clone()), minimal(&counterfactual, n));
        prop_assert_eq!(e.necessary.clone().map(sorted), Some(minimal(&necessary, n)));
        // The paper's existence result: with an inconsistency, explanations (other than ∅) exist.
        prop_assert!(!e.sufficient.is_empty() && !e.sufficient.contains(&Vec::new()));
        prop_assert!(!e.counterfactual.is_empty());
        prop_assert!(!e.necessary.unwrap_or_default().is_empty());
        // Every minimal set is made of candidates.
        for s in e.sufficient.iter().chain(&e.counterfactual) {
            prop_assert!(s.iter().all(|a| e.candidates.contains(a)));
        }
    }

    #[test]
    fn a_cut_search_finds_every_minimal_set_up_to_its_size(p in problem(), budget in 0usize..12) {
        let strengths = semantics_strengths(SemanticsKind::QuadraticEnergy);
        let exact = explain_change(&p, &strengths);
        // A budget of `budget` reversals (the time budget's stand-in: it stops at a known place).
        let mut left = budget;
        let cut = explain_change_until(&p, &strengths, || {
            let spent = left == 0;
            left = left.saturating_sub(1);
            spent
        });
        if !exact.changed {
            return Ok(());
        }
        prop_assert!(cut.coverage.evaluated <= budget + cut.counterfactual.len());
        if cut.coverage.exact {
            prop_assert_eq!(&cut.sufficient, &exact.sufficient);
            prop_assert_eq!(&cut.counterfactual, &exact.counterfactual);
            prop_assert_eq!(&cut.necessary, &exact.necessary);
            return Ok(());
        }
        let upto = |sets: &[Vec<usize>], size: usize| -> Vec<Vec<usize>> {
            sets.iter().filter(|s| s.len() <= size).cloned().collect()
        };
        let m = cut.coverage.max_size;
        prop_assert_eq!(upto(&cut.sufficient, m), upto(&exact.sufficient, m));
        prop_assert_eq!(upto(&cut.counterfactual, m), upto(&exact.counterfactual, m));
        // Sets of the next size found before the cut are minimal ones too, and nothing larger.
        for s in cut.sufficient.iter().filter(|s| s.len() > m) {
            prop_assert!(s.len() == m + 1 && exact.sufficient.contains(s));
        }
        for s in cut.counterfactual.iter().filter(|s| s.len() > m) {
            prop_assert!(s.len() == m + 1 && exact.counterfactual.contains(s));
        }
        prop_assert_eq!(cut.necessary, None);
    }
}

/// The sets of a change explanation as sets of ids, whatever order a path lists them in.
#[derive(Debug, PartialEq)]
struct Sets {
    order_changed: bool,
    candidates: BTreeSet<String>,
    sufficient: BTreeSet<BTreeSet<String>>,
    counterfactual: BTreeSet<BTreeSet<String>>,
    necessary: Option<BTreeSet<BTreeSet<String>>>,
}

fn sets(v: &ChangeExplanationView) -> Sets {
    let each = |l: &[Vec<String>]| l.iter().map(|s| s.iter().cloned().collect()).collect();
    Sets {
        order_changed: v.order_changed,
        candidates: v.candidates.iter().cloned().collect(),
        sufficient: each(&v.sufficient),
        counterfactual: each(&v.counterfactual),
        necessary: v.necessary.as_deref().map(each),
    }
}

fn ids(list: &[&[&str]]) -> BTreeSet<BTreeSet<String>> {
    list.iter()
        .map(|s| s.iter().map(|a| a.to_string()).collect())
        .collect()
}

/// A MUP-QBAF over options and arguments, each `(id, base score)`, and `(kind, from, to)`
/// relations: the session's framework, and what two evaluate bodies are made of.
#[derive(Clone, Debug)]
struct Case {
    options: Vec<(String, f64)>,
    arguments: Vec<(String, f64)>,
    relations: Vec<(&'static str, String, String)>,
    /// Active arguments and base scores of the arguments, before and after.
    before: (Vec<bool>, Vec<f64>),
    after: (Vec<bool>, Vec<f64>),
}

impl Case {
    fn dto(id: &str, score: f64) -> Value {
        json!({"id": id, "base_score": score, "label": format!("argument {id}")})
    }

    fn template(&self) -> mupqbaf::app::session::Template {
        let spec: FrameworkSpec = serde_json::from_value(json!({
            "id": "change-paths",
            "name": "change paths",
            "options": self.options.iter().map(|(id, s)| Self::dto(id, *s)).collect::<Vec<_>>(),
            "arguments": self.arguments.iter().map(|(id, s)| Self::dto(id, *s)).collect::<Vec<_>>(),
            "relations": self.relations.iter().map(|(k, f, t)| json!({"type": k, "from": f, "to": t})).collect::<Vec<_>>(),
        }))
        .expect("framework spec");
        spec.template().expect("template")
    }

    /// A `POST /v1/evaluate` body of one side: its active arguments and their relations only.
    fn body(&self, (active, base): &(Vec<bool>, Vec<f64>)) -> Value {
        let on = |id: &str| {
            self.options.iter().any(|(o, _)| o == id)
                || self
                    .arguments
                    .iter()
                    .zip(active)
                    .any(|((a, _), &on)| a == id && on)
        };
        let mut arguments: Vec<Value> = self
            .options
            .iter()
            .map(|(id, s)| Self::dto(id, *s))
            .collect();
        for (((id, _), &on), &score) in self.arguments.iter().zip(active).zip(base) {
            if on {
                arguments.push(Self::dto(id, score));
            }
        }
        let relations: Vec<Value> = self
            .relations
            .iter()
            .filter(|(_, f, t)| on(f) && on(t))
            .map(|(k, f, t)| json!({"type": k, "from": f, "to": t}))
            .collect();
        json!({
            "arguments": arguments,
            "relations": relations,
            "options": self.options.iter().map(|(id, _)| id.clone()).collect::<Vec<_>>(),
        })
    }

    /// The change set from `from` to `to`: (de)activations and base scores that differ (`None`
    /// when nothing does).
    fn change_set(
        &self,
        from: &(Vec<bool>, Vec<f64>),
        to: &(Vec<bool>, Vec<f64>),
    ) -> Option<ChangeSet> {
        let pick = |want: bool| -> Vec<String> {
            self.arguments
                .iter()
                .enumerate()
                .filter(|&(i, _)| to.0[i] == want && from.0[i] != want)
                .map(|(_, (id, _))| id.clone())
                .collect()
        };
        let mut c = serde_json::Map::new();
        let (on, off) = (pick(true), pick(false));
        if !on.is_empty() {
            c.insert("activate".into(), json!(on));
        }
        if !off.is_empty() {
            c.insert("deactivate".into(), json!(off));
        }
        let scores: serde_json::Map<String, Value> = self
            .arguments
            .iter()
            .enumerate()
            .filter(|&(i, _)| from.1[i] != to.1[i])
            .map(|(i, (id, _))| (id.clone(), json!(to.1[i])))
            .collect();
        if !scores.is_empty() {
            c.insert("base_scores".into(), Value::Object(scores));
        }
        (!c.is_empty()).then(|| serde_json::from_value(Value::Object(c)).expect("change set"))
    }

    /// Every path's explanation of before → after, named.
    fn paths(&self) -> Vec<(&'static str, ChangeExplanationView)> {
        let req: ChangeRequest = serde_json::from_value(json!({
            "before": self.body(&self.before),
            "after": self.body(&self.after),
        }))
        .expect("change request");
        let evaluate = evaluate_change(&req).expect("POST /v1/evaluate/change");
        let t = self.template();
        let fresh = Session::new(&t);
        let initial = (
            vec![false; self.arguments.len()],
            self.arguments.iter().map(|a| a.1).collect(),
        );
        let before = match self.change_set(&initial, &self.before) {
            Some(c) => {
                resolve_patch(&fresh, &c)
                    .expect("the session's state before")
                    .next
            }
            None => fresh,
        };
        let (what_if, replayed) = match self.change_set(&self.before, &self.after) {
            Some(c) => {
                let resolved = resolve_patch(&before, &c).expect("the change");
                // The event explanation rebuilds version v by applying the logged change.
                let replayed = before.apply(&resolved.change).expect("replay");
                (
                    explain_what_if(&before, &resolved.next),
                    explain_sessions(&before, &replayed),
                )
            }
            None => (
                explain_what_if(&before, &before),
                explain_sessions(&before, &before),
            ),
        };
        vec![
            ("evaluate/change", evaluate),
            ("what-if", what_if),
            ("event explanation", replayed),
        ]
    }
}

/// Issue 20: options o1 (0.8), o2 (0.5), arguments a (0.9), n (0.3); a supports o2 and n, n
/// supports o2; `a` active, then `n` activated (or, from both, withdrawn).
fn issue20(n_before: bool, n_after: bool) -> Case {
    let s = |x: &str| x.to_string();
    Case {
        options: vec![(s("o1"), 0.8), (s("o2"), 0.5)],
        arguments: vec![(s("a"), 0.9), (s("n"), 0.3)],
        relations: vec![
            ("support", s("a"), s("o2")),
            ("support", s("a"), s("n")),
            ("support", s("n"), s("o2")),
        ],
        before: (vec![true, n_before], vec![0.9, 0.3]),
        after: (vec![true, n_after], vec![0.9, 0.3]),
    }
}

#[test]
fn a_new_argument_is_explained_alike_on_every_path() {
    for (path, v) in issue20(false, true).paths() {
        let got = sets(&v);
        assert!(got.order_changed, "{path}");
        assert_eq!(got.sufficient, ids(&[&["n"]]), "{path}: sufficient");
        assert_eq!(got.counterfactual, ids(&[&["n"]]), "{path}: counterfactual");
        assert_eq!(got.necessary, Some(ids(&[&["n"]])), "{path}: necessary");
        assert_eq!(v.before.selected.as_deref(), Some("o1"), "{path}");
        assert_eq!(v.after.selected.as_deref(), Some("o2"), "{path}");
        assert!(v.search.exact && v.search.budget_ms.is_some(), "{path}");
        assert_eq!(
            v.search.subsets_examined,
            Some(2),
            "{path}: only n is a candidate"
        );
    }
}

#[test]
fn a_withdrawn_argument_is_explained_alike_on_every_path() {
    for (path, v) in issue20(true, false).paths() {
        let got = sets(&v);
        assert!(got.order_changed, "{path}");
        assert_eq!(got.sufficient, ids(&[&["a"], &["n"]]), "{path}: sufficient");
        assert_eq!(
            got.counterfactual,
            ids(&[&["a", "n"]]),
            "{path}: counterfactual"
        );
        assert_eq!(
            got.necessary,
            Some(ids(&[&["a", "n"]])),
            "{path}: necessary"
        );
        // The words say what a's part was: its support of n went with n; what-if only tried it.
        let part = if path == "what-if" {
            "\"argument a\" were no longer to support \"argument n\""
        } else {
            "\"argument a\" no longer supports \"argument n\""
        };
        assert!(
            v.counterfactual_sentences[0].contains(part),
            "{path}: {}",
            v.counterfactual_sentences[0]
        );
    }
}

/// Random MUP-QBAFs: 2 options, up to 5 arguments, each with a relation to an option (so every
/// active subset is a valid evaluate body) and random relations to earlier arguments; random
/// activations and base scores before and after.
fn case() -> impl Strategy<Value = Case> {
    let score = || prop_oneof![Just(0.2), Just(0.5), Just(0.7), Just(0.9)];
    (1usize..=5).prop_flat_map(move |m| {
        let options = proptest::collection::vec(score(), 2);
        let base = proptest::collection::vec(score(), m);
        let to_option = proptest::collection::vec((any::<bool>(), 0usize..2), m);
        let pairs = m * m.saturating_sub(1) / 2;
        let among = proptest::collection::vec(0u8..3, pairs);
        let side = || {
            (
                proptest::collection::vec(any::<bool>(), m),
                proptest::collection::vec(
                    prop_oneof![3 => Just(None), 1 => score().prop_map(Some)],
                    m,
                ),
            )
        };
        (options, base, to_option, among, side(), side()).prop_map(
            move |(options, base, to_option, among, (on_b, score_b), (on_a, score_a))| {
                let id = |i: usize| format!("x{i}");
                let options: Vec<(String, f64)> = options
                    .iter()
                    .enumerate()
                    .map(|(i, &s)| (format!("o{i}"), s))
                    .collect();
                let kind = |attack: bool| if attack { "attack" } else { "support" };
                let mut relations = Vec::new();
                for (i, &(attack, o)) in to_option.iter().enumerate() {
                    relations.push((kind(attack), id(i), options[o].0.clone()));
                }
                let mut it = among.iter();
                for f in 0..m {
                    for t in 0..f {
                        match it.next() {
                            Some(1) => relations.push(("attack", id(f), id(t))),
                            Some(2) => relations.push(("support", id(f), id(t))),
                            _ => {}
                        }
                    }
                }
                let scores = |changed: &[Option<f64>]| -> Vec<f64> {
                    base.iter()
                        .zip(changed)
                        .map(|(&b, c)| c.unwrap_or(b))
                        .collect()
                };
                Case {
                    arguments: (0..m).map(|i| (id(i), base[i])).collect(),
                    options,
                    relations,
                    before: (on_b, scores(&score_b)),
                    after: (on_a, scores(&score_a)),
                }
            },
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn every_path_gives_the_same_sets_for_the_same_change(c in case()) {
        let paths = c.paths();
        let first = sets(&paths[0].1);
        for (path, v) in &paths[1..] {
            prop_assert_eq!(&sets(v), &first, "{} against {}", path, paths[0].0);
        }
    }
}
