//! Change explanations (Kampik, Čyras & Ruiz Alarcón, "Change in quantitative bipolar argumentation:
//! sufficient, necessary, and counterfactual explanations", IJAR 164 (2024) 109066): which arguments
//! caused the order of the topic arguments (the options) to change from a QBAF G to its update G′.
//!
//! Both QBAFs live over one set of arguments (the union of their ids): each [`Side`] says which are
//! present, their base scores and their outgoing relations. A side is read as the QBAF of its
//! present arguments: a relation with an end absent on that side is not part of it, so an argument
//! a framework declares but a session has not activated and an argument a request does not list at
//! all are the same thing, and every path (two `POST /v1/evaluate` bodies, a session's event, a
//! what-if) gets the same answer for the same change.
//!
//! # One reading of a change: relations to an argument that exists on one side only
//!
//! The *reversal* of G′ to G on S ([`ChangeProblem::reversal`]) puts every argument of S back as it
//! is in G (present or absent, base score, outgoing attacks and supports) and leaves the others as
//! in G′. An argument's outgoing relations are its own, but only towards arguments G has: reverting
//! `a` replaces its relations *into arguments of G* by G's, and keeps a relation of G′ into an
//! argument that G lacks, which goes only when that argument is reverted (removed). In the other
//! direction, a relation of G into an argument that G′ lacks comes back only when both its ends
//! are reverted. This is the reversal of QBAF-Py (the authors' library, `QBAFramework.reversal`),
//! and the reason for it: a relation into a new argument `n` arrived with `n`, so `n` alone
//! explains it (`a` supports new `n`: the explanation is `{n}`, not `{a, n}`), while undoing the
//! withdrawal of `n` needs both `n` and the support `a` gave it (sufficient `{a}`, `{n}`,
//! counterfactual `{a, n}`).
//!
//! # The search
//!
//! It covers the *candidates* (paper Sec. 5): arguments that reach a topic and whose reversal can
//! change something (presence, base score of a present argument, outgoing relations into arguments
//! present on both sides, or relations into arguments that only G has). Every other argument is a
//! null player, so every minimal explanation is a set of candidates. Reachability is taken over the
//! relations of G and G′ together, because a reversal mixes both.
//!
//! Subsets are visited by increasing size, S together with its complement (sufficiency of S asks
//! about C \ S), under a time budget ([`DEFAULT_BUDGET`]; not a count of subsets): while the budget
//! lasts the search is exact, each subset evaluated once (remembered up to [`MEMO_LIMIT`]
//! candidates) and necessary sets derived; when it runs out, every minimal sufficient and
//! counterfactual set up to [`Coverage::max_size`] has been found, and those of the next size
//! found before it ran out are listed too (every proper subset of theirs was examined, so they are
//! minimal). The loops also stop at the request's interrupt ([`interrupted`]).

use std::time::{Duration, Instant};

pub use super::text::Mood;
use crate::mup::select::TIE_TOLERANCE;
use crate::mup::{DecisionStatus, Evaluation, MupFramework, State, mupcr};
use crate::qbaf::interrupt::interrupted;
use crate::qbaf::{RelationKind, SemanticsKind, SolverOptions, Topology};

/// The time the search for minimal sets may take: exact up to about 18 candidates on ward-sized
/// frameworks, and far inside a 30 s request timeout.
pub const DEFAULT_BUDGET: Duration = Duration::from_secs(2);

/// Up to this many candidates the search remembers each reversal it evaluated (one byte per
/// subset, 4 MiB at 22), so an exact search evaluates every subset once and can list necessary
/// sets; beyond, an exact search could not finish within any budget a request has.
pub const MEMO_LIMIT: usize = 22;

/// One QBAF over the shared arguments `0..n`.
#[derive(Clone, Debug, PartialEq)]
pub struct Side {
    pub present: Vec<bool>,
    /// τ by argument (ignored for absent arguments).
    pub base: Vec<f64>,
    /// `(kind, from, to)`; a relation with an absent end is not part of this side's QBAF.
    pub relations: Vec<(RelationKind, usize, usize)>,
}

impl Side {
    fn len(&self) -> usize {
        self.present.len()
    }

    /// Whether a relation is part of this side's QBAF (both ends present).
    fn live(&self, &(_, f, t): &(RelationKind, usize, usize)) -> bool {
        self.present[f] && self.present[t]
    }

    /// Outgoing relations of each argument that are part of this side's QBAF, sorted.
    fn outgoing(&self) -> Vec<Vec<(usize, RelationKind)>> {
        let mut out = vec![Vec::new(); self.len()];
        for r in self.relations.iter().filter(|r| self.live(r)) {
            out[r.1].push((r.2, r.0));
        }
        for o in &mut out {
            o.sort_by_key(|&(t, k)| (t, k == RelationKind::Support));
        }
        out
    }
}

/// The relation between two topic strengths, equal within MUPCR's tie band ([`TIE_TOLERANCE`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmp {
    Less,
    Equal,
    Greater,
}

/// The order of the topics: one [`Cmp`] per pair (i, j), i < j, in topic order.
pub fn order(strengths: &[f64]) -> Vec<Cmp> {
    let mut out = Vec::with_capacity(strengths.len() * strengths.len().saturating_sub(1) / 2);
    for i in 0..strengths.len() {
        for j in i + 1..strengths.len() {
            let (a, b) = (strengths[i], strengths[j]);
            out.push(if (a - b).abs() <= TIE_TOLERANCE {
                Cmp::Equal
            } else if a < b {
                Cmp::Less
            } else {
                Cmp::Greater
            });
        }
    }
    out
}

/// A change G → G′ and the topics whose order it is about.
#[derive(Clone, Debug)]
pub struct ChangeProblem {
    pub before: Side,
    pub after: Side,
    /// Topic arguments (present in both).
    pub topics: Vec<usize>,
}

impl ChangeProblem {
    /// The reversal of G′ to G on `set` (by argument), read as the module doc says: an argument of
    /// `set` takes G's presence, base score and outgoing relations into arguments of G; a relation
    /// of G′ into an argument G lacks stays; only relations whose ends are both present in the
    /// result are kept.
    pub fn reversal(&self, set: &[bool]) -> Side {
        let (g, h) = (&self.before, &self.after);
        let pick = |a: usize| if set[a] { g } else { h };
        let n = g.len();
        let present: Vec<bool> = (0..n).map(|a| pick(a).present[a]).collect();
        let relations = g
            .relations
            .iter()
            .filter(|r| set[r.1] && g.live(r))
            // A relation of G′ from a reverted argument stays when its target is not in G: it
            // came with that target. Disjoint from G's part, so nothing is counted twice.
            .chain(
                h.relations
                    .iter()
                    .filter(|r| h.live(r) && (!set[r.1] || !g.present[r.2])),
            )
            .filter(|r| present[r.1] && present[r.2])
            .copied()
            .collect();
        Side {
            base: (0..n).map(|a| pick(a).base[a]).collect(),
            present,
            relations,
        }
    }

    /// Arguments that reach a topic over the relations of both sides and whose reversal can change
    /// something: presence, the base score of an argument present on both sides, its relations
    /// into arguments present on both sides, or relations into arguments only G has (which come
    /// back with them). Relations into arguments only G′ has are the new argument's, not theirs.
    pub fn candidates(&self) -> Vec<usize> {
        let (g, h) = (&self.before, &self.after);
        let n = g.len();
        let edges = g
            .relations
            .iter()
            .filter(|r| g.live(r))
            .chain(h.relations.iter().filter(|r| h.live(r)))
            .copied();
        let reach = Topology::from_edges(n, edges).reaching(&self.topics, |_| true);
        let (og, oh) = (g.outgoing(), h.outgoing());
        let both = |t: &usize| g.present[*t] && h.present[*t];
        let into_both = |o: &[(usize, RelationKind)]| -> Vec<(usize, RelationKind)> {
            o.iter().copied().filter(|(t, _)| both(t)).collect()
        };
        (0..n)
            .filter(|&a| reach[a])
            .filter(|&a| {
                g.present[a] != h.present[a]
                    || (g.present[a]
                        && (g.base[a] != h.base[a]
                            || into_both(&og[a]) != into_both(&oh[a])
                            || og[a].iter().any(|(t, _)| !h.present[*t])))
            })
            .collect()
    }
}

/// Topic strengths of a [`Side`] under a gradual semantics: the graph of its present arguments,
/// solved in one pass when acyclic and with RK4 (default settings) when a reversal made a cycle.
pub fn semantics_strengths(kind: SemanticsKind) -> impl Fn(&Side, &[usize]) -> Vec<f64> {
    move |side: &Side, topics: &[usize]| {
        let edges = side.relations.iter().copied().filter(|r| side.live(r));
        let s = Topology::from_edges(side.len(), edges).solve(
            kind,
            &side.base,
            Some(&side.present),
            &SolverOptions::default(),
        );
        topics.iter().map(|&t| s.strengths[t]).collect()
    }
}

/// How far the search went.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// Every subset of the candidates was examined: the sets are all the minimal ones.
    pub exact: bool,
    /// Every subset up to this size was examined (the number of candidates when exact).
    pub max_size: usize,
    /// Reversals evaluated.
    pub evaluated: usize,
    /// Subsets whose sufficiency (and, when sufficient, counterfactuality) was decided, ∅
    /// included: 2^candidates when exact.
    pub examined: u64,
    /// Subsets of size `max_size + 1` examined before the budget ran out (0 when exact); the
    /// minimal sets among them are listed too.
    pub next_size_examined: u64,
}

/// The minimal explanations of a change, as sets of argument indices (each sorted, the sets by
/// size then lexicographically).
#[derive(Clone, Debug, PartialEq)]
pub struct ChangeExplanation {
    /// Whether the order of the topics differs between G and G′ (a strength inconsistency).
    pub changed: bool,
    pub order_before: Vec<Cmp>,
    pub order_after: Vec<Cmp>,
    pub candidates: Vec<usize>,
    pub sufficient: Vec<Vec<usize>>,
    pub counterfactual: Vec<Vec<usize>>,
    /// Topic strengths of the reversal on each counterfactual set (G′ for ∅), in the same order:
    /// what MUPCR would see with that set undone.
    pub undone: Vec<Vec<f64>>,
    /// `None` when the search was not exact (necessary sets need every subset).
    pub necessary: Option<Vec<Vec<usize>>>,
    pub coverage: Coverage,
}

/// The explanation predicates over sets of candidates, given `restored(T)`: whether the reversal
/// on T has the order of G.
///
/// - sufficient (paper Sec. 4, as the issue states it): reverting everything outside S keeps the
///   inconsistency, `!restored(C \ S)`;
/// - counterfactual: sufficient, and reverting S alone restores the order, `restored(S)`;
/// - necessary (paper Sec. 4, the *necessary strength inconsistency explanation*, as its
///   authors' QBAF-Py `isNSIExplanation` implements it): S is sufficient and no non-empty
///   sufficient explanation is disjoint from S.
///
/// With no inconsistency only ∅ is an explanation of each kind. The search takes at most
/// [`DEFAULT_BUDGET`] ([`explain_change_within`] to choose another).
pub fn explain_change(
    problem: &ChangeProblem,
    strengths: impl Fn(&Side, &[usize]) -> Vec<f64>,
) -> ChangeExplanation {
    explain_change_within(problem, strengths, DEFAULT_BUDGET)
}

/// [`explain_change`] within `budget` of wall-clock time, counted from the call.
pub fn explain_change_within(
    problem: &ChangeProblem,
    strengths: impl Fn(&Side, &[usize]) -> Vec<f64>,
    budget: Duration,
) -> ChangeExplanation {
    let deadline = Instant::now().checked_add(budget);
    explain_change_until(problem, strengths, || {
        deadline.is_some_and(|d| Instant::now() >= d)
    })
}

/// [`explain_change`] that stops once `spent()` says the budget is spent; it is asked before each
/// reversal is evaluated (tests pass a count, to stop at a known place).
pub fn explain_change_until(
    problem: &ChangeProblem,
    strengths: impl Fn(&Side, &[usize]) -> Vec<f64>,
    mut spent: impl FnMut() -> bool,
) -> ChangeExplanation {
    let topics = &problem.topics;
    let after_strengths = strengths(&problem.after, topics);
    let order_before = order(&strengths(&problem.before, topics));
    let order_after = order(&after_strengths);
    let changed = order_before != order_after;
    let candidates = problem.candidates();
    let k = candidates.len();
    let n = problem.before.len();
    let none = |coverage: Coverage| ChangeExplanation {
        changed,
        order_before: order_before.clone(),
        order_after: order_after.clone(),
        candidates: candidates.clone(),
        sufficient: vec![Vec::new()],
        counterfactual: vec![Vec::new()],
        undone: vec![after_strengths.clone()],
        necessary: Some(vec![Vec::new()]),
        coverage,
    };
    if !changed {
        return none(Coverage {
            exact: true,
            max_size: k,
            evaluated: 0,
            examined: 0,
            next_size_examined: 0,
        });
    }
    let full: u64 = if k >= 64 { u64::MAX } else { (1u64 << k) - 1 };
    let mut search = Search {
        problem,
        strengths: &strengths,
        candidates: &candidates,
        order_before: &order_before,
        memo: (k <= MEMO_LIMIT).then(|| {
            let mut memo = vec![UNKNOWN; 1usize << k];
            // Reverting every candidate gives G back (the others are null players).
            memo[full as usize] = RESTORED;
            memo
        }),
        set: vec![false; n],
        evaluated: 0,
    };
    let words = k.div_ceil(64).max(1);
    let mut inside = vec![0u64; words];
    let mut outside = vec![0u64; words];
    // Minimal sets found so far, as bit sets over candidate positions.
    let mut suff: Vec<Vec<u64>> = Vec::new();
    let mut cf: Vec<Vec<u64>> = Vec::new();
    let mut undone: Vec<Vec<f64>> = Vec::new();
    // ∅ is never sufficient: reverting every candidate gives G back.
    let mut examined: u64 = 1;
    let mut max_size = 0;
    let mut next_size_examined: u64 = 0;
    let mut cut = false;
    'sizes: for s in 1..=k {
        let mut combo: Vec<usize> = (0..s).collect();
        next_size_examined = 0;
        loop {
            // Asked per subset too: past the middle sizes every reversal is remembered.
            if interrupted() {
                break 'sizes;
            }
            inside.fill(0);
            for &i in &combo {
                inside[i / 64] |= 1 << (i % 64);
            }
            for (w, o) in outside.iter_mut().enumerate() {
                *o = !inside[w] & word_mask(k, w);
            }
            let Some((rest_restored, _)) = search.restored(&outside, &mut spent) else {
                cut = true;
                break 'sizes;
            };
            // Sufficient: reverting everything outside S keeps the order changed.
            if !rest_restored {
                if !has_subset(&suff, &inside) {
                    suff.push(inside.clone());
                }
                if !has_subset(&cf, &inside) {
                    let Some((restored, s)) = search.restored(&inside, &mut spent) else {
                        cut = true;
                        break 'sizes;
                    };
                    if restored {
                        cf.push(inside.clone());
                        undone.push(match s {
                            Some(s) => s,
                            None => search.strengths_of(&inside),
                        });
                    }
                }
            }
            examined = examined.saturating_add(1);
            next_size_examined += 1;
            if !next_combination(&mut combo, k) {
                break;
            }
        }
        max_size = s;
    }
    if interrupted() {
        // Cut short: the caller drops the result (qbaf::interrupt).
        return none(Coverage {
            exact: false,
            max_size,
            evaluated: search.evaluated,
            examined,
            next_size_examined,
        });
    }
    let exact = !cut && max_size == k;
    let necessary = match (&search.memo, exact) {
        (Some(memo), true) => Some(necessary_sets(memo, k)),
        _ => None,
    };
    let evaluated = search.evaluated;
    let ids = |m: &[u64]| -> Vec<usize> {
        (0..k)
            .filter(|&i| m[i / 64] >> (i % 64) & 1 == 1)
            .map(|i| candidates[i])
            .collect()
    };
    ChangeExplanation {
        changed,
        sufficient: suff.iter().map(|m| ids(m)).collect(),
        counterfactual: cf.iter().map(|m| ids(m)).collect(),
        necessary: necessary.map(|l| l.iter().map(|&m| ids(&[m])).collect()),
        undone,
        coverage: Coverage {
            exact,
            max_size,
            evaluated,
            examined,
            next_size_examined: if exact { 0 } else { next_size_examined },
        },
        order_before,
        order_after,
        candidates,
    }
}

/// The bits of word `w` that are candidate positions (of `k`).
fn word_mask(k: usize, w: usize) -> u64 {
    let bits = k.saturating_sub(w * 64);
    if bits >= 64 {
        u64::MAX
    } else {
        (1u64 << bits) - 1
    }
}

/// Whether some set of `found` is a subset of `set` (bit sets over candidate positions).
fn has_subset(found: &[Vec<u64>], set: &[u64]) -> bool {
    found
        .iter()
        .any(|f| f.iter().zip(set).all(|(&a, &b)| a & b == a))
}

const UNKNOWN: u8 = 0;
const NOT_RESTORED: u8 = 1;
const RESTORED: u8 = 2;

/// The reversals of one search: evaluated on demand, remembered by subset when the candidates are
/// few enough ([`MEMO_LIMIT`]).
struct Search<'a, F> {
    problem: &'a ChangeProblem,
    strengths: &'a F,
    candidates: &'a [usize],
    order_before: &'a [Cmp],
    memo: Option<Vec<u8>>,
    /// Scratch: the reversal's set by argument.
    set: Vec<bool>,
    evaluated: usize,
}

impl<F: Fn(&Side, &[usize]) -> Vec<f64>> Search<'_, F> {
    /// The topic strengths of the reversal on `subset` (a bit set over candidate positions).
    fn strengths_of(&mut self, subset: &[u64]) -> Vec<f64> {
        self.set.fill(false);
        for (i, &c) in self.candidates.iter().enumerate() {
            if subset[i / 64] >> (i % 64) & 1 == 1 {
                self.set[c] = true;
            }
        }
        self.evaluated += 1;
        let side = self.problem.reversal(&self.set);
        (self.strengths)(&side, &self.problem.topics)
    }

    /// Whether the reversal on `subset` has G's order, with its topic strengths when it was
    /// evaluated now; `None` when it had to be evaluated and `spent()` said the budget is gone
    /// (or the computation was interrupted).
    fn restored(
        &mut self,
        subset: &[u64],
        spent: &mut impl FnMut() -> bool,
    ) -> Option<(bool, Option<Vec<f64>>)> {
        // The memo exists only for at most MEMO_LIMIT (< 64) candidates: one word.
        let slot = subset[0] as usize;
        if let Some(memo) = &self.memo
            && memo[slot] != UNKNOWN
        {
            return Some((memo[slot] == RESTORED, None));
        }
        if interrupted() || spent() {
            return None;
        }
        let s = self.strengths_of(subset);
        let restored = order(&s) == self.order_before;
        if let Some(memo) = self.memo.as_mut() {
            memo[slot] = if restored { RESTORED } else { NOT_RESTORED };
        }
        Some((restored, Some(s)))
    }
}

/// The minimal necessary sets from a complete memo (every subset's `restored`), as masks sorted
/// by size, then by their candidate positions.
fn necessary_sets(memo: &[u8], k: usize) -> Vec<u64> {
    let full = (1usize << k) - 1;
    let sufficient: Vec<bool> = (0..memo.len())
        .map(|m| memo[full ^ m] == NOT_RESTORED)
        .collect();
    let any_sufficient = subsets_any(&sufficient, k);
    let necessary: Vec<bool> = (0..memo.len())
        .map(|m| sufficient[m] && !any_sufficient[full ^ m])
        .collect();
    let mut out = minimal(&necessary, k);
    out.sort_by_key(|&m| {
        let positions: Vec<u32> = (0..k as u32).filter(|&i| m >> i & 1 == 1).collect();
        (m.count_ones(), positions)
    });
    out
}

/// `out[m]` = some submask of m (m included) satisfies `p` (the subset-sum transform over OR).
fn subsets_any(p: &[bool], k: usize) -> Vec<bool> {
    let mut out = p.to_vec();
    for i in 0..k {
        for m in 0..out.len() {
            if m >> i & 1 == 1 && out[m ^ (1 << i)] {
                out[m] = true;
            }
        }
    }
    out
}

/// Masks satisfying `p` of which no proper submask does.
fn minimal(p: &[bool], k: usize) -> Vec<u64> {
    let any = subsets_any(p, k);
    (0..p.len())
        .filter(|&m| p[m] && (0..k).all(|i| m >> i & 1 == 0 || !any[m ^ (1 << i)]))
        .map(|m| m as u64)
        .collect()
}

/// The next k-combination of 0..n in lexicographic order; false after the last.
fn next_combination(c: &mut [usize], n: usize) -> bool {
    let k = c.len();
    for i in (0..k).rev() {
        if c[i] < n - k + i {
            c[i] += 1;
            for j in i + 1..k {
                c[j] = c[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// One evaluated MUP-QBAF state: G or G′ of a decision change.
#[derive(Clone, Copy)]
pub struct Decided<'a> {
    pub framework: &'a MupFramework,
    pub state: &'a State,
    pub evaluation: &'a Evaluation,
}

/// A decision change G → G′ over the union of both frameworks' arguments (G's in order, then
/// those only G′ has), topics the options of G′ (which the caller checks are G's too).
///
/// A side is the QBAF of its *active* arguments with their base scores. Its relations are the
/// framework's; those with an inactive end are not part of the side ([`Side`]), so a session's
/// declared-but-inactive argument and an argument a request leaves out read the same, and the
/// reversal's rule for relations into arguments of one side only (module doc) decides the rest:
/// "the caregiver's argument" that attacks a newly observed argument is no candidate, while one
/// that supported a withdrawn argument is.
#[derive(Clone, Debug)]
pub struct MupChange {
    pub ids: Vec<String>,
    pub labels: Vec<String>,
    pub owners: Vec<Option<String>>,
    pub problem: ChangeProblem,
    /// Option labels, in option order.
    pub option_labels: Vec<String>,
    /// For an argument that follows its supporters (`any_supporter`, the frailty template's T1)
    /// and was switched on or off only through them: the supporters that did it (by union
    /// index). A reversal is about the QBAF, so a set may name T1 where people think of the
    /// observation behind it; the words name both.
    pub followed: Vec<Vec<usize>>,
}

impl MupChange {
    pub fn new(before: Decided<'_>, after: Decided<'_>) -> Self {
        let mut ids: Vec<String> = before
            .framework
            .qbaf()
            .ids()
            .iter()
            .map(|i| i.to_string())
            .collect();
        for id in after.framework.qbaf().ids() {
            if before.framework.qbaf().index_of(id.as_str()).is_none() {
                ids.push(id.to_string());
            }
        }
        let index: std::collections::HashMap<&str, usize> = ids
            .iter()
            .enumerate()
            .map(|(i, s)| (s.as_str(), i))
            .collect();
        let n = ids.len();
        let side = |d: Decided<'_>| {
            let q = d.framework.qbaf();
            let map: Vec<usize> = q.ids().iter().map(|i| index[i.as_str()]).collect();
            let mut present = vec![false; n];
            let mut base = vec![0.0; n];
            for (a, &u) in map.iter().enumerate() {
                present[u] = d.evaluation.active[a];
                base[u] = d.state.base[a];
            }
            let relations = q
                .relations()
                .iter()
                .map(|r| (r.kind, map[r.from], map[r.to]))
                .collect();
            Side {
                present,
                base,
                relations,
            }
        };
        let info = |u: usize| {
            let id = ids[u].as_str();
            let find = |f: &MupFramework| f.qbaf().index_of(id).map(|a| f.info(a).clone());
            find(after.framework)
                .or_else(|| find(before.framework))
                .unwrap_or_default()
        };
        let labels = (0..n)
            .map(|u| info(u).label.unwrap_or_else(|| ids[u].clone()))
            .collect();
        let owners = (0..n).map(|u| info(u).owner).collect();
        // Derived arguments that came (went) without being activated (deactivated) explicitly:
        // the active supporters in G′ (in G) that carried them.
        let mut followed = vec![Vec::new(); n];
        let carried = |d: Decided<'_>, u: usize| -> Option<Vec<usize>> {
            let f = d.framework;
            let a = f.qbaf().index_of(ids[u].as_str())?;
            if !d.evaluation.active[a] || d.state.explicit.get(a).copied().unwrap_or(false) {
                return None;
            }
            let by = crate::mup::activation::kept_active_by(f, &d.evaluation.active, a);
            let by: Vec<usize> = by
                .into_iter()
                .map(|b| index[f.qbaf().ids()[b].as_str()])
                .collect();
            (!by.is_empty()).then_some(by)
        };
        let (g, h) = (side(before), side(after));
        for (u, slot) in followed.iter_mut().enumerate() {
            let by = match (g.present[u], h.present[u]) {
                (false, true) => carried(after, u),
                (true, false) => carried(before, u),
                _ => None,
            };
            if let Some(by) = by {
                // Name the supporters that changed too when there are some (the new observation),
                // else every one that carried it.
                let changed: Vec<usize> = by
                    .iter()
                    .copied()
                    .filter(|&b| g.present[b] != h.present[b])
                    .collect();
                *slot = if changed.is_empty() { by } else { changed };
            }
        }
        let topics: Vec<usize> = after
            .framework
            .option_ids()
            .iter()
            .map(|o| index[*o])
            .collect();
        let option_labels = topics
            .iter()
            .map(|&t| info(t).label.unwrap_or_else(|| ids[t].clone()))
            .collect();
        Self {
            labels,
            owners,
            problem: ChangeProblem {
                before: g,
                after: h,
                topics,
            },
            option_labels,
            followed,
            ids,
        }
    }

    /// How argument `u` changed, for people: `the robot observed "Lost balance"`.
    pub fn what_changed(&self, u: usize) -> String {
        self.what_changed_in(u, Mood::Indicative)
    }

    /// [`Self::what_changed`] in `mood`: hypothetically a clause to follow "if" (`"Lost
    /// balance" were observed`), since what-if tries a change that did not happen.
    pub fn what_changed_in(&self, u: usize, mood: Mood) -> String {
        let (g, h) = (&self.problem.before, &self.problem.after);
        let owner = self.owners[u].as_deref();
        let label = format!("\"{}\"", self.labels[u]);
        let who = || super::text::raised_by(owner).unwrap_or_else(|| "someone".into());
        let observed = owner == Some("task");
        let would = mood == Mood::Hypothetical;
        if !self.followed[u].is_empty() {
            let by = super::text::join(
                &self.followed[u]
                    .iter()
                    .map(|&b| format!("\"{}\"", self.labels[b]))
                    .collect::<Vec<_>>(),
            );
            return match (h.present[u], would) {
                (true, false) => format!("the robot observed {by}, a sign of {label}"),
                (false, false) => {
                    format!("the robot no longer observed {by}, so no longer {label}")
                }
                (true, true) => format!("{by} were observed, a sign of {label}"),
                (false, true) => format!("{by} were no longer observed, so no longer {label}"),
            };
        }
        match (g.present[u], h.present[u]) {
            (false, true) if observed && would => format!("{label} were observed"),
            (false, true) if observed => format!("the robot observed {label}"),
            (false, true) if would => format!("{} were to raise {label}", who()),
            (false, true) => format!("{} raised {label}", who()),
            (true, false) if observed && would => format!("{label} were no longer observed"),
            (true, false) if observed => format!("the robot no longer observed {label}"),
            (true, false) if would => format!("{} were to withdraw {label}", who()),
            (true, false) => format!("{} withdrew {label}", who()),
            _ if g.base[u] != h.base[u] => format!(
                "the weight of {} {} from {:.2} to {:.2}",
                super::text::owned(owner, &self.labels[u]),
                if would { "were to go" } else { "went" },
                g.base[u],
                h.base[u]
            ),
            _ => format!(
                "{} {}",
                super::text::owned(owner, &self.labels[u]),
                self.relations_changed(u, mood)
            ),
        }
    }
}

impl MupChange {
    /// How argument `u`'s relations (present on both sides, the same base score) differ, for
    /// people: `no longer supports "n"`, `now attacks "x" and no longer attacks "y"`;
    /// hypothetically `were to support "n"`, `were no longer to attack "y"`.
    fn relations_changed(&self, u: usize, mood: Mood) -> String {
        let (g, h) = (&self.problem.before, &self.problem.after);
        let (og, oh) = (&g.outgoing()[u], &h.outgoing()[u]);
        let would = mood == Mood::Hypothetical;
        let verb = |k: RelationKind| match (k, would) {
            (RelationKind::Attack, false) => "attacks",
            (RelationKind::Support, false) => "supports",
            (RelationKind::Attack, true) => "attack",
            (RelationKind::Support, true) => "support",
        };
        let (now, no_longer) = if would {
            ("were to", "were no longer to")
        } else {
            ("now", "no longer")
        };
        let mut parts: Vec<String> = oh
            .iter()
            .filter(|r| !og.contains(r))
            .map(|&(t, k)| format!("{now} {} \"{}\"", verb(k), self.labels[t]))
            .collect();
        parts.extend(
            og.iter()
                .filter(|r| !oh.contains(r))
                .map(|&(t, k)| format!("{no_longer} {} \"{}\"", verb(k), self.labels[t])),
        );
        if parts.is_empty() {
            return if would {
                "were to relate differently to the others"
            } else {
                "relates differently to the others"
            }
            .to_string();
        }
        super::text::join(&parts)
    }
}

/// The option MUPCR selects on topic strengths `s` with G′'s preferences and tie policy.
pub fn selects(after: &State, option_ids: &[&str], s: &[f64]) -> Option<usize> {
    let sel = mupcr(s, &after.profile, &after.tie_policy, option_ids);
    sel.selected
        .filter(|_| sel.status == DecisionStatus::Resolved)
}

/// Sentences for a change: one for the change as a whole and one per counterfactual set.
/// `chosen_before`/`chosen_after` are the selected option positions (None for a reported tie),
/// `undone[k]` what MUPCR would select with counterfactual set k undone. `mood` is
/// [`Mood::Hypothetical`] for a change only tried (what-if): "The robot would change its mind if
/// … were observed"; a change that happened (an event, two states compared) is indicative.
pub fn sentences(
    change: &MupChange,
    explanation: &ChangeExplanation,
    chosen_before: Option<usize>,
    chosen_after: Option<usize>,
    undone: &[Option<usize>],
    mood: Mood,
) -> (String, Vec<String>) {
    let option = |k: Option<usize>| match k {
        Some(k) => format!("choose \"{}\"", change.option_labels[k]),
        None => "report a tie".to_string(),
    };
    let reasons = |set: &[usize]| {
        // An observation that a derived argument's clause names already ("observed X, a sign of
        // Y") is not said a second time.
        let named: Vec<usize> = set
            .iter()
            .flat_map(|&u| change.followed[u].iter().copied())
            .collect();
        super::text::join(
            &set.iter()
                .filter(|&&u| !(named.contains(&u) && change.followed[u].is_empty()))
                .map(|&u| change.what_changed_in(u, mood))
                .collect::<Vec<_>>(),
        )
    };
    // Said in `mood`: what happened, or what would happen were the tried change made (then
    // "current" is the state it was tried on).
    let would = mood == Mood::Hypothetical;
    let per: Vec<String> = explanation
        .counterfactual
        .iter()
        .zip(undone)
        .map(|(set, &k)| match (set.is_empty(), would) {
            (true, false) => "Nothing needs undoing: the order did not change.".to_string(),
            (true, true) => "Nothing would need leaving out: the order would not change.".to_string(),
            (false, false) => format!(
                "Without this change ({}), the options would keep their earlier order and the robot would {}.",
                reasons(set),
                option(k)
            ),
            (false, true) => format!(
                "Without this part of the change (if {}), the options would keep their current order and the robot would {}.",
                reasons(set),
                option(k)
            ),
        })
        .collect();
    let decided_same = chosen_before == chosen_after;
    let main = match (explanation.changed, decided_same) {
        (false, true) if would => "Nothing in this change would alter the order of the options or the decision.".to_string(),
        (false, true) => "Nothing that changed altered the order of the options or the decision.".to_string(),
        (false, false) => {
            let (from, to) = (
                option(chosen_before).replacen("choose ", "", 1),
                option(chosen_after).replacen("choose ", "", 1),
            );
            if would {
                format!("The decision would change (from {from} to {to}) although the options would keep their order: the preferences or the tie policy would change.")
            } else {
                format!("The decision changed (from {from} to {to}) although the options kept their order: the preferences or the tie policy changed.")
            }
        }
        (true, same) => match explanation.counterfactual.first().zip(undone.first()) {
            Some((set, &k)) if !set.is_empty() => {
                let that = if set.len() == 1 { "that" } else { "those changes" };
                let still = if k == chosen_before { "still " } else { "" };
                let why = reasons(set);
                let take = option(chosen_after).replacen("choose ", "take ", 1);
                match (same, would) {
                    (true, false) => format!(
                        "The robot still decides to {take}, but the options' order changed because {why}; without {that} the earlier order would return."
                    ),
                    (true, true) => format!(
                        "The robot would still decide to {take}, but the options' order would change if {why}; without {that} the current order would stay."
                    ),
                    (false, false) => {
                        // The robot is the sentence's subject: "because it observed …".
                        let why = why.strip_prefix("the robot ").map_or(why.clone(), |w| format!("it {w}"));
                        format!(
                            "The robot changed its mind because {why}; without {that} it would {still}{}.",
                            option(k)
                        )
                    }
                    (false, true) => format!(
                        "The robot would change its mind and {} if {why}; without {that} it would {still}{}.",
                        option(chosen_after),
                        option(k)
                    ),
                }
            }
            _ if would => "The options' order would change; the search found no single set of changes that explains it.".to_string(),
            _ => "The options' order changed; the search found no single set of changes that explains it.".to_string(),
        },
    };
    (main, per)
}

#[cfg(test)]
mod tests {
    use super::*;
    use RelationKind::{Attack, Support};

    /// QBAF-Py's `basic_model`: σ(a) = τ(a) − Σ attackers + Σ supporters (acyclic only), the
    /// semantics of the paper's running example.
    pub(crate) fn basic(side: &Side, topics: &[usize]) -> Vec<f64> {
        let p = &side.present;
        let edges = side
            .relations
            .iter()
            .copied()
            .filter(|&(_, f, t)| p[f] && p[t]);
        let t = Topology::from_edges(side.len(), edges.clone());
        let mut sigma = vec![0.0; side.len()];
        for &pos in t.order() {
            let a = pos as usize;
            let mut s = side.base[a];
            for (k, f, to) in edges.clone() {
                if to == a {
                    match k {
                        Attack => s -= sigma[f],
                        Support => s += sigma[f],
                    }
                }
            }
            sigma[a] = if p[a] { s } else { 0.0 };
        }
        topics.iter().map(|&t| sigma[t]).collect()
    }

    /// QBAF-Py's tests of the paper's example: G = ({a, b, c}, τ = (2, 1, 5), a attacks c,
    /// a supports b) and G′ adds e (τ 3) attacking c and lowers τ(a) to 1; topics b, c.
    fn paper() -> (Side, Side) {
        let g = Side {
            present: vec![true, true, true, false],
            base: vec![2.0, 1.0, 5.0, 3.0],
            relations: vec![(Attack, 0, 2), (Support, 0, 1)],
        };
        let h = Side {
            present: vec![true, true, true, true],
            base: vec![1.0, 1.0, 5.0, 3.0],
            relations: vec![(Attack, 0, 2), (Attack, 3, 2), (Support, 0, 1)],
        };
        (g, h)
    }

    #[test]
    fn the_papers_example_g_to_g_prime() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: g,
            after: h,
            topics: vec![1, 2],
        };
        let e = explain_change(&p, basic);
        // b = c = 3 in G; b = 2 > c = 1 in G′.
        assert_eq!(
            (e.order_before.clone(), e.order_after.clone()),
            (vec![Cmp::Equal], vec![Cmp::Greater])
        );
        assert_eq!(e.candidates, vec![0, 3]);
        assert_eq!(e.sufficient, vec![vec![0], vec![3]]);
        assert_eq!(e.counterfactual, vec![vec![0, 3]]);
        assert_eq!(e.necessary, Some(vec![vec![0, 3]]));
    }

    #[test]
    fn the_papers_example_g_prime_to_g() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: h,
            after: g,
            topics: vec![1, 2],
        };
        let e = explain_change(&p, basic);
        assert_eq!(e.sufficient, vec![vec![3]]);
        assert_eq!(e.counterfactual, vec![vec![3]]);
        assert_eq!(e.necessary, Some(vec![vec![3]]));
    }

    #[test]
    fn no_inconsistency_has_only_the_empty_explanation() {
        let (g, _) = paper();
        let p = ChangeProblem {
            before: g.clone(),
            after: g,
            topics: vec![1, 2],
        };
        let e = explain_change(&p, basic);
        assert!(!e.changed);
        assert_eq!(e.sufficient, vec![Vec::<usize>::new()]);
        assert_eq!(e.counterfactual, vec![Vec::<usize>::new()]);
    }

    #[test]
    fn reversal_on_everything_is_g_and_on_nothing_g_prime() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: g.clone(),
            after: h.clone(),
            topics: vec![1, 2],
        };
        let all = p.reversal(&[true; 4]);
        assert_eq!((all.present, all.base), (g.present, g.base));
        let none = p.reversal(&[false; 4]);
        assert_eq!(
            (none.present, none.base, none.relations),
            (h.present, h.base, h.relations)
        );
    }

    /// Issue 20's example: options o1 (0.8), o2 (0.5), a (0.9), n (0.3); a supports o2 and n, n
    /// supports o2; indices o1, o2, a, n. `with_n` is whether n is present; `declared` whether the
    /// side lists a→n and n→o2 even without n (a session's framework declares them; a request
    /// body without n does not).
    fn issue20(with_n: bool, declared: bool) -> Side {
        let mut relations = vec![(Support, 2, 1)];
        if with_n || declared {
            relations.extend([(Support, 2, 3), (Support, 3, 1)]);
        }
        Side {
            present: vec![true, true, true, with_n],
            base: vec![0.8, 0.5, 0.9, 0.3],
            relations,
        }
    }

    #[test]
    fn a_new_argument_explains_the_relations_into_it_and_its_withdrawal_needs_both_ends() {
        let qe = semantics_strengths(SemanticsKind::QuadraticEnergy);
        for declared in [false, true] {
            // Added: σ(o2) 0.72 → 0.85 against o1's 0.8. Reverting a alone changes nothing (its
            // support of n came with n), so only n explains it, as QBAF-Py answers.
            let added = ChangeProblem {
                before: issue20(false, declared),
                after: issue20(true, declared),
                topics: vec![0, 1],
            };
            let e = explain_change(&added, &qe);
            assert!(e.changed);
            assert_eq!(e.candidates, vec![3], "declared {declared}");
            assert_eq!(e.sufficient, vec![vec![3]]);
            assert_eq!(e.counterfactual, vec![vec![3]]);
            assert_eq!(e.necessary, Some(vec![vec![3]]));
            // Withdrawn: n back without a's support leaves σ(o2) at 0.795 < 0.8, so either end
            // alone keeps the change and only both undo it (QBAF-Py's answer).
            let withdrawn = ChangeProblem {
                before: issue20(true, declared),
                after: issue20(false, declared),
                topics: vec![0, 1],
            };
            let e = explain_change(&withdrawn, &qe);
            assert_eq!(e.candidates, vec![2, 3], "declared {declared}");
            assert_eq!(e.sufficient, vec![vec![2], vec![3]]);
            assert_eq!(e.counterfactual, vec![vec![2, 3]]);
            assert_eq!(e.necessary, Some(vec![vec![2, 3]]));
            assert_eq!(e.coverage.examined, 4);
        }
    }

    #[test]
    fn a_relation_into_an_argument_of_one_side_follows_that_argument() {
        let (g, h) = (issue20(false, true), issue20(true, true));
        let added = ChangeProblem {
            before: g.clone(),
            after: h.clone(),
            topics: vec![0, 1],
        };
        // Reverting a keeps a→n (n is not in G); reverting n drops both of n's relations.
        let on_a = added.reversal(&[false, false, true, false]);
        assert_eq!(
            on_a.relations,
            vec![(Support, 2, 1), (Support, 2, 3), (Support, 3, 1)]
        );
        let on_n = added.reversal(&[false, false, false, true]);
        assert_eq!(
            (on_n.present[3], on_n.relations),
            (false, vec![(Support, 2, 1)])
        );
        let withdrawn = ChangeProblem {
            before: h,
            after: g,
            topics: vec![0, 1],
        };
        // n reverted alone comes back with its own support of o2 but not a's support of it.
        let on_n = withdrawn.reversal(&[false, false, false, true]);
        assert_eq!(on_n.relations, vec![(Support, 3, 1), (Support, 2, 1)]);
        let both = withdrawn.reversal(&[false, false, true, true]);
        assert_eq!(both.relations.len(), 3);
    }

    #[test]
    fn a_spent_budget_reports_what_it_covered() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: g,
            after: h,
            topics: vec![1, 2],
        };
        // Size 1 takes two reversals: on {3} (= C \ {0}: not restored, so {0} is sufficient)
        // and on {0} (is {0} counterfactual? no); {3}'s are remembered. Size 2 needs the
        // reversal on ∅, which the budget refuses.
        let mut left = 2;
        let e = explain_change_until(&p, basic, || {
            left -= 1;
            left < 0
        });
        assert!(!e.coverage.exact);
        assert_eq!(e.coverage.max_size, 1);
        assert_eq!(e.sufficient, vec![vec![0], vec![3]]);
        assert!(e.counterfactual.is_empty());
        assert_eq!(e.necessary, None);
        let e = explain_change_until(&p, basic, || false);
        assert!(e.coverage.exact);
        assert_eq!(
            (
                e.coverage.max_size,
                e.coverage.examined,
                e.coverage.next_size_examined
            ),
            (2, 4, 0)
        );
        assert_eq!(e.counterfactual, vec![vec![0, 3]]);
        assert_eq!(e.undone.len(), 1);
        // Nothing spent at all: no reversal beyond G and G′, nothing listed but the coverage.
        let e = explain_change_until(&p, basic, || true);
        assert_eq!((e.coverage.evaluated, e.coverage.max_size), (0, 0));
        assert!(e.sufficient.is_empty());
    }

    #[test]
    fn a_time_budget_of_zero_stops_before_any_reversal() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: g,
            after: h,
            topics: vec![1, 2],
        };
        let e = explain_change_within(&p, basic, Duration::ZERO);
        assert_eq!((e.coverage.exact, e.coverage.evaluated), (false, 0));
        let e = explain_change_within(&p, basic, Duration::from_secs(60));
        assert!(e.coverage.exact);
    }

    #[test]
    fn the_interrupt_stops_the_search() {
        let (g, h) = paper();
        let p = ChangeProblem {
            before: g,
            after: h,
            topics: vec![1, 2],
        };
        let token = crate::qbaf::interrupt::Interrupt::new();
        let seen = std::cell::Cell::new(0);
        let r = token.run(|| {
            explain_change_until(&p, basic, || {
                seen.set(seen.get() + 1);
                token.stop();
                false
            })
        });
        assert!(r.is_err());
        assert_eq!(seen.get(), 1, "no reversal is asked for after the stop");
    }

    #[test]
    fn combinations_in_lexicographic_order() {
        let mut c = vec![0, 1];
        let mut seen = vec![c.clone()];
        while next_combination(&mut c, 4) {
            seen.push(c.clone());
        }
        assert_eq!(seen.len(), 6);
        assert_eq!(seen.last(), Some(&vec![2, 3]));
    }

    /// Example 1 in small: options r and not_r, the caregiver's CG5 (for r, against not_r) and
    /// the robot's observation T3 (τ 0.9, against r, for not_r); the caregiver wants either.
    /// Before, CG5 alone (r chosen); after, T3 observed too (not_r chosen) and, with `weight`,
    /// CG5 at τ 0.2.
    fn lost_balance(weight: bool) -> (MupChange, ChangeExplanation, Vec<Option<usize>>) {
        use crate::mup::{ArgumentInfo, Profile, Sign, TiePolicy};
        let q = crate::qbaf::Qbaf::of(
            &["r", "not_r", "CG5", "T3"],
            &[
                (Support, "CG5", "r"),
                (Attack, "CG5", "not_r"),
                (Attack, "T3", "r"),
                (Support, "T3", "not_r"),
            ],
        );
        let info = |label: &str, owner: &str| ArgumentInfo {
            label: Some(label.to_string()),
            owner: Some(owner.to_string()),
            ..ArgumentInfo::default()
        };
        let f = MupFramework::new(
            q,
            vec![0, 1],
            vec![
                info("Repeat the test", "option"),
                info("Do not repeat the test", "option"),
                info("Allow retaking tests", "caregiver"),
                info("Lost balance", "task"),
            ],
            vec!["caregiver".to_string()],
        )
        .unwrap();
        let mut profile = Profile::new(vec!["caregiver".to_string()], 2);
        profile.set(0, 0, Sign::Plus);
        profile.set(0, 1, Sign::Plus);
        let before = State {
            explicit: vec![false, false, true, false],
            base: vec![0.5, 0.5, 0.5, 0.9],
            profile,
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        };
        let mut after = before.clone();
        after.explicit[3] = true;
        if weight {
            after.base[2] = 0.2;
        }
        let (eb, ea) = (f.evaluate(&before), f.evaluate(&after));
        let d = |state, evaluation| Decided {
            framework: &f,
            state,
            evaluation,
        };
        let change = MupChange::new(d(&before, &eb), d(&after, &ea));
        let e = explain_change(
            &change.problem,
            semantics_strengths(SemanticsKind::QuadraticEnergy),
        );
        let undone = e
            .undone
            .iter()
            .map(|s| selects(&after, &["r", "not_r"], s))
            .collect();
        (change, e, undone)
    }

    #[test]
    fn a_change_that_happened_is_told_in_the_indicative() {
        let (change, e, undone) = lost_balance(false);
        assert_eq!(e.counterfactual, vec![vec![3]]);
        let (main, per) = sentences(&change, &e, Some(0), Some(1), &undone, Mood::Indicative);
        assert_eq!(
            main,
            "The robot changed its mind because it observed \"Lost balance\"; without that it would still choose \"Repeat the test\"."
        );
        assert_eq!(
            per,
            vec![
                "Without this change (the robot observed \"Lost balance\"), the options would keep their earlier order and the robot would choose \"Repeat the test\"."
            ]
        );
        let (change, _, _) = lost_balance(true);
        assert_eq!(
            change.what_changed(2),
            "the weight of the caregiver's \"Allow retaking tests\" went from 0.50 to 0.20"
        );
    }

    #[test]
    fn a_change_only_tried_is_told_in_the_conditional() {
        let (change, e, undone) = lost_balance(false);
        let (main, per) = sentences(&change, &e, Some(0), Some(1), &undone, Mood::Hypothetical);
        assert_eq!(
            main,
            "The robot would change its mind and choose \"Do not repeat the test\" if \"Lost balance\" were observed; without that it would still choose \"Repeat the test\"."
        );
        assert_eq!(
            per,
            vec![
                "Without this part of the change (if \"Lost balance\" were observed), the options would keep their current order and the robot would choose \"Repeat the test\"."
            ]
        );
        let (change, _, _) = lost_balance(true);
        assert_eq!(
            change.what_changed_in(2, Mood::Hypothetical),
            "the weight of the caregiver's \"Allow retaking tests\" were to go from 0.50 to 0.20"
        );
        // Nothing that changed the order: no past tense either.
        let (main, _) = sentences(
            &change,
            &ChangeExplanation {
                changed: false,
                ..e.clone()
            },
            Some(0),
            Some(0),
            &[],
            Mood::Hypothetical,
        );
        assert_eq!(
            main,
            "Nothing in this change would alter the order of the options or the decision."
        );
    }
}
