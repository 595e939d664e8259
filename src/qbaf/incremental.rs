//! Incremental re-evaluation of an acyclic QBAF: after one argument is switched on or off or its
//! base score changes, only the strengths downstream of it can change, and only those whose
//! inputs did change are recomputed (in topological order). Every recomputed strength is the same
//! function of the same inputs as in the full pass ([`Topology::pass`]), so the results are equal
//! to the bit; the cost of a change is the size of what it actually moves, not of the graph.
//!
//! Used where one evaluation follows another with a single difference: permutation sampling of
//! argument Shapley values (one argument added per step), removal contributions (one argument
//! removed, then restored) and counterfactual probes (one base score moved).

use super::semantics::Semantics;
use super::solve::Topology;

/// Strengths by position of an acyclic topology under a changing activation and base scores.
pub struct Propagator<'t, S> {
    t: &'t Topology,
    /// Children of each position (the targets of its relations), CSR.
    child_off: Vec<u32>,
    child: Vec<u32>,
    pub base: Vec<f64>,
    pub active: Vec<bool>,
    pub sigma: Vec<f64>,
    queue: TopoQueue,
    /// (position, previous σ) of every strength changed since the last [`Propagator::mark`], when
    /// recording.
    undo: Vec<(u32, f64)>,
    recording: bool,
    /// Strengths recomputed plus relations read so far (`explain::cost`'s units).
    pub work: u64,
    _s: std::marker::PhantomData<fn() -> S>,
}

impl<'t, S: Semantics> Propagator<'t, S> {
    /// Evaluates the full pass once (`base` and `active` by position).
    pub fn new(t: &'t Topology, base: Vec<f64>, active: Vec<bool>) -> Self {
        debug_assert!(t.is_acyclic());
        let n = t.len();
        let mut count = vec![0u32; n + 1];
        for p in 0..n {
            for &q in t.attackers(p).iter().chain(t.supporters(p)) {
                count[q as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut child = vec![0u32; count[n] as usize];
        let mut fill = count.clone();
        for p in 0..n {
            for &q in t.attackers(p).iter().chain(t.supporters(p)) {
                child[fill[q as usize] as usize] = p as u32;
                fill[q as usize] += 1;
            }
        }
        let mut sigma = vec![0.0; n];
        t.pass::<S>(&base, Some(&active), &mut sigma);
        Self {
            t,
            child_off: count,
            child,
            base,
            active,
            sigma,
            queue: TopoQueue::new(n),
            undo: Vec::new(),
            recording: false,
            work: 0,
            _s: std::marker::PhantomData,
        }
    }

    /// Sets the whole activation at once and recomputes every strength with one pass (cheaper
    /// than one change at a time when many change).
    pub fn reset(&mut self, active: Vec<bool>) {
        self.active = active;
        self.t
            .pass::<S>(&self.base, Some(&self.active), &mut self.sigma);
        self.work += (self.t.len() + self.child.len()) as u64;
    }

    /// Switches position `p` on or off and updates every strength it moves.
    pub fn set_active(&mut self, p: usize, on: bool) {
        if self.active[p] != on {
            self.active[p] = on;
            self.push(p);
            self.propagate();
        }
    }

    /// Sets the base score of position `p` and updates every strength it moves.
    pub fn set_base(&mut self, p: usize, base: f64) {
        if self.base[p] != base {
            self.base[p] = base;
            self.push(p);
            self.propagate();
        }
    }

    /// Starts recording changes so that [`Propagator::restore`] can take them back.
    pub fn mark(&mut self) {
        self.undo.clear();
        self.recording = true;
    }

    /// Puts back every strength changed since [`Propagator::mark`] (the caller restores the
    /// activation or base score it changed).
    pub fn restore(&mut self) {
        while let Some((p, v)) = self.undo.pop() {
            self.sigma[p as usize] = v;
        }
        self.recording = false;
    }

    fn push(&mut self, p: usize) {
        self.queue.push(p);
    }

    fn propagate(&mut self) {
        // Positions are a topological order: the smallest queued one has all its inputs final.
        while let Some(p) = self.queue.pop() {
            self.work += 1 + (self.t.attackers(p).len() + self.t.supporters(p).len()) as u64;
            let new = if self.active[p] {
                self.t.strength_at::<S>(p, self.base[p], &self.sigma)
            } else {
                0.0
            };
            if new.to_bits() == self.sigma[p].to_bits() {
                continue;
            }
            if self.recording {
                self.undo.push((p as u32, self.sigma[p]));
            }
            self.sigma[p] = new;
            for i in self.child_off[p]..self.child_off[p + 1] {
                let c = self.child[i as usize] as usize;
                if self.active[c] {
                    self.push(c);
                }
            }
        }
    }
}

/// The positions waiting to be recomputed, smallest first, as a bit set: a recomputed position
/// only queues its children, which come later in a topological order, so the scan for the next
/// one moves forward through the words (a binary heap paid a logarithm per position instead).
pub struct TopoQueue {
    words: Vec<u64>,
    /// Every queued position is at or above `64 * cursor`.
    cursor: usize,
}

impl TopoQueue {
    pub fn new(n: usize) -> Self {
        Self {
            words: vec![0; n.div_ceil(64)],
            cursor: n.div_ceil(64),
        }
    }

    /// Queues `p` (once, however often it is pushed before it is popped).
    #[inline]
    pub fn push(&mut self, p: usize) {
        let w = p / 64;
        self.words[w] |= 1 << (p % 64);
        self.cursor = self.cursor.min(w);
    }

    /// The smallest queued position, taken out of the queue.
    #[inline]
    pub fn pop(&mut self) -> Option<usize> {
        while let Some(&word) = self.words.get(self.cursor) {
            if word != 0 {
                let b = word.trailing_zeros() as usize;
                self.words[self.cursor] = word & (word - 1);
                return Some(self.cursor * 64 + b);
            }
            self.cursor += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qbaf::semantics::SemanticsKind;
    use crate::with_semantics;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_queue_pops_each_position_once_smallest_first() {
        let mut q = TopoQueue::new(200);
        for p in [130, 5, 64, 5, 199, 63] {
            q.push(p);
        }
        assert_eq!(q.pop(), Some(5));
        // A push below what was popped is still found first.
        q.push(0);
        let rest: Vec<usize> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(rest, [0, 63, 64, 130, 199]);
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn every_change_gives_the_full_pass_to_the_bit() {
        for kind in SemanticsKind::ALL {
            with_semantics!(kind, S => {
                for seed in 0..5 {
                    let (f, _) = crate::explain::stops::framework(60, 3, seed);
                    let q = f.qbaf();
                    let t = Topology::new(q);
                    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed + 100);
                    let base = t.to_positions(q.base_scores());
                    let mut pr = Propagator::<S>::new(&t, base, vec![true; t.len()]);
                    for _ in 0..200 {
                        let p = rng.random_range(0..t.len());
                        if rng.random_bool(0.5) {
                            let on = !pr.active[p];
                            pr.set_active(p, on);
                        } else {
                            pr.set_base(p, rng.random_range(0.0..1.0));
                        }
                        let mut full = vec![0.0; t.len()];
                        t.pass::<S>(&pr.base, Some(&pr.active), &mut full);
                        assert_eq!(full, pr.sigma, "{kind}");
                    }
                    // A change taken back leaves every strength as it was.
                    let before = pr.sigma.clone();
                    pr.mark();
                    let on = !pr.active[0];
                    pr.set_active(0, on);
                    pr.active[0] = !on;
                    pr.restore();
                    assert_eq!(before, pr.sigma, "{kind}");
                }
            });
        }
    }
}
