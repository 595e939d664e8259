//! Exact enumeration of activation patterns (SPEC §7 "Combinations").
//!
//! Every pattern of the free arguments is evaluated, in Gray-code order: consecutive patterns differ
//! in one free argument, and toggling it can only change the activation and strength of what it
//! reaches, so only its descendants are recomputed, in topological order. Inactive arguments get
//! σ = 0, which every semantics treats as absent (see [`Topology::pass`]), so a pattern is evaluated
//! without rebuilding the graph. The Gray-code sequence is split into chunks, each starting from a
//! fully evaluated pattern, and the chunks run in parallel (rayon). Each recomputed strength uses the
//! same formula on the same inputs as a full pass, so the strengths, and hence the counts, are
//! exactly those of evaluating every pattern from scratch ([`per_pattern`]).
//!
//! When the free arguments split into independent groups, the factored enumeration
//! (`factored.rs`) is used instead; [`Method`] chooses explicitly.

use rayon::prelude::*;

use super::Progress;
use super::factored::Factored;
use crate::mup::select::TIE_TOLERANCE;
use crate::mup::{DecisionStatus, MupFramework, State, activation, mupcr};
use crate::qbaf::Topology;
use crate::qbaf::interrupt::{self, interrupted};
use crate::qbaf::semantics::Semantics;
use crate::with_semantics;

/// One enumeration: which arguments are free, which are removed and which to condition on, all as
/// argument indices of the framework.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Enumeration {
    /// The free arguments (neither options nor `any_supporter` arguments); `2^free.len()` patterns.
    pub free: Vec<usize>,
    /// `removed[a]`: argument a is taken out of the framework with its relations (missing = kept).
    pub removed: Vec<bool>,
    /// Arguments whose (effective) activation splits the statistics.
    pub conditions: Vec<usize>,
}

impl Enumeration {
    /// The number of patterns, `None` beyond `u64`.
    pub fn patterns(&self) -> Option<u64> {
        1u64.checked_shl(u32::try_from(self.free.len()).ok()?)
    }

    fn is_removed(&self, a: usize) -> bool {
        self.removed.get(a).copied().unwrap_or(false)
    }
}

/// Outcome counts and the distribution of d = σ(o₁) − σ(o₂) over a set of patterns.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    /// Patterns counted.
    pub patterns: u64,
    /// `counts[k]`: patterns where MUPCR selected option k alone; the last entry counts ties.
    pub counts: Vec<u64>,
    // Sums of (d − shift) and its square: shifting by a typical d keeps the variance from
    // cancelling catastrophically.
    shift: f64,
    sum: f64,
    sum_sq: f64,
}

impl Tally {
    pub(super) fn new(options: usize, shift: f64) -> Self {
        Self {
            patterns: 0,
            counts: vec![0; options + 1],
            shift,
            sum: 0.0,
            sum_sq: 0.0,
        }
    }

    #[inline]
    fn add(&mut self, outcome: usize, shifted: f64) {
        self.patterns += 1;
        self.counts[outcome] += 1;
        self.sum += shifted;
        self.sum_sq += shifted * shifted;
    }

    /// `weight` patterns with the same outcome and difference.
    #[inline]
    pub(super) fn add_weighted(&mut self, outcome: usize, shifted: f64, weight: u64) {
        self.patterns += weight;
        self.counts[outcome] += weight;
        let w = weight as f64;
        self.sum += w * shifted;
        self.sum_sq += w * shifted * shifted;
    }

    fn merge(&mut self, other: &Tally) {
        self.patterns += other.patterns;
        for (c, o) in self.counts.iter_mut().zip(&other.counts) {
            *c += o;
        }
        self.sum += other.sum;
        self.sum_sq += other.sum_sq;
    }

    /// Patterns that ended in a tie (whatever the tie policy).
    pub fn ties(&self) -> u64 {
        self.counts.last().copied().unwrap_or(0)
    }

    /// Mean of σ(o₁) − σ(o₂); `None` without patterns.
    pub fn mean(&self) -> Option<f64> {
        (self.patterns > 0).then(|| self.shift + self.sum / self.patterns as f64)
    }

    /// Population standard deviation of σ(o₁) − σ(o₂); `None` without patterns.
    pub fn std(&self) -> Option<f64> {
        (self.patterns > 0).then(|| {
            let n = self.patterns as f64;
            let m = self.sum / n;
            (self.sum_sq / n - m * m).max(0.0).sqrt()
        })
    }
}

/// The statistics of one enumeration.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Over every pattern.
    pub all: Tally,
    /// `conditions[i]`: over the patterns where `Enumeration::conditions[i]` is active.
    pub conditions: Vec<Tally>,
    /// Whether the framework has exactly two options, so that the difference statistics mean
    /// σ(o₁) − σ(o₂) (they are 0 otherwise).
    pub two_options: bool,
    /// Whether the factored enumeration was used (else Gray code, or per pattern).
    pub factored: bool,
}

/// Splits the candidate free arguments into those enumerated and those ignored because, once the
/// `removed` arguments are gone, they have no path to any option. `requested` defaults to every
/// argument that is neither an option, nor `any_supporter`, nor removed. Order is kept.
pub fn split_free(
    framework: &MupFramework,
    removed: &[bool],
    requested: Option<&[usize]>,
) -> (Vec<usize>, Vec<usize>) {
    let gone = |a: usize| removed.get(a).copied().unwrap_or(false);
    // Paths of kept arguments to an option (options reach themselves).
    let reach = framework
        .topology()
        .reaching(framework.options(), |a| !gone(a));
    let candidates: Vec<usize> = match requested {
        Some(r) => r.iter().copied().filter(|&a| !gone(a)).collect(),
        None => (0..framework.qbaf().len())
            .filter(|&a| !framework.is_option(a) && !framework.is_derived(a) && !gone(a))
            .collect(),
    };
    candidates.into_iter().partition(|&a| reach[a])
}

/// How a position's activation is decided in every pattern: [`activation::closure_positions`]
/// specialised to an enumeration. What is constant across patterns (options, removed arguments,
/// the session's explicit flags) is folded in once, so a toggled free argument only re-derives its
/// descendants. The specialisation is checked against the closure itself: at every full evaluation
/// in debug builds (`Plan::full`) and at every pattern in the unit tests below.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// Constant: options (on), removed arguments (off), the session's setting for the others.
    Fixed(bool),
    /// Free: the pattern's bit.
    Free(u32),
    /// `any_supporter`: explicitly active, or some supporter active.
    Derived(bool),
}

/// An enumeration compiled against a framework and a state, by topological position.
pub(super) struct Plan<'a> {
    framework: &'a MupFramework,
    pub(super) topo: &'a Topology,
    /// The session's explicit activation and the enumeration's removed arguments, by argument
    /// index, for checking the incremental activation against [`activation::closure`].
    explicit: Vec<bool>,
    removed: Vec<bool>,
    kind: Vec<Kind>,
    pub(super) base: Vec<f64>,
    /// Free position of each internal bit.
    pub(super) free_pos: Vec<u32>,
    /// Positions to recompute when bit b toggles: `aff[aff_off[b]..aff_off[b + 1]]`, ascending.
    aff_off: Vec<usize>,
    aff: Vec<u32>,
    pub(super) option_pos: Vec<u32>,
    /// MUPCR's candidate options (indices into `option_pos`); fixed because p̂ is.
    candidates: Vec<u32>,
    pub(super) cond_pos: Vec<u32>,
    two_options: bool,
}

impl<'a> Plan<'a> {
    pub(super) fn new(framework: &'a MupFramework, state: &State, e: &Enumeration) -> Self {
        let topo = framework.topology();
        let n = topo.len();
        let mut kind: Vec<Kind> = (0..n)
            .map(|p| {
                let a = topo.order()[p] as usize;
                let explicit = state.explicit.get(a).copied().unwrap_or(false);
                if framework.is_option(a) {
                    Kind::Fixed(true)
                } else if e.is_removed(a) {
                    Kind::Fixed(false)
                } else if framework.is_derived(a) {
                    Kind::Derived(explicit)
                } else {
                    Kind::Fixed(explicit)
                }
            })
            .collect();
        // Mark the free positions first: descendants stop at arguments that are off in every
        // pattern (removed or inactive, σ = 0 whatever their parents do).
        for &a in &e.free {
            kind[topo.position(a)] = Kind::Free(0);
        }
        // Out-edges by position.
        let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
        for p in 0..n {
            for &q in topo.attackers(p).iter().chain(topo.supporters(p)) {
                children[q as usize].push(p as u32);
            }
        }
        let descendants = |start: usize| -> Vec<u32> {
            let mut seen = vec![false; n];
            let mut stack = vec![start];
            seen[start] = true;
            while let Some(p) = stack.pop() {
                for &c in &children[p] {
                    let c = c as usize;
                    if !seen[c] && kind[c] != Kind::Fixed(false) {
                        seen[c] = true;
                        stack.push(c);
                    }
                }
            }
            (0..n as u32).filter(|&p| seen[p as usize]).collect()
        };
        // Low Gray-code bits toggle most often: give them the arguments that reach the least.
        let mut free: Vec<(usize, Vec<u32>)> = e
            .free
            .iter()
            .map(|&a| {
                let p = topo.position(a);
                (p, descendants(p))
            })
            .collect();
        free.sort_by_key(|(p, d)| (d.len(), *p));
        let mut aff_off = vec![0];
        let mut aff = Vec::new();
        let mut free_pos = Vec::new();
        for (bit, (p, d)) in free.into_iter().enumerate() {
            kind[p] = Kind::Free(bit as u32);
            free_pos.push(p as u32);
            aff.extend(d);
            aff_off.push(aff.len());
        }
        let ids = framework.option_ids();
        let option_pos: Vec<u32> = framework
            .options()
            .iter()
            .map(|&o| topo.position(o) as u32)
            .collect();
        // MUPCR's candidate set depends on p̂ only; one call yields it.
        let zeros = vec![0.0; option_pos.len()];
        let candidates = mupcr(&zeros, &state.profile, &state.tie_policy, &ids)
            .candidates
            .into_iter()
            .map(|k| k as u32)
            .collect();
        let mut explicit = state.explicit.clone();
        explicit.resize(topo.len(), false);
        Plan {
            framework,
            topo,
            explicit,
            removed: e.removed.clone(),
            kind,
            base: topo.to_positions(&state.base),
            free_pos,
            aff_off,
            aff,
            option_pos,
            candidates,
            cond_pos: e
                .conditions
                .iter()
                .map(|&a| topo.position(a) as u32)
                .collect(),
            two_options: framework.options().len() == 2,
        }
    }

    /// The activation of position `p` in pattern `mask`, its supporters' already updated in
    /// `active`: the closure's rule with the constant parts precomputed in [`Kind`].
    #[inline]
    fn activation(&self, p: usize, mask: u64, active: &[bool]) -> bool {
        match self.kind[p] {
            Kind::Fixed(on) => on,
            Kind::Free(bit) => mask >> bit & 1 == 1,
            Kind::Derived(explicit) => {
                explicit || self.topo.supporters(p).iter().any(|&q| active[q as usize])
            }
        }
    }

    #[inline]
    fn update<S: Semantics>(&self, p: usize, mask: u64, active: &mut [bool], sigma: &mut [f64]) {
        let on = self.activation(p, mask, active);
        active[p] = on;
        sigma[p] = if on {
            self.topo.strength_at::<S>(p, self.base[p], sigma)
        } else {
            0.0
        };
    }

    /// Positions that internal bit `bit` can change, ascending (topological) order.
    pub(super) fn affected(&self, bit: usize) -> &[u32] {
        &self.aff[self.aff_off[bit]..self.aff_off[bit + 1]]
    }

    /// Recomputes what bit `bit` reaches after it toggled (`mask` already holds its new value).
    #[inline]
    pub(super) fn toggled<S: Semantics>(
        &self,
        bit: usize,
        mask: u64,
        active: &mut [bool],
        sigma: &mut [f64],
    ) {
        for &p in self.affected(bit) {
            self.update::<S>(p as usize, mask, active, sigma);
        }
    }

    pub(super) fn full<S: Semantics>(&self, mask: u64, active: &mut [bool], sigma: &mut [f64]) {
        for p in 0..self.kind.len() {
            self.update::<S>(p, mask, active, sigma);
        }
        debug_assert_eq!(
            &*active,
            &self.closure(mask)[..],
            "incremental activation differs from activation::closure"
        );
    }

    /// The effective activation of pattern `mask` (internal bits) by position, from the one home of
    /// the rule: what [`Plan::activation`] must reproduce.
    fn closure(&self, mask: u64) -> Vec<bool> {
        let mut explicit = self.explicit.clone();
        for (bit, &p) in self.free_pos.iter().enumerate() {
            explicit[self.topo.order()[p as usize] as usize] = mask >> bit & 1 == 1;
        }
        activation::closure_positions(self.framework, &explicit, &self.removed)
    }

    /// The candidate options' strengths and the floor a strength must reach to be among the top
    /// (MUPCR's maximum less its tie tolerance).
    #[inline]
    fn top_floor<'s>(&'s self, sigma: &'s [f64]) -> (impl Fn(u32) -> f64 + 's, f64) {
        let s = move |k: u32| sigma[self.option_pos[k as usize] as usize];
        let max = self
            .candidates
            .iter()
            .map(|&k| s(k))
            .fold(f64::NEG_INFINITY, f64::max);
        (s, max - TIE_TOLERANCE)
    }

    /// The outcome index MUPCR gives: the option chosen alone, or `options` for a tie. Mirrors
    /// `mupcr`'s maximum and tolerance test over the fixed candidate set.
    #[inline]
    pub(super) fn decide(&self, sigma: &[f64]) -> usize {
        let (s, floor) = self.top_floor(sigma);
        let mut top = 0;
        let mut count = 0;
        for &k in &self.candidates {
            if s(k) >= floor {
                top = k as usize;
                count += 1;
            }
        }
        if count == 1 {
            top
        } else {
            self.option_pos.len()
        }
    }

    /// The candidate options (bit k = option k) within MUPCR's tie tolerance of the maximum: one
    /// bit when the decision is resolved, the tied set otherwise. [`Plan::decide`]'s test, keeping
    /// which options tie (the unknown-observation analysis tells ties apart). At most 64 options.
    #[inline]
    pub(super) fn top_mask(&self, sigma: &[f64]) -> u64 {
        let (s, floor) = self.top_floor(sigma);
        self.candidates
            .iter()
            .filter(|&&k| s(k) >= floor)
            .fold(0u64, |m, &k| m | 1 << k)
    }

    #[inline]
    pub(super) fn difference(&self, sigma: &[f64]) -> f64 {
        if self.two_options {
            sigma[self.option_pos[0] as usize] - sigma[self.option_pos[1] as usize]
        } else {
            0.0
        }
    }

    #[inline]
    fn record(&self, sigma: &[f64], active: &[bool], all: &mut Tally, conds: &mut [Tally]) {
        let outcome = self.decide(sigma);
        let d = self.difference(sigma) - all.shift;
        all.add(outcome, d);
        for (t, &p) in conds.iter_mut().zip(&self.cond_pos) {
            if active[p as usize] {
                t.add(outcome, d);
            }
        }
    }

    /// Patterns `gray(start) .. gray(start + len)`, the first evaluated in full.
    fn chunk<S: Semantics>(&self, start: u64, len: u64, shift: f64) -> (Tally, Vec<Tally>) {
        let n = self.kind.len();
        let options = self.option_pos.len();
        let mut all = Tally::new(options, shift);
        let mut conds = vec![Tally::new(options, shift); self.cond_pos.len()];
        // Chunks still queued after a stop must not each start with a full evaluation.
        if interrupted() {
            return (all, conds);
        }
        let mut active = vec![false; n];
        let mut sigma = vec![0.0; n];
        let mut mask = start ^ (start >> 1);
        self.full::<S>(mask, &mut active, &mut sigma);
        self.record(&sigma, &active, &mut all, &mut conds);
        for i in start + 1..start + len {
            if i % 16 == 0 && interrupted() {
                break;
            }
            let bit = i.trailing_zeros() as usize;
            mask ^= 1 << bit;
            self.toggled::<S>(bit, mask, &mut active, &mut sigma);
            self.record(&sigma, &active, &mut all, &mut conds);
        }
        (all, conds)
    }

    fn run_gray<S: Semantics>(&self, total: u64, progress: &dyn Progress) -> (Tally, Vec<Tally>) {
        let n = self.kind.len();
        let mut active = vec![false; n];
        let mut sigma = vec![0.0; n];
        self.full::<S>(0, &mut active, &mut sigma);
        let shift = self.difference(&sigma);
        // Chunking depends on the pattern count only, so the floating-point sums (merged in chunk
        // order) do not depend on the number of threads. 4096+ patterns per chunk amortise the
        // full evaluation each chunk starts with.
        let bits = self.free_pos.len() as u32;
        let chunk_bits = bits.saturating_sub(12).min(12);
        let chunks = 1u64 << chunk_bits;
        let len = total >> chunk_bits;
        let token = interrupt::current();
        let parts: Vec<(Tally, Vec<Tally>)> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let part = interrupt::carry(&token, || self.chunk::<S>(c * len, len, shift));
                progress.advance(len);
                part
            })
            .collect();
        self.merge(&parts, shift)
    }

    /// Sums chunk results in chunk order.
    pub(super) fn merge(&self, parts: &[(Tally, Vec<Tally>)], shift: f64) -> (Tally, Vec<Tally>) {
        let options = self.option_pos.len();
        let mut all = Tally::new(options, shift);
        let mut conds = vec![Tally::new(options, shift); self.cond_pos.len()];
        for (a, c) in parts {
            all.merge(a);
            for (t, o) in conds.iter_mut().zip(c) {
                t.merge(o);
            }
        }
        (all, conds)
    }
}

/// Evaluates every activation pattern of `e.free` for the session `state` (its explicit activation
/// for the other arguments, its base scores, p̂, semantics) and tallies MUPCR's outcomes. Reports
/// finished patterns to `progress` (the caller announces the total).
///
/// Panics if `e.free` has 64 or more arguments (callers limit the pattern count far below that),
/// or names an option or an `any_supporter` argument.
pub fn enumerate(
    framework: &MupFramework,
    state: &State,
    e: &Enumeration,
    progress: &dyn Progress,
) -> Outcome {
    enumerate_with(framework, state, e, Method::Auto, progress)
}

/// How [`enumerate_with`] walks the patterns; every method gives the same counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Factored when the free arguments split into independent groups that collapse to few
    /// distinct results, else Gray code.
    #[default]
    Auto,
    /// Incremental Gray-code enumeration of every pattern.
    GrayCode,
    /// The factored enumeration whenever the free arguments form two or more groups, even where
    /// Gray code would be faster (falls back to Gray code otherwise).
    Factored,
}

/// [`enumerate`] with an explicit [`Method`] (tests and benchmarks compare them).
pub fn enumerate_with(
    framework: &MupFramework,
    state: &State,
    e: &Enumeration,
    method: Method,
    progress: &dyn Progress,
) -> Outcome {
    let total = e
        .patterns()
        .filter(|_| e.free.len() < 64)
        .expect("fewer than 64 free arguments");
    assert!(
        e.free
            .iter()
            .all(|&a| !framework.is_option(a) && !framework.is_derived(a)),
        "options and any_supporter arguments cannot be free"
    );
    let plan = Plan::new(framework, state, e);
    let ((all, conditions), factored) = with_semantics!(state.semantics, S => {
        let factored = match method {
            Method::GrayCode => None,
            Method::Auto => Factored::new::<S>(&plan, total, false),
            Method::Factored => Factored::new::<S>(&plan, total, true),
        };
        match factored {
            Some(f) => (f.run::<S>(&plan, progress), true),
            None => (plan.run_gray::<S>(total, progress), false),
        }
    });
    Outcome {
        all,
        conditions,
        two_options: plan.two_options,
        factored,
    }
}

/// The straightforward reference: each pattern evaluated from scratch (activation, a full solve,
/// then [`mupcr`]), in plain binary order, on one thread. For tests and the benchmark comparison.
pub fn per_pattern(framework: &MupFramework, state: &State, e: &Enumeration) -> Outcome {
    let total = e
        .patterns()
        .filter(|_| e.free.len() < 64)
        .expect("fewer than 64 free arguments");
    let ids = framework.option_ids();
    let options = framework.options();
    let two_options = options.len() == 2;
    let evaluate = |mask: u64| {
        let mut explicit = state.explicit.clone();
        explicit.resize(framework.qbaf().len(), false);
        for (k, &a) in e.free.iter().enumerate() {
            explicit[a] = mask >> k & 1 == 1;
        }
        let active = activation::closure(framework, &explicit, &e.removed);
        let sigma = framework.strengths(state.semantics, &state.base, &active);
        let strengths: Vec<f64> = options.iter().map(|&o| sigma[o]).collect();
        let s = mupcr(&strengths, &state.profile, &state.tie_policy, &ids);
        let outcome = match (s.status, s.selected) {
            (DecisionStatus::Resolved, Some(k)) => k,
            _ => options.len(),
        };
        let d = if two_options {
            strengths[0] - strengths[1]
        } else {
            0.0
        };
        (outcome, d, active)
    };
    let shift = evaluate(0).1;
    let mut all = Tally::new(options.len(), shift);
    let mut conditions = vec![Tally::new(options.len(), shift); e.conditions.len()];
    for mask in 0..total {
        let (outcome, d, active) = evaluate(mask);
        all.add(outcome, d - shift);
        for (t, &c) in conditions.iter_mut().zip(&e.conditions) {
            if active[c] {
                t.add(outcome, d - shift);
            }
        }
    }
    Outcome {
        all,
        conditions,
        two_options,
        factored: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::{Activation, ArgumentInfo, Profile, TiePolicy};
    use crate::qbaf::RelationKind::{Attack, Support};
    use crate::qbaf::semantics::QuadraticEnergy;
    use crate::qbaf::{Qbaf, SemanticsKind};

    /// Two options; free x, y, z; derived d1 ← {x, y}, d2 ← {d1, k}, d3 ← z (explicitly active);
    /// k removed; w explicitly active.
    fn framework() -> (MupFramework, State, Enumeration) {
        let ids = ["o1", "o2", "x", "y", "z", "d1", "d2", "d3", "k", "w"];
        let q = Qbaf::of(
            &ids,
            &[
                (Support, "x", "d1"),
                (Support, "y", "d1"),
                (Support, "d1", "d2"),
                (Support, "k", "d2"),
                (Support, "z", "d3"),
                (Attack, "d2", "o1"),
                (Support, "d3", "o2"),
                (Attack, "w", "d1"),
                (Support, "x", "o1"),
            ],
        );
        let mut info = vec![ArgumentInfo::default(); ids.len()];
        for derived in &mut info[5..8] {
            derived.activation = Activation::AnySupporter;
        }
        let f = MupFramework::new(q, vec![0, 1], info, Vec::new()).unwrap();
        let mut explicit = vec![false; ids.len()];
        explicit[7] = true; // d3
        explicit[9] = true; // w
        let state = State {
            explicit,
            base: f.qbaf().base_scores().to_vec(),
            profile: Profile::new(Vec::new(), 2),
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        };
        let mut removed = vec![false; ids.len()];
        removed[8] = true; // k
        let e = Enumeration {
            free: vec![2, 3, 4],
            removed,
            conditions: vec![5, 6],
        };
        (f, state, e)
    }

    /// The Gray-code walk's incremental activation equals [`activation::closure_positions`] at every
    /// pattern (the specialised path is derived from the one home of the rule).
    #[test]
    fn incremental_activation_is_the_closure() {
        let (f, state, e) = framework();
        let plan = Plan::new(&f, &state, &e);
        let n = f.topology().len();
        let mut active = vec![false; n];
        let mut sigma = vec![0.0; n];
        let mut mask = 0u64;
        plan.full::<QuadraticEnergy>(mask, &mut active, &mut sigma);
        assert_eq!(active, plan.closure(mask));
        for i in 1u64..1 << e.free.len() {
            let bit = i.trailing_zeros() as usize;
            mask ^= 1 << bit;
            plan.toggled::<QuadraticEnergy>(bit, mask, &mut active, &mut sigma);
            assert_eq!(active, plan.closure(mask), "pattern {mask:b}");
        }
        // The walk visited patterns where the chain is on and off.
        let d2 = f.topology().position(6);
        let on = (0u64..8).filter(|&m| plan.closure(m)[d2]).count();
        assert!(on > 0 && on < 8, "{on}");
    }

    /// And the counts of every method agree with evaluating each pattern from scratch.
    #[test]
    fn methods_agree_with_per_pattern() {
        let (f, state, e) = framework();
        let reference = per_pattern(&f, &state, &e);
        for method in [Method::GrayCode, Method::Factored, Method::Auto] {
            let got = enumerate_with(&f, &state, &e, method, &());
            assert_eq!(got.all.counts, reference.all.counts, "{method:?}");
            for (g, r) in got.conditions.iter().zip(&reference.conditions) {
                assert_eq!(g.counts, r.counts, "{method:?}");
            }
        }
    }
}
