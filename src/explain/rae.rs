//! Relation Attribution Explanations (paper Sec. 5.4; Yin, Potyka & Toni, IJCAI 2024; SPEC §6): the
//! Shapley value of every relation for the strength of one topic argument.
//!
//! The game: players are the relations with a path to the topic (the others are null players and get
//! exactly 0.0); the value of a coalition S is σ(topic) in the QBAF that keeps every argument with its
//! base score but only the relations in S. Only the topic's ancestors influence that value, so
//! everything here works on the ancestor subgraph alone.
//!
//! Exact values (acyclic): with v(S) for every mask,
//! φ_i = Σ_{S∋i} (w(|S|−1) + w(|S|))·v(S) − Σ_S w(|S|)·v(S), w(s) = s!(n−s−1)!/n!, which is
//! accumulated on the fly in O(2^n) while the masks are enumerated: the topic's direct relations
//! are the inner (low) bits and every other relation an outer bit visited in Gray-code order, so
//! one toggle recomputes only the arguments downstream of that relation. Above the exact limit,
//! antithetic permutation sampling with a fixed seed and a standard error per contribution.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use rayon::prelude::*;

use crate::qbaf::incremental::TopoQueue;
use crate::qbaf::interrupt::{self, interrupted};
use crate::qbaf::semantics::{Semantics, SemanticsKind};
use crate::qbaf::{Relation, RelationKind, SolverOptions, Topology};
use crate::with_semantics;

/// Exact enumeration never goes beyond 2^30 coalitions, whatever the configured limit.
pub const MAX_EXACT: usize = 30;
/// Antithetic pairs drawn per sampling batch (one RNG stream each, so results do not depend on the
/// number of threads).
const BATCH_PAIRS: u64 = 16;
/// The adaptive sampler stops at this many permutations even if the target is not reached.
pub const MAX_SAMPLES: u64 = 200_000;
/// The most work one sampled topic may take (in [`super::cost`]'s units: strengths recomputed
/// plus relations read), about 0.2 s on the reference machine (BENCHMARKS.md "Explanations at
/// size"); the sampler stops there, fewer permutations than asked, and says so in `samples`.
pub const MAX_SAMPLE_WORK: u64 = 40_000_000;
/// Cyclic subgraphs solve every coalition with RK4 (~10-100 µs each instead of one pass), so they are
/// exact only up to this many reaching relations (2^16 solves, about a second per topic); above it
/// they are sampled, with at most [`MAX_SAMPLES_CYCLIC`] permutations, so a request never ties up a
/// core for minutes.
pub const MAX_EXACT_CYCLIC: usize = 16;
/// The permutation cap for cyclic subgraphs (each permutation costs one RK4 solve per player).
pub const MAX_SAMPLES_CYCLIC: u64 = 2_000;
/// At least this many permutations before the standard error is trusted for stopping.
const MIN_SAMPLES: u64 = 128;
/// Work is split into a fixed number of pieces (not one per thread), so sums are grouped the same
/// way and results are identical to the bit on every machine.
const CHUNKS: u64 = 16;
/// Sampling batches run in parallel between two checks of the stopping rule.
const ROUND_BATCHES: u64 = 4;
/// At most 2^INNER_MAX masks of the topic's direct relations per inner loop.
const INNER_MAX: usize = 10;

/// Which [`Fold`] a semantics' aggregation is (checked against `Semantics::energy` in the tests).
/// Exhaustive on purpose: a new semantics must say how it aggregates.
macro_rules! with_fold {
    ($kind:expr, $F:ident => $body:expr) => {
        match $kind {
            SemanticsKind::QuadraticEnergy
            | SemanticsKind::EulerBased
            | SemanticsKind::MlpBased => {
                type $F = SumFold;
                $body
            }
            SemanticsKind::DfQuad | SemanticsKind::SquaredDfQuad => {
                type $F = ProductFold;
                $body
            }
            SemanticsKind::EulerBasedTop => {
                type $F = MaxFold;
                $body
            }
        }
    };
}

/// How one topic was attributed.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicAttribution {
    /// Shapley value per relation, indexed like the `relations` slice given to [`attribute`].
    pub contributions: Vec<f64>,
    /// Standard error per relation when sampled.
    pub std_error: Option<Vec<f64>>,
    /// Permutations drawn (0 when exact).
    pub samples: u64,
    /// Number of relations with a path to the topic (the non-null players).
    pub players: usize,
}

/// Sampling and exactness settings for [`attribute`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    pub exact_limit: usize,
    pub target_std_error: f64,
    pub samples: Option<u64>,
    pub seed: u64,
}

/// Shapley values of `relations` (over arguments `0..base.len()`, all present) for σ(`topic`).
pub fn attribute(
    base: &[f64],
    relations: &[Relation],
    topic: usize,
    kind: SemanticsKind,
    budget: &Budget,
) -> TopicAttribution {
    let sub = Sub::new(base, relations, topic);
    let n = sub.players.len();
    let mut contributions = vec![0.0; relations.len()];
    let scatter = |local: &[f64], out: &mut [f64]| {
        for (k, &r) in sub.players.iter().enumerate() {
            out[r] = local[k];
        }
    };
    let exact_cap = if sub.acyclic {
        MAX_EXACT
    } else {
        MAX_EXACT_CYCLIC
    };
    if n <= budget.exact_limit.min(exact_cap) {
        let local = if n == 0 {
            Vec::new()
        } else if sub.acyclic {
            let exact = Exact::new(&sub);
            with_semantics!(kind, S => with_fold!(kind, F => exact.run::<S, F>()))
        } else {
            exact_cyclic(&sub, kind)
        };
        scatter(&local, &mut contributions);
        return TopicAttribution {
            contributions,
            std_error: None,
            samples: 0,
            players: n,
        };
    }
    let (mean, se, samples) = sample(&sub, kind, budget, topic as u64);
    let mut std_error = vec![0.0; relations.len()];
    scatter(&mean, &mut contributions);
    scatter(&se, &mut std_error);
    TopicAttribution {
        contributions,
        std_error: Some(std_error),
        samples,
        players: n,
    }
}

/// Indices of the relations with a path to `topic` (b = topic or b reaches topic), in input order.
pub fn reaching(n_args: usize, relations: &[Relation], topic: usize) -> Vec<usize> {
    players(&ancestors(n_args, relations, topic), relations)
}

/// `anc[a]`: a = topic or a has a path to topic ([`Topology::reaching`] over `relations`).
fn ancestors(n_args: usize, relations: &[Relation], topic: usize) -> Vec<bool> {
    Topology::from_edges(n_args, relations.iter().map(|r| (r.kind, r.from, r.to)))
        .reaching(&[topic], |_| true)
}

/// The relations whose target is in `anc` (the non-null players), in input order.
fn players(anc: &[bool], relations: &[Relation]) -> Vec<usize> {
    (0..relations.len())
        .filter(|&i| anc[relations[i].to])
        .collect()
}

/// The topic's ancestor subgraph: local nodes (topologically ordered when acyclic, topic last) and
/// the players as local edges.
struct Sub {
    /// Local node → base score.
    base: Vec<f64>,
    /// Local index of the topic.
    topic: usize,
    /// Player k → index into the caller's relations.
    players: Vec<usize>,
    /// Player k → (kind, local from, local to).
    edges: Vec<(RelationKind, usize, usize)>,
    acyclic: bool,
}

impl Sub {
    fn new(base: &[f64], relations: &[Relation], topic: usize) -> Self {
        let n_args = base.len();
        let anc = ancestors(n_args, relations, topic);
        let players = players(&anc, relations);
        let nodes: Vec<usize> = (0..n_args).filter(|&a| anc[a]).collect();
        let mut local = vec![usize::MAX; n_args];
        for (l, &a) in nodes.iter().enumerate() {
            local[a] = l;
        }
        let raw: Vec<(RelationKind, usize, usize)> = players
            .iter()
            .map(|&i| {
                let r = relations[i];
                (r.kind, local[r.from], local[r.to])
            })
            .collect();
        let t = Topology::from_edges(nodes.len(), raw.iter().copied());
        if !t.is_acyclic() {
            return Self {
                base: nodes.iter().map(|&a| base[a]).collect(),
                topic: local[topic],
                players,
                edges: raw,
                acyclic: false,
            };
        }
        // Renumber local nodes in topological order; the topic reaches no other node of the
        // subgraph, so it can be placed last.
        let mut order: Vec<usize> = t.order().iter().map(|&v| v as usize).collect();
        let tl = local[topic];
        order.retain(|&v| v != tl);
        order.push(tl);
        let mut rank = vec![0usize; order.len()];
        for (p, &v) in order.iter().enumerate() {
            rank[v] = p;
        }
        Self {
            base: order.iter().map(|&v| base[nodes[v]]).collect(),
            topic: order.len() - 1,
            players,
            edges: raw
                .into_iter()
                .map(|(k, f, to)| (k, rank[f], rank[to]))
                .collect(),
            acyclic: true,
        }
    }

    fn len(&self) -> usize {
        self.base.len()
    }

    /// Nodes whose strength depends on edge k's target: the target and its descendants, in
    /// topological order (acyclic only).
    fn downstream(&self, k: usize) -> Vec<usize> {
        let m = self.len();
        let mut out: Vec<Vec<usize>> = vec![Vec::new(); m];
        for &(_, f, t) in &self.edges {
            out[f].push(t);
        }
        let mut seen = vec![false; m];
        let start = self.edges[k].2;
        seen[start] = true;
        let mut stack = vec![start];
        while let Some(v) = stack.pop() {
            for &w in &out[v] {
                if !seen[w] {
                    seen[w] = true;
                    stack.push(w);
                }
            }
        }
        (0..m).filter(|&v| seen[v]).collect()
    }
}

/// Incoming edges of every local node, split into attackers and supporters, each edge carrying the
/// bit that switches it on.
struct Compiled {
    base: Vec<f64>,
    att_off: Vec<usize>,
    att: Vec<(u32, u32)>,
    sup_off: Vec<usize>,
    sup: Vec<(u32, u32)>,
}

impl Compiled {
    /// Work of recomputing node `p`: one, plus each incoming relation read.
    #[inline(always)]
    fn cost(&self, p: usize) -> u64 {
        (1 + self.att_off[p + 1] - self.att_off[p] + self.sup_off[p + 1] - self.sup_off[p]) as u64
    }

    /// `bit[k]` is player k's bit.
    fn new(sub: &Sub, bit: &[u32]) -> Self {
        let m = sub.len();
        let mut att_in: Vec<Vec<(u32, u32)>> = vec![Vec::new(); m];
        let mut sup_in: Vec<Vec<(u32, u32)>> = vec![Vec::new(); m];
        for (k, &(kind, f, t)) in sub.edges.iter().enumerate() {
            let e = (f as u32, bit[k]);
            match kind {
                RelationKind::Attack => att_in[t].push(e),
                RelationKind::Support => sup_in[t].push(e),
            }
        }
        let flatten = |lists: Vec<Vec<(u32, u32)>>| {
            let mut off = vec![0];
            let mut flat = Vec::new();
            for l in lists {
                flat.extend(l);
                off.push(flat.len());
            }
            (off, flat)
        };
        let (att_off, att) = flatten(att_in);
        let (sup_off, sup) = flatten(sup_in);
        Self {
            base: sub.base.clone(),
            att_off,
            att,
            sup_off,
            sup,
        }
    }

    /// σ of node p given its parents' strengths and which edges are on.
    #[inline(always)]
    fn node<S: Semantics>(&self, p: usize, sigma: &[f64], on: impl Fn(u32) -> bool + Copy) -> f64 {
        let att = self.att[self.att_off[p]..self.att_off[p + 1]]
            .iter()
            .filter(move |e| on(e.1))
            .map(|e| sigma[e.0 as usize]);
        let sup = self.sup[self.sup_off[p]..self.sup_off[p + 1]]
            .iter()
            .filter(move |e| on(e.1))
            .map(|e| sigma[e.0 as usize]);
        S::influence(self.base[p], S::energy(att, sup))
    }
}

/// Shapley weights as coefficients by coalition size k: `both[k] = w(k−1) + w(k)` (terms that exist)
/// and `without[k] = w(k)`, with w(s) = s!(n−s−1)!/n! = 1 / (n·C(n−1, s)).
fn weights(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut w = vec![0.0; n];
    let mut binom = 1.0f64; // C(n−1, s)
    for (s, ws) in w.iter_mut().enumerate() {
        *ws = 1.0 / (n as f64 * binom);
        binom = binom * (n - 1 - s) as f64 / (s + 1) as f64;
    }
    let both = (0..=n)
        .map(|k| {
            let a = if k >= 1 { w[k - 1] } else { 0.0 };
            let b = if k < n { w[k] } else { 0.0 };
            a + b
        })
        .collect();
    let without = (0..=n).map(|k| if k < n { w[k] } else { 0.0 }).collect();
    (both, without)
}

/// How a semantics' aggregation treats one side (attackers or supporters): every aggregation in
/// SPEC §2 is E(att, sup) = E(⊕att, ⊕sup) for a commutative ⊕ with identity 0, so the energies of
/// all 2^d subsets of the topic's direct relations follow from one fold each, 2^d steps in all.
pub trait Fold {
    fn op(a: f64, b: f64) -> f64;
}

/// Σ (quadratic energy, Euler-based, MLP-based).
pub struct SumFold;
impl Fold for SumFold {
    #[inline(always)]
    fn op(a: f64, b: f64) -> f64 {
        a + b
    }
}

/// 1 − (1−a)(1−b): products of (1 − σ) (DF-QuAD, squared DF-QuAD).
pub struct ProductFold;
impl Fold for ProductFold {
    #[inline(always)]
    fn op(a: f64, b: f64) -> f64 {
        a + b - a * b
    }
}

/// max (Euler-based top).
pub struct MaxFold;
impl Fold for MaxFold {
    #[inline(always)]
    fn op(a: f64, b: f64) -> f64 {
        a.max(b)
    }
}

/// The exact enumeration of an acyclic subgraph, laid out for the Gray-code sweep.
struct Exact {
    c: Compiled,
    n: usize,
    /// Inner bits 0..d_in: direct relations into the topic.
    d_in: usize,
    /// Bit → player.
    player_of_bit: Vec<usize>,
    /// Outer bit j (mask bit d_in + j) → nodes to recompute, CSR.
    re_off: Vec<usize>,
    re: Vec<u32>,
    topic: usize,
    /// Inner bit j → (source node, is an attack).
    inner_edges: Vec<(u32, bool)>,
    /// The topic's direct relations on outer bits: (source node, mask bit, is an attack).
    outer_direct: Vec<(u32, u32, bool)>,
    /// Inner mask l → its position in the per-mask arrays: l with its d_in bits reversed.
    rev: Vec<u32>,
}

/// One chunk's share of the sums.
struct Partial {
    outer: Vec<f64>,
    inner: Vec<f64>,
    without: f64,
}

impl Exact {
    fn new(sub: &Sub) -> Self {
        let n = sub.edges.len();
        let direct: Vec<usize> = (0..n).filter(|&k| sub.edges[k].2 == sub.topic).collect();
        let d_in = direct.len().min(INNER_MAX);
        let inner: Vec<usize> = direct[..d_in].to_vec();
        // Outer players sorted by the cost of toggling them, so the bits that flip most often
        // (the low ones in Gray-code order) are the cheap ones.
        let mut outer: Vec<(usize, Vec<usize>)> = (0..n)
            .filter(|k| !inner.contains(k))
            .map(|k| {
                let mut list = sub.downstream(k);
                list.retain(|&v| v != sub.topic);
                (k, list)
            })
            .collect();
        let mut indeg = vec![0usize; sub.len()];
        for &(_, _, t) in &sub.edges {
            indeg[t] += 1;
        }
        outer.sort_by_key(|(_, l)| l.iter().map(|&v| indeg[v] + 1).sum::<usize>());
        let mut player_of_bit: Vec<usize> = inner.clone();
        player_of_bit.extend(outer.iter().map(|(k, _)| *k));
        let mut bit = vec![0u32; n];
        for (b, &k) in player_of_bit.iter().enumerate() {
            bit[k] = b as u32;
        }
        let c = Compiled::new(sub, &bit);
        let mut re_off = vec![0];
        let mut re = Vec::new();
        for (_, list) in &outer {
            re.extend(list.iter().map(|&v| v as u32));
            re_off.push(re.len());
        }
        let mut inner_edges = Vec::with_capacity(d_in);
        let mut outer_direct = Vec::new();
        for (b, &k) in player_of_bit.iter().enumerate() {
            let (kind, f, t) = sub.edges[k];
            if t != sub.topic {
                continue;
            }
            let att = kind == RelationKind::Attack;
            if b < d_in {
                inner_edges.push((f as u32, att));
            } else {
                outer_direct.push((f as u32, b as u32, att));
            }
        }
        let rev = (0..1u32 << d_in)
            .map(|l| l.reverse_bits().checked_shr(32 - d_in as u32).unwrap_or(0))
            .collect();
        Self {
            c,
            n,
            d_in,
            player_of_bit,
            re_off,
            re,
            topic: sub.topic,
            inner_edges,
            outer_direct,
            rev,
        }
    }

    fn run<S: Semantics, F: Fold>(&self) -> Vec<f64> {
        let n_out = self.n - self.d_in;
        let outer_masks = 1u64 << n_out;
        let total = 1u64 << self.n;
        // Below ~2^13 coalitions a thread hand-off costs more than it saves.
        let chunks = if total < (1 << 13) {
            1
        } else {
            CHUNKS.min(outer_masks)
        };
        let (both, without) = weights(self.n);
        let v0 = self.c.node::<S>(self.topic, &[], |_| false);
        let bounds = |i: u64| i * outer_masks / chunks;
        let token = interrupt::current();
        let walk = |i: u64| Walk::new(self, bounds(i), bounds(i + 1));
        let run = |group: u64| {
            interrupt::carry(&token, || {
                let lo = group * LANES as u64;
                let hi = (lo + LANES as u64).min(chunks);
                if hi - lo == LANES as u64 {
                    let lanes: [Walk; LANES] = std::array::from_fn(|k| walk(lo + k as u64));
                    self.walk_lanes::<S, F, LANES>(lanes, v0, &both, &without)
                } else {
                    (lo..hi)
                        .flat_map(|i| self.walk_lanes::<S, F, 1>([walk(i)], v0, &both, &without))
                        .collect()
                }
            })
        };
        let groups = chunks.div_ceil(LANES as u64);
        let parts: Vec<Partial> = if groups == 1 {
            run(0)
        } else {
            let groups: Vec<Vec<Partial>> = (0..groups).into_par_iter().map(run).collect();
            groups.into_iter().flatten().collect()
        };
        // Merge in chunk order so results do not depend on scheduling.
        let mut outer = vec![0.0; n_out];
        let mut inner = vec![0.0; 1 << self.d_in];
        let mut wo = 0.0;
        for p in &parts {
            for (a, b) in outer.iter_mut().zip(&p.outer) {
                *a += b;
            }
            for (a, b) in inner.iter_mut().zip(&p.inner) {
                *a += b;
            }
            wo += p.without;
        }
        let mut phi = vec![0.0; self.n];
        // The partial sums are kept at the bit-reversed positions (see `Walk::terms`).
        let inner: Vec<f64> = self.rev.iter().map(|&r| inner[r as usize]).collect();
        for j in 0..self.d_in {
            let s: f64 = (0..inner.len())
                .filter(|l| l >> j & 1 == 1)
                .map(|l| inner[l])
                .sum();
            phi[self.player_of_bit[j]] = s - wo;
        }
        for (j, o) in outer.iter().enumerate() {
            phi[self.player_of_bit[self.d_in + j]] = o - wo;
        }
        phi
    }

    /// Walks `K` chunks side by side, one outer mask of each per step, and returns their
    /// partial sums in chunk order.
    ///
    /// Every floating-point operation on the sums happens in the order of 0.1.0's loop (per
    /// chunk: outer masks in Gray-code order, inner masks ascending), so the Shapley values are
    /// bit-identical with it (`tests/upgrade.rs`). Two things make it faster: the work around
    /// the sums is laid out in straight passes per outer mask (the folds, the topic's values,
    /// their weighted terms), and the two running sums, whose additions each wait for the one
    /// before, are interleaved over `K` chunks, whose sums are independent of each other.
    fn walk_lanes<S: Semantics, F: Fold, const K: usize>(
        &self,
        lanes: [Walk; K],
        v0: f64,
        both: &[f64],
        without: &[f64],
    ) -> Vec<Partial> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.walk_lanes_avx2::<S, F, K>(lanes, v0, both, without) };
        }
        self.walk_lanes_body::<S, F, K>(lanes, v0, both, without)
    }

    /// The same loop compiled for AVX2: the straight passes run four values wide instead of
    /// two. Every operation is the same IEEE operation on the same operands (no fused
    /// multiply-add: Rust never contracts), so the results are the same to the bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn walk_lanes_avx2<S: Semantics, F: Fold, const K: usize>(
        &self,
        lanes: [Walk; K],
        v0: f64,
        both: &[f64],
        without: &[f64],
    ) -> Vec<Partial> {
        self.walk_lanes_body::<S, F, K>(lanes, v0, both, without)
    }

    #[inline(always)]
    fn walk_lanes_body<S: Semantics, F: Fold, const K: usize>(
        &self,
        mut lanes: [Walk; K],
        v0: f64,
        both: &[f64],
        without: &[f64],
    ) -> Vec<Partial> {
        let steps = lanes.iter().map(|w| w.g_hi - w.g_lo).max().unwrap_or(0);
        let coef = Coefficients::new(self, both, without);
        for s in 0..steps {
            if interrupted() {
                break;
            }
            let mut live = [true; K];
            for (w, live) in lanes.iter_mut().zip(&mut live) {
                *live = w.g_lo + s < w.g_hi;
                if *live {
                    w.terms::<S, F>(self, w.g_lo + s, v0, &coef);
                }
            }
            let t = if live.iter().all(|&l| l) {
                sums(&mut lanes, &self.rev)
            } else {
                let mut t = [0.0; K];
                for (k, w) in lanes.iter_mut().enumerate() {
                    if live[k] {
                        t[k] = sums(std::array::from_mut(w), &self.rev)[0];
                    }
                }
                t
            };
            for ((w, &t), &live) in lanes.iter_mut().zip(&t).zip(&live) {
                if live {
                    let mut rest = w.h;
                    while rest != 0 {
                        let j = rest.trailing_zeros() as usize;
                        w.part.outer[j] += t;
                        rest &= rest - 1;
                    }
                }
            }
        }
        lanes.into_iter().map(|w| w.part).collect()
    }
}

/// Walks per group of chunks: four running sums per chunk pair are enough to keep the adder
/// busy (each addition waits about four cycles for the one before in its own sum).
const LANES: usize = 4;

/// The Shapley weights of every coalition, by the outer mask's size kh and the inner mask l:
/// `both[kh·2^d_in + l]` = both(kh + |l|), likewise `without`, so the terms of one outer mask
/// are a straight (vectorised) pass instead of a lookup by |l| per term. The same table serves
/// the bit-reversed positions `Walk` keeps its masks at: reversing l keeps |l|.
struct Coefficients {
    both: Vec<f64>,
    without: Vec<f64>,
}

impl Coefficients {
    fn new(ex: &Exact, both: &[f64], without: &[f64]) -> Self {
        let size = 1usize << ex.d_in;
        let table = |w: &[f64]| -> Vec<f64> {
            (0..=ex.n - ex.d_in)
                .flat_map(|kh| (0..size).map(move |l| w[kh + l.count_ones() as usize]))
                .collect()
        };
        Self {
            both: table(both),
            without: table(without),
        }
    }
}

/// One chunk of outer masks (Gray-code indices `g_lo..g_hi`) being walked: the strengths of the
/// topic's ancestors under the current outer mask `h`, and that mask's terms over all 2^d_in
/// inner masks.
struct Walk {
    g_lo: u64,
    g_hi: u64,
    h: u64,
    sigma: Vec<f64>,
    att_part: Vec<f64>,
    sup_part: Vec<f64>,
    x: Vec<f64>,
    /// The current outer mask's terms per inner mask l (at position rev(l)): both(k)·v and
    /// without(k)·v.
    both_terms: Vec<f64>,
    without_terms: Vec<f64>,
    part: Partial,
}

impl Walk {
    fn new(ex: &Exact, g_lo: u64, g_hi: u64) -> Self {
        let size = 1usize << ex.d_in;
        Self {
            g_lo,
            g_hi,
            h: 0,
            sigma: vec![0.0; ex.c.base.len()],
            att_part: vec![0.0; size],
            sup_part: vec![0.0; size],
            x: vec![0.0; ex.d_in],
            both_terms: vec![0.0; size],
            without_terms: vec![0.0; size],
            part: Partial {
                outer: vec![0.0; ex.n - ex.d_in],
                inner: vec![0.0; size],
                without: 0.0,
            },
        }
    }

    /// Moves to Gray-code index `g` (the first, or one step after the last) and computes its
    /// terms; the inner sums take them at once (each inner mask has a sum of its own).
    #[inline(always)]
    fn terms<S: Semantics, F: Fold>(&mut self, ex: &Exact, g: u64, v0: f64, coef: &Coefficients) {
        let d_in = ex.d_in;
        let m = self.sigma.len();
        if g == self.g_lo {
            self.h = g ^ (g >> 1);
            let mask = self.h << d_in;
            for p in 0..m - 1 {
                self.sigma[p] = ex.c.node::<S>(p, &self.sigma, |b| mask >> b & 1 == 1);
            }
        } else {
            let j = g.trailing_zeros() as usize;
            self.h ^= 1 << j;
            let mask = self.h << d_in;
            for &p in &ex.re[ex.re_off[j]..ex.re_off[j + 1]] {
                let p = p as usize;
                self.sigma[p] = ex.c.node::<S>(p, &self.sigma, |b| mask >> b & 1 == 1);
            }
        }
        let h = self.h;
        let kh = h.count_ones() as usize;
        let hi = h << d_in;
        // The topic's direct relations fixed by h.
        let (mut a0, mut s0) = (0.0, 0.0);
        for &(src, b, att) in &ex.outer_direct {
            if hi >> b & 1 == 1 {
                let v = self.sigma[src as usize];
                if att {
                    a0 = F::op(a0, v);
                } else {
                    s0 = F::op(s0, v);
                }
            }
        }
        for (xj, &(src, _)) in self.x.iter_mut().zip(&ex.inner_edges) {
            *xj = self.sigma[src as usize];
        }
        let size = self.att_part.len();
        self.att_part[0] = a0;
        self.sup_part[0] = s0;
        // Inner subset l folds its lowest relation j onto l without it (0.1.0's order of
        // operations). The arrays hold mask l at position rev(l), where l's lowest bit is the
        // highest: so bit p = d_in−1−j fills positions 2^p..2^(p+1) from 0..2^p, a contiguous
        // (vectorised) pass per bit, one side folding and the other copied.
        let (att, sup) = (&mut self.att_part[..], &mut self.sup_part[..]);
        for p in 0..d_in {
            let j = d_in - 1 - p;
            let half = 1usize << p;
            let xj = self.x[j];
            let (grow, keep) = if ex.inner_edges[j].1 {
                (&mut *att, &mut *sup)
            } else {
                (&mut *sup, &mut *att)
            };
            let (from, to) = grow[..2 * half].split_at_mut(half);
            for (t, &f) in to.iter_mut().zip(from.iter()) {
                *t = F::op(f, xj);
            }
            keep.copy_within(0..half, half);
        }
        let tau = ex.c.base[ex.topic];
        // The topic's value and both terms of every inner mask in one pass (each value is read
        // once, from registers).
        let (att, sup) = (&self.att_part[..size], &self.sup_part[..size]);
        let (bk, wk) = (
            &coef.both[kh * size..][..size],
            &coef.without[kh * size..][..size],
        );
        let (cs, ws) = (
            &mut self.both_terms[..size],
            &mut self.without_terms[..size],
        );
        let inner = &mut self.part.inner[..size];
        for i in 0..size {
            let v = S::influence(
                tau,
                S::energy(std::iter::once(att[i]), std::iter::once(sup[i])),
            ) - v0;
            let c = bk[i] * v;
            cs[i] = c;
            inner[i] += c;
            ws[i] = v * wk[i];
        }
    }
}

/// Per lane, the outer mask's sum of its both-terms (from 0.0, inner masks ascending), and its
/// without-terms added to the chunk's running sum in the same order; mask l's terms are at
/// position `rev[l]`.
#[inline(always)]
fn sums<const K: usize>(lanes: &mut [Walk; K], rev: &[u32]) -> [f64; K] {
    let size = lanes[0].both_terms.len();
    let c: [&[f64]; K] = std::array::from_fn(|k| &lanes[k].both_terms[..size]);
    let d: [&[f64]; K] = std::array::from_fn(|k| &lanes[k].without_terms[..size]);
    let mut t = [0.0; K];
    let mut wo: [f64; K] = std::array::from_fn(|k| lanes[k].part.without);
    for &r in &rev[..size] {
        let r = r as usize;
        for k in 0..K {
            t[k] += c[k][r];
            wo[k] += d[k][r];
        }
    }
    for (w, wo) in lanes.iter_mut().zip(wo) {
        w.part.without = wo;
    }
    t
}

/// σ(topic) of the subgraph with only the edges `on` selects, by the general solver (RK4 when the
/// remaining edges still form a cycle).
fn value_general(sub: &Sub, kind: SemanticsKind, on: impl Fn(usize) -> bool) -> f64 {
    let edges: Vec<(RelationKind, usize, usize)> = sub
        .edges
        .iter()
        .enumerate()
        .filter(|(k, _)| on(*k))
        .map(|(_, e)| *e)
        .collect();
    let t = Topology::from_edges(sub.len(), edges.iter().copied());
    t.solve(kind, &sub.base, None, &SolverOptions::default())
        .strengths[sub.topic]
}

/// Exact values on a cyclic subgraph: every coalition solved on its own (slow, but correct).
fn exact_cyclic(sub: &Sub, kind: SemanticsKind) -> Vec<f64> {
    let n = sub.edges.len();
    let (both, without) = weights(n);
    let v0 = value_general(sub, kind, |_| false);
    let total = 1u64 << n;
    let chunks = CHUNKS.min(total);
    let token = interrupt::current();
    let parts: Vec<(Vec<f64>, f64)> = (0..chunks)
        .into_par_iter()
        .map(|i| {
            interrupt::carry(&token, || {
                let mut acc = vec![0.0; n];
                let mut wo = 0.0;
                for mask in i * total / chunks..(i + 1) * total / chunks {
                    if interrupted() {
                        break;
                    }
                    let v = value_general(sub, kind, |k| mask >> k & 1 == 1) - v0;
                    let size = mask.count_ones() as usize;
                    for (k, a) in acc.iter_mut().enumerate() {
                        if mask >> k & 1 == 1 {
                            *a += both[size] * v;
                        }
                    }
                    wo += without[size] * v;
                }
                (acc, wo)
            })
        })
        .collect();
    let mut phi = vec![0.0; n];
    let mut wo = 0.0;
    for (acc, w) in &parts {
        for (a, b) in phi.iter_mut().zip(acc) {
            *a += b;
        }
        wo += w;
    }
    phi.iter_mut().for_each(|p| *p -= wo);
    phi
}

/// Fills `out[k]` with player k's marginal contribution along permutation `perm`, and returns the
/// work it took in [`super::cost`]'s units (strengths recomputed plus relations read).
trait Marginals: Sync {
    fn marginals(&self, perm: &[usize], out: &mut [f64]) -> u64;
}

/// Acyclic: add edges one by one, recomputing only the nodes whose inputs each addition changes
/// (in topological order, stopping where a strength does not move), so a step costs what it moves
/// rather than everything downstream of it.
struct AcyclicMarginals<S> {
    c: Compiled,
    /// Out-edges of each local node as (player, target), CSR.
    out_off: Vec<u32>,
    out: Vec<(u32, u32)>,
    targets: Vec<u32>,
    sigma0: Vec<f64>,
    topic: usize,
    _s: std::marker::PhantomData<fn() -> S>,
}

impl<S: Semantics> AcyclicMarginals<S> {
    fn new(sub: &Sub) -> Self {
        let n = sub.edges.len();
        let m = sub.len();
        let bit: Vec<u32> = (0..n as u32).collect();
        let c = Compiled::new(sub, &bit);
        let mut sigma0 = vec![0.0; m];
        for p in 0..m {
            sigma0[p] = c.node::<S>(p, &sigma0, |_| false);
        }
        let mut out_off = vec![0u32; m + 1];
        for &(_, f, _) in &sub.edges {
            out_off[f + 1] += 1;
        }
        for i in 0..m {
            out_off[i + 1] += out_off[i];
        }
        let mut out = vec![(0u32, 0u32); n];
        let mut fill = out_off.clone();
        for (k, &(_, f, t)) in sub.edges.iter().enumerate() {
            out[fill[f] as usize] = (k as u32, t as u32);
            fill[f] += 1;
        }
        Self {
            c,
            out_off,
            out,
            targets: sub.edges.iter().map(|e| e.2 as u32).collect(),
            sigma0,
            topic: sub.topic,
            _s: std::marker::PhantomData,
        }
    }
}

impl<S: Semantics> Marginals for AcyclicMarginals<S> {
    fn marginals(&self, perm: &[usize], out: &mut [f64]) -> u64 {
        let mut work = 0u64;
        let mut on = vec![false; perm.len()];
        let mut sigma = self.sigma0.clone();
        let mut queue = TopoQueue::new(sigma.len());
        let mut prev = sigma[self.topic];
        for &k in perm {
            // Every step: late in a permutation one step may move most of a large graph.
            if interrupted() {
                return work;
            }
            on[k] = true;
            queue.push(self.targets[k] as usize);
            // Local nodes are numbered topologically: the smallest queued one has final inputs.
            while let Some(p) = queue.pop() {
                work += self.c.cost(p);
                let new = self.c.node::<S>(p, &sigma, |b| on[b as usize]);
                if new.to_bits() == sigma[p].to_bits() {
                    continue;
                }
                sigma[p] = new;
                for &(e, c) in &self.out[self.out_off[p] as usize..self.out_off[p + 1] as usize] {
                    if on[e as usize] {
                        queue.push(c as usize);
                    }
                }
            }
            let v = sigma[self.topic];
            out[k] = v - prev;
            prev = v;
        }
        work
    }
}

/// Cyclic: every prefix solved by the general solver.
struct CyclicMarginals<'a> {
    sub: &'a Sub,
    kind: SemanticsKind,
}

impl Marginals for CyclicMarginals<'_> {
    fn marginals(&self, perm: &[usize], out: &mut [f64]) -> u64 {
        let mut on = vec![false; perm.len()];
        let mut prev = value_general(self.sub, self.kind, |_| false);
        // At least one pass over the subgraph per prefix (RK4 takes many).
        let pass = (self.sub.len() + self.sub.edges.len()) as u64;
        let mut work = pass;
        for &k in perm {
            if interrupted() {
                return work;
            }
            work += pass;
            on[k] = true;
            let v = value_general(self.sub, self.kind, |j| on[j]);
            out[k] = v - prev;
            prev = v;
        }
        work
    }
}

/// Running sums of the antithetic-pair averages y = (m(π) + m(reverse π)) / 2.
#[derive(Clone)]
struct Moments {
    pairs: u64,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    /// Work spent drawing them ([`Marginals::marginals`]' units).
    work: u64,
}

impl Moments {
    fn new(n: usize) -> Self {
        Self {
            pairs: 0,
            sum: vec![0.0; n],
            sumsq: vec![0.0; n],
            work: 0,
        }
    }

    fn add(&mut self, other: &Moments) {
        self.pairs += other.pairs;
        self.work += other.work;
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            *a += b;
        }
        for (a, b) in self.sumsq.iter_mut().zip(&other.sumsq) {
            *a += b;
        }
    }

    fn mean(&self) -> Vec<f64> {
        let k = self.pairs as f64;
        self.sum.iter().map(|s| s / k).collect()
    }

    /// Standard error of each mean: sqrt(sample variance of y / pairs).
    fn std_error(&self) -> Vec<f64> {
        let k = self.pairs as f64;
        if self.pairs < 2 {
            return vec![0.0; self.sum.len()];
        }
        self.sum
            .iter()
            .zip(&self.sumsq)
            .map(|(s, q)| {
                let var = ((q - s * s / k) / (k - 1.0)).max(0.0);
                (var / k).sqrt()
            })
            .collect()
    }
}

/// `pairs` antithetic pairs from batch `b`'s own RNG stream, fewer (at least one) once their work
/// reaches `allowance`: a function of the stream alone, so the result stays reproducible.
fn batch(
    game: &dyn Marginals,
    n: usize,
    seed: u64,
    stream: u64,
    (b, pairs, allowance): (u64, u64, u64),
) -> Moments {
    // Distinct, reproducible stream per (seed, topic, batch).
    let mut rng = Pcg64::seed_from_u64(
        seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xD1B5_4A32_D192_ED03),
    );
    let mut m = Moments::new(n);
    let mut perm: Vec<usize> = (0..n).collect();
    let mut fwd = vec![0.0; n];
    let mut rev = vec![0.0; n];
    for _ in 0..pairs {
        if interrupted() || (m.pairs > 0 && m.work >= allowance) {
            break;
        }
        // A uniform permutation: every coalition size, including the largest, is reachable (unlike
        // drawing sizes with randrange(0, n−1)).
        perm.shuffle(&mut rng);
        m.work += game.marginals(&perm, &mut fwd);
        perm.reverse();
        m.work += game.marginals(&perm, &mut rev);
        for k in 0..n {
            let y = 0.5 * (fwd[k] + rev[k]);
            m.sum[k] += y;
            m.sumsq[k] += y * y;
        }
        m.pairs += 1;
    }
    m
}

/// Monte Carlo permutation sampling: (means, standard errors, permutations) per player.
fn sample(
    sub: &Sub,
    kind: SemanticsKind,
    budget: &Budget,
    stream: u64,
) -> (Vec<f64>, Vec<f64>, u64) {
    let n = sub.edges.len();
    let game: Box<dyn Marginals> = if sub.acyclic {
        with_semantics!(kind, S => Box::new(AcyclicMarginals::<S>::new(sub)) as Box<dyn Marginals>)
    } else {
        Box::new(CyclicMarginals { sub, kind })
    };
    let game = game.as_ref();
    let cap = if sub.acyclic {
        MAX_SAMPLES
    } else {
        MAX_SAMPLES_CYCLIC
    };
    let (target_pairs, adaptive) = match budget.samples {
        Some(s) => (s.min(cap).div_ceil(2).max(2), false),
        None => (cap / 2, true),
    };
    let round = ROUND_BATCHES;
    let mut total = Moments::new(n);
    let mut next_batch = 0u64;
    // Whatever the target or the fixed count asks, a topic never takes more than MAX_SAMPLE_WORK:
    // the standard errors then say how precise the estimate is.
    let mut drawn_pairs = 0u64;
    while drawn_pairs < target_pairs && total.work < MAX_SAMPLE_WORK {
        let batches: Vec<(u64, u64)> = (0..round)
            .map(|i| next_batch + i)
            .map(|b| {
                let start = b * BATCH_PAIRS;
                (b, BATCH_PAIRS.min(target_pairs.saturating_sub(start)))
            })
            .filter(|&(_, p)| p > 0)
            .collect();
        if batches.is_empty() {
            break;
        }
        let allowance = (MAX_SAMPLE_WORK - total.work) / batches.len() as u64;
        drawn_pairs += batches.iter().map(|&(_, p)| p).sum::<u64>();
        next_batch += round;
        let token = interrupt::current();
        let parts: Vec<Moments> = batches
            .par_iter()
            .map(|&(b, p)| {
                interrupt::carry(&token, || {
                    batch(game, n, budget.seed, stream, (b, p, allowance))
                })
            })
            .collect();
        if interrupted() {
            break;
        }
        for p in &parts {
            total.add(p);
        }
        if adaptive && 2 * total.pairs >= MIN_SAMPLES {
            let worst = total.std_error().into_iter().fold(0.0, f64::max);
            if worst <= budget.target_std_error {
                break;
            }
        }
    }
    (total.mean(), total.std_error(), 2 * total.pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(kind: RelationKind, from: usize, to: usize) -> Relation {
        Relation { kind, from, to }
    }

    /// The AVX2 build of the exact loop must give the portable build's sums to the bit, for every
    /// semantics (the results are stored and served again after upgrades).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_loop_is_the_portable_loop_to_the_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: only the portable loop runs here");
            return;
        }
        // Topic 0 with five direct relations (inner bits) and nine further relations upstream.
        let kinds = [RelationKind::Attack, RelationKind::Support];
        let mut relations = Vec::new();
        for a in 1..=5 {
            relations.push(rel(kinds[a % 2], a, 0));
        }
        for (k, (from, to)) in [
            (6, 1),
            (7, 1),
            (8, 2),
            (9, 3),
            (6, 3),
            (10, 4),
            (11, 6),
            (12, 7),
            (13, 9),
        ]
        .into_iter()
        .enumerate()
        {
            relations.push(rel(kinds[k % 2], from, to));
        }
        let base: Vec<f64> = (0..14)
            .map(|i| 0.05 + 0.9 * (i as f64 * 0.37).fract())
            .collect();
        let sub = Sub::new(&base, &relations, 0);
        let ex = Exact::new(&sub);
        assert_eq!((ex.n, ex.d_in), (14, 5));
        let (both, without) = weights(ex.n);
        let outer = 1u64 << (ex.n - ex.d_in);
        let lanes = || -> [Walk; LANES] {
            std::array::from_fn(|k| {
                let k = k as u64;
                Walk::new(
                    &ex,
                    k * outer / LANES as u64,
                    (k + 1) * outer / LANES as u64,
                )
            })
        };
        for kind in SemanticsKind::ALL {
            let (portable, avx2) = with_semantics!(kind, S => with_fold!(kind, F => {
                let v0 = ex.c.node::<S>(ex.topic, &[], |_| false);
                let portable = ex.walk_lanes_body::<S, F, LANES>(lanes(), v0, &both, &without);
                // SAFETY: AVX2 was detected above.
                let avx2 = unsafe { ex.walk_lanes_avx2::<S, F, LANES>(lanes(), v0, &both, &without) };
                (portable, avx2)
            }));
            let bits = |parts: &[Partial]| -> Vec<u64> {
                parts
                    .iter()
                    .flat_map(|p| p.outer.iter().chain(&p.inner).chain([&p.without]))
                    .map(|x| x.to_bits())
                    .collect()
            };
            assert_eq!(bits(&portable), bits(&avx2), "{kind}");
            assert!(
                bits(&portable).iter().any(|&b| b != 0),
                "{kind}: the sums are not all zero"
            );
        }
    }

    #[test]
    fn weights_sum_to_one_per_player() {
        // Σ_s C(n−1, s)·w(s) = 1: the weights of one player's marginals form a distribution.
        for n in 1..12usize {
            let (_, without) = weights(n);
            let mut binom = 1.0;
            let mut total = 0.0;
            for (s, w) in without.iter().take(n).enumerate() {
                total += binom * w;
                binom = binom * (n - 1 - s) as f64 / (s + 1) as f64;
            }
            assert!((total - 1.0).abs() < 1e-12, "{n}: {total}");
        }
    }

    #[test]
    fn folds_agree_with_each_semantics_energy() {
        // E(att, sup) must equal E(⊕att, ⊕sup) for the fold assigned to every semantics; the
        // regrouping changes rounding only (hence 1e-14 on values of size ≤ 3).
        let sides: [&[f64]; 5] = [&[], &[0.3], &[0.2, 0.7], &[0.9, 0.1, 0.5], &[1.0, 0.0, 0.4]];
        fn fold<F: Fold>(xs: &[f64]) -> f64 {
            xs.iter().fold(0.0, |a, &b| F::op(a, b))
        }
        for kind in SemanticsKind::ALL {
            for att in sides {
                for sup in sides {
                    let (direct, folded) = with_semantics!(kind, S => with_fold!(kind, F => (
                        S::energy(att.iter().copied(), sup.iter().copied()),
                        S::energy(std::iter::once(fold::<F>(att)), std::iter::once(fold::<F>(sup))),
                    )));
                    assert!((direct - folded).abs() < 1e-14, "{kind} {att:?} {sup:?}");
                }
            }
        }
    }

    #[test]
    fn single_attack_by_hand() {
        // a (0.5) attacks t (0.5): φ = σ(t) − τ(t) = 0.4 − 0.5 (E = −0.5, h = 0.2).
        let r = [rel(RelationKind::Attack, 0, 1)];
        let b = Budget {
            exact_limit: 24,
            target_std_error: 0.005,
            samples: None,
            seed: 1,
        };
        let a = attribute(&[0.5, 0.5], &r, 1, SemanticsKind::QuadraticEnergy, &b);
        assert!((a.contributions[0] + 0.1).abs() < 1e-15);
        assert_eq!(a.players, 1);
        // For topic a the relation is a null player.
        let a = attribute(&[0.5, 0.5], &r, 0, SemanticsKind::QuadraticEnergy, &b);
        assert_eq!(a.contributions[0], 0.0);
        assert_eq!(a.players, 0);
    }

    #[test]
    fn two_supporters_of_a_chain_by_hand() {
        // b supports t, a supports b, all 0.5, quadratic energy.
        // v(∅) = 0.5; v({b→t}) = σ(t | E=0.5) = 0.6; v({a→b}) = 0.5 (b's change cannot reach t);
        // v(both): σ(b) = 0.6, E(t) = 0.6 → h = 0.36/1.36, σ(t) = 0.5 + 0.5·h.
        let r = [
            rel(RelationKind::Support, 0, 1),
            rel(RelationKind::Support, 1, 2),
        ];
        let b = Budget {
            exact_limit: 24,
            target_std_error: 0.005,
            samples: None,
            seed: 1,
        };
        let a = attribute(&[0.5; 3], &r, 2, SemanticsKind::QuadraticEnergy, &b);
        let full = 0.5 + 0.5 * 0.36 / 1.36;
        let phi_ab = 0.5 * (0.0 + (full - 0.6));
        let phi_bt = 0.5 * (0.1 + (full - 0.5));
        assert!((a.contributions[0] - phi_ab).abs() < 1e-15);
        assert!((a.contributions[1] - phi_bt).abs() < 1e-15);
    }
}
