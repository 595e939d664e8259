//! Factored enumeration. The options' strengths depend on the free arguments only through the
//! options' parents (the *frontier*). When the free arguments split into groups that reach disjoint
//! parts of the frontier (and of the condition arguments), each group is enumerated on its own and
//! its distinct results (the σ of the frontier arguments it determines and the activation of its
//! conditions, compared bit for bit) are counted. The options are then evaluated once per
//! combination of distinct group results, weighted by how many patterns share it. In the paper's
//! scenario 2, 2^18 patterns collapse to 20736 combinations.
//!
//! Nothing is approximated: a frontier strength is computed exactly as in a full pass (its
//! ancestors among the free arguments are all in its group), and an option's strength is the same
//! formula applied to the same parent values, so every pattern's decision is the one a full
//! evaluation gives; only the order in which the difference statistics are summed changes.

use std::collections::HashMap;

use rayon::prelude::*;

use super::Progress;
use super::combinations::{Plan, Tally};
use crate::qbaf::interrupt::{self, interrupted};
use crate::qbaf::semantics::Semantics;

/// Groups with more distinct results than this are not worth tabulating.
const MAX_DISTINCT: usize = 1 << 16;

/// One group of free arguments and its distinct results.
struct Cluster {
    /// Frontier positions this group determines.
    frontier: Vec<u32>,
    /// Indices (into the plan's conditions) of the conditions this group determines.
    conds: Vec<usize>,
    /// Result r: `values[r * frontier.len()..]` (σ per frontier position), `flags[r * conds.len()..]`
    /// (activation per condition), `counts[r]` patterns of the group.
    values: Vec<f64>,
    flags: Vec<bool>,
    counts: Vec<u64>,
}

impl Cluster {
    fn results(&self) -> usize {
        self.counts.len()
    }

    #[inline]
    fn apply(&self, r: usize, sigma: &mut [f64]) {
        let k = self.frontier.len();
        for (&p, &v) in self.frontier.iter().zip(&self.values[r * k..(r + 1) * k]) {
            sigma[p as usize] = v;
        }
    }
}

/// Where a condition's activation comes from.
#[derive(Clone, Copy)]
enum Source {
    Constant(bool),
    Cluster { cluster: usize, slot: usize },
}

/// A factorisation of a plan's enumeration, ready to run.
pub(super) struct Factored {
    clusters: Vec<Cluster>,
    /// Free arguments that reach neither the frontier nor a condition: each doubles every weight.
    idle: u32,
    /// The pattern with every free argument off.
    base_sigma: Vec<f64>,
    sources: Vec<Source>,
    /// Combinations of group results: Π results.
    combos: u64,
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

impl Factored {
    /// Factorises `plan`, or `None` when that is impossible (a single group and nothing idle, or
    /// a group with too many distinct results) or, unless `always`, would not clearly beat the
    /// Gray-code enumeration of all `total` patterns.
    pub(super) fn new<S: Semantics>(plan: &Plan<'_>, total: u64, always: bool) -> Option<Self> {
        let topo = plan.topo;
        let n = topo.len();
        let bits = plan.free_pos.len();
        let mut is_option = vec![false; n];
        for &o in &plan.option_pos {
            is_option[o as usize] = true;
        }
        // Positions of interest: the frontier, and the condition arguments that are not options
        // (options are always active).
        let mut frontier = vec![false; n];
        for &o in &plan.option_pos {
            for &q in topo
                .attackers(o as usize)
                .iter()
                .chain(topo.supporters(o as usize))
            {
                frontier[q as usize] = true;
            }
        }
        let mut interest = frontier.clone();
        for &c in &plan.cond_pos {
            if !is_option[c as usize] {
                interest[c as usize] = true;
            }
        }
        // Union the free arguments that reach a common position of interest.
        let mut parent: Vec<usize> = (0..bits).collect();
        let mut owner: Vec<Option<usize>> = vec![None; n];
        let mut touches = vec![false; bits];
        for (b, touched) in touches.iter_mut().enumerate() {
            for &p in plan.affected(b) {
                let p = p as usize;
                if !interest[p] {
                    continue;
                }
                *touched = true;
                match owner[p] {
                    None => owner[p] = Some(b),
                    Some(o) => {
                        let (x, y) = (find(&mut parent, o), find(&mut parent, b));
                        parent[x.max(y)] = x.min(y);
                    }
                }
            }
        }
        let idle = touches.iter().filter(|&&t| !t).count() as u32;
        let mut roots: Vec<usize> = Vec::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        for b in (0..bits).filter(|&b| touches[b]) {
            let r = find(&mut parent, b);
            match roots.iter().position(|&x| x == r) {
                Some(i) => members[i].push(b),
                None => {
                    roots.push(r);
                    members.push(vec![b]);
                }
            }
        }
        // Tabulating the groups costs about a Gray-code step per group pattern (single-threaded,
        // plus hashing), the combinations about one each: worth it only well below `total`.
        let group_patterns: u64 = members.iter().map(|m| 1u64 << m.len()).sum();
        if roots.len() < 2 && idle == 0 || (!always && group_patterns > total / 8) {
            return None;
        }
        let mut base_active = vec![false; n];
        let mut base_sigma = vec![0.0; n];
        plan.full::<S>(0, &mut base_active, &mut base_sigma);
        let cluster_of = |p: usize, parent: &mut [usize]| -> Option<usize> {
            let r = find(parent, owner[p]?);
            roots.iter().position(|&x| x == r)
        };
        let mut clusters: Vec<Cluster> = (0..roots.len())
            .map(|_| Cluster {
                frontier: Vec::new(),
                conds: Vec::new(),
                values: Vec::new(),
                flags: Vec::new(),
                counts: Vec::new(),
            })
            .collect();
        for p in (0..n).filter(|&p| frontier[p]) {
            if let Some(c) = cluster_of(p, &mut parent) {
                clusters[c].frontier.push(p as u32);
            }
        }
        let mut sources = Vec::with_capacity(plan.cond_pos.len());
        for (i, &p) in plan.cond_pos.iter().enumerate() {
            let p = p as usize;
            let source = match cluster_of(p, &mut parent).filter(|_| !is_option[p]) {
                Some(c) => {
                    clusters[c].conds.push(i);
                    Source::Cluster {
                        cluster: c,
                        slot: clusters[c].conds.len() - 1,
                    }
                }
                None => Source::Constant(base_active[p]),
            };
            sources.push(source);
        }
        let mut combos: u64 = 1;
        for (cluster, bits) in clusters.iter_mut().zip(&members) {
            tabulate::<S>(plan, bits, &base_active, &base_sigma, cluster)?;
            combos = combos.saturating_mul(cluster.results() as u64);
        }
        if !always && combos > total / 8 {
            return None;
        }
        Some(Factored {
            clusters,
            idle,
            base_sigma,
            sources,
            combos,
        })
    }

    /// Evaluates the options once per combination of group results and tallies with weights.
    pub(super) fn run<S: Semantics>(
        &self,
        plan: &Plan<'_>,
        progress: &dyn Progress,
    ) -> (Tally, Vec<Tally>) {
        let shift = plan.difference(&self.base_sigma);
        // Fixed chunking (a function of the combination count only) keeps the sums deterministic.
        let chunks = (self.combos / 2048).clamp(1, 4096);
        let len = self.combos.div_ceil(chunks);
        let token = interrupt::current();
        let parts: Vec<(Tally, Vec<Tally>)> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let start = c * len;
                let end = (start + len).min(self.combos);
                let part = interrupt::carry(&token, || self.chunk::<S>(plan, start, end, shift));
                progress.advance(part.0.patterns);
                part
            })
            .collect();
        plan.merge(&parts, shift)
    }

    fn chunk<S: Semantics>(
        &self,
        plan: &Plan<'_>,
        start: u64,
        end: u64,
        shift: f64,
    ) -> (Tally, Vec<Tally>) {
        let options = plan.option_pos.len();
        let mut all = Tally::new(options, shift);
        let mut conds = vec![Tally::new(options, shift); plan.cond_pos.len()];
        if start >= end || interrupted() {
            return (all, conds);
        }
        let mut sigma = self.base_sigma.clone();
        // Mixed-radix digits of `start`, cluster 0 fastest.
        let mut digits = Vec::with_capacity(self.clusters.len());
        let mut rest = start;
        for c in &self.clusters {
            let r = c.results() as u64;
            digits.push((rest % r) as usize);
            rest /= r;
        }
        for (c, &d) in self.clusters.iter().zip(&digits) {
            c.apply(d, &mut sigma);
        }
        for i in start..end {
            if i % 16 == 0 && interrupted() {
                break;
            }
            for &o in &plan.option_pos {
                let o = o as usize;
                sigma[o] = plan.topo.strength_at::<S>(o, plan.base[o], &sigma);
            }
            let outcome = plan.decide(&sigma);
            let d = plan.difference(&sigma) - shift;
            let weight = self
                .clusters
                .iter()
                .zip(&digits)
                .fold(1u64 << self.idle, |w, (c, &r)| w * c.counts[r]);
            all.add_weighted(outcome, d, weight);
            for (t, s) in conds.iter_mut().zip(&self.sources) {
                let on = match *s {
                    Source::Constant(on) => on,
                    Source::Cluster { cluster, slot } => {
                        let c = &self.clusters[cluster];
                        c.flags[digits[cluster] * c.conds.len() + slot]
                    }
                };
                if on {
                    t.add_weighted(outcome, d, weight);
                }
            }
            // Odometer step: the clusters whose digit changed get their frontier values.
            for (c, digit) in self.clusters.iter().zip(digits.iter_mut()) {
                *digit += 1;
                if *digit < c.results() {
                    c.apply(*digit, &mut sigma);
                    break;
                }
                *digit = 0;
                c.apply(0, &mut sigma);
            }
        }
        (all, conds)
    }
}

/// Enumerates the patterns of one group (`bits`, internal bit numbers) in Gray-code order from the
/// all-off state and records its distinct results in `cluster`; `None` past [`MAX_DISTINCT`].
fn tabulate<S: Semantics>(
    plan: &Plan<'_>,
    bits: &[usize],
    base_active: &[bool],
    base_sigma: &[f64],
    cluster: &mut Cluster,
) -> Option<()> {
    let mut active = base_active.to_vec();
    let mut sigma = base_sigma.to_vec();
    let mut index: HashMap<Box<[u64]>, usize> = HashMap::new();
    let mut key: Vec<u64> = Vec::with_capacity(cluster.frontier.len() + cluster.conds.len());
    let mut mask = 0u64;
    let total = 1u64 << bits.len();
    for i in 0..total {
        if i % 16 == 0 && interrupted() {
            // Cut short: the plain enumeration that follows stops at once too.
            return None;
        }
        if i > 0 {
            let bit = bits[i.trailing_zeros() as usize];
            mask ^= 1 << bit;
            plan.toggled::<S>(bit, mask, &mut active, &mut sigma);
        }
        key.clear();
        key.extend(
            cluster
                .frontier
                .iter()
                .map(|&p| sigma[p as usize].to_bits()),
        );
        key.extend(
            cluster
                .conds
                .iter()
                .map(|&c| u64::from(active[plan.cond_pos[c] as usize])),
        );
        match index.get(key.as_slice()) {
            Some(&r) => cluster.counts[r] += 1,
            None => {
                if cluster.counts.len() == MAX_DISTINCT {
                    return None;
                }
                index.insert(key.clone().into_boxed_slice(), cluster.counts.len());
                cluster.counts.push(1);
                cluster
                    .values
                    .extend(cluster.frontier.iter().map(|&p| sigma[p as usize]));
                cluster.flags.extend(
                    cluster
                        .conds
                        .iter()
                        .map(|&c| active[plan.cond_pos[c] as usize]),
                );
            }
        }
    }
    Some(())
}
