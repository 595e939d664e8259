//! Computing strengths. Acyclic graphs: one pass in topological order, O(|A| + |R|), exact.
//! Cyclic graphs: the continuous system dσ/dt = f(σ) − σ from σ(0) = τ, integrated with RK4
//! (Potyka 2018) until max |dσ/dt| < ε or a step cap is hit.

use super::graph::{Qbaf, RelationKind};
use super::pages::{copied, zeroed};
use super::semantics::{Semantics, SemanticsKind};
use crate::with_semantics;

/// Parameters of the cyclic solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// RK4 step size h.
    pub step: f64,
    /// Stop once max |dσ/dt| < epsilon.
    pub epsilon: f64,
    /// Give up (returning `converged: false`) after this many steps.
    pub max_steps: u32,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            step: 0.1,
            epsilon: 1e-10,
            max_steps: 100_000,
        }
    }
}

/// Strengths σ by argument index, with how the solver got them.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub strengths: Vec<f64>,
    /// Whether the tolerance was reached (always true on acyclic graphs).
    pub converged: bool,
    /// Topological passes (1 on acyclic graphs) or RK4 steps (cyclic graphs).
    pub iterations: u32,
}

/// The incoming-edge structure of a QBAF laid out for fast evaluation.
///
/// Arguments are renumbered by *position*: on an acyclic graph positions follow a topological order,
/// so one sweep over positions computes every strength after all of its parents. Incoming edges of
/// position p are `src[off[p]..mid[p]]` (attackers) then `src[mid[p]..off[p+1]]` (supporters), stored
/// as source positions.
#[derive(Clone, Debug)]
pub struct Topology {
    order: Vec<u32>,
    pos: Vec<u32>,
    off: Vec<u32>,
    mid: Vec<u32>,
    src: Vec<u32>,
    cycle: Option<Vec<usize>>,
}

impl Topology {
    /// Builds the layout; O(|A| + |R|).
    pub fn new(qbaf: &Qbaf) -> Self {
        Self::from_edges(
            qbaf.len(),
            qbaf.relations().iter().map(|r| (r.kind, r.from, r.to)),
        )
    }

    /// Builds the layout from raw edges `(kind, from, to)` over `n` arguments.
    pub fn from_edges(
        n: usize,
        edges: impl Iterator<Item = (RelationKind, usize, usize)> + Clone,
    ) -> Self {
        // Kahn's algorithm over out-edges.
        let mut indeg = zeroed(n);
        let mut out_count = zeroed(n + 1);
        for (_, f, t) in edges.clone() {
            indeg[t] += 1;
            out_count[f + 1] += 1;
        }
        for i in 0..n {
            out_count[i + 1] += out_count[i];
        }
        let mut out = zeroed(out_count[n] as usize);
        let mut fill = copied(&out_count);
        for (_, f, t) in edges.clone() {
            out[fill[f] as usize] = t as u32;
            fill[f] += 1;
        }
        let mut remaining = copied(&indeg);
        let mut order: Vec<u32> = (0..n as u32)
            .filter(|&v| remaining[v as usize] == 0)
            .collect();
        let mut head = 0;
        while head < order.len() {
            let v = order[head] as usize;
            head += 1;
            for &t in &out[out_count[v] as usize..out_count[v + 1] as usize] {
                remaining[t as usize] -= 1;
                if remaining[t as usize] == 0 {
                    order.push(t);
                }
            }
        }
        let cycle = if order.len() < n {
            let cycle = find_cycle(n, &remaining, edges.clone());
            // Cyclic: positions are plain indices; RK4 does not need an order.
            order = (0..n as u32).collect();
            Some(cycle)
        } else {
            None
        };
        let mut pos = zeroed(n);
        for (p, &v) in order.iter().enumerate() {
            pos[v as usize] = p as u32;
        }
        // Incoming CSR by position, attacks before supports.
        let mut att = zeroed(n);
        let mut sup = zeroed(n);
        for (k, _, t) in edges.clone() {
            let p = pos[t] as usize;
            match k {
                RelationKind::Attack => att[p] += 1,
                RelationKind::Support => sup[p] += 1,
            }
        }
        let mut off = zeroed(n + 1);
        let mut mid = zeroed(n);
        for p in 0..n {
            mid[p] = off[p] + att[p];
            off[p + 1] = mid[p] + sup[p];
        }
        let mut src = zeroed(off[n] as usize);
        let mut fa = copied(&off[..n]);
        let mut fs = copied(&mid);
        for (k, f, t) in edges {
            let p = pos[t] as usize;
            let slot = match k {
                RelationKind::Attack => &mut fa[p],
                RelationKind::Support => &mut fs[p],
            };
            src[*slot as usize] = pos[f];
            *slot += 1;
        }
        Self {
            order,
            pos,
            off,
            mid,
            src,
            cycle,
        }
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    pub fn is_acyclic(&self) -> bool {
        self.cycle.is_none()
    }

    /// The members of one cycle, in edge order, when the graph is cyclic.
    pub fn cycle(&self) -> Option<&[usize]> {
        self.cycle.as_deref()
    }

    /// Position → argument index (a topological order on acyclic graphs).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Argument index → position.
    pub fn position(&self, arg: usize) -> usize {
        self.pos[arg] as usize
    }

    /// Attacker positions of position `p`.
    #[inline]
    pub fn attackers(&self, p: usize) -> &[u32] {
        &self.src[self.off[p] as usize..self.mid[p] as usize]
    }

    /// Supporter positions of position `p`.
    #[inline]
    pub fn supporters(&self, p: usize) -> &[u32] {
        &self.src[self.mid[p] as usize..self.off[p + 1] as usize]
    }

    /// Reorders a per-argument vector into positions.
    pub fn to_positions<T: Copy>(&self, by_arg: &[T]) -> Vec<T> {
        self.order.iter().map(|&v| by_arg[v as usize]).collect()
    }

    /// Reorders a per-position vector back into argument indices.
    pub fn to_arguments<T: Copy + Default>(&self, by_pos: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); by_pos.len()];
        for (p, &v) in self.order.iter().enumerate() {
            out[v as usize] = by_pos[p];
        }
        out
    }

    /// σ of position `p` from the current strengths (by position).
    #[inline]
    pub fn strength_at<S: Semantics>(&self, p: usize, base: f64, sigma: &[f64]) -> f64 {
        let a = self.attackers(p).iter().map(|&q| sigma[q as usize]);
        let s = self.supporters(p).iter().map(|&q| sigma[q as usize]);
        S::influence(base, S::energy(a, s))
    }

    /// The acyclic pass over positions: `sigma[p]` for every position. With `active`, inactive
    /// positions get σ = 0, which every semantics here treats as absent (sum adds 0, product multiplies
    /// by 1, max ignores 0), so masking equals removing the argument with its relations.
    ///
    /// Panics in debug builds if the graph is cyclic.
    #[inline]
    pub fn pass<S: Semantics>(&self, base: &[f64], active: Option<&[bool]>, sigma: &mut [f64]) {
        debug_assert!(self.is_acyclic());
        match active {
            None => {
                for p in 0..self.order.len() {
                    sigma[p] = self.strength_at::<S>(p, base[p], sigma);
                }
            }
            Some(active) => {
                for p in 0..self.order.len() {
                    sigma[p] = if active[p] {
                        self.strength_at::<S>(p, base[p], sigma)
                    } else {
                        0.0
                    };
                }
            }
        }
    }

    /// Solves for every argument (by argument index), choosing the acyclic pass or RK4.
    pub fn solve(
        &self,
        kind: SemanticsKind,
        base_by_arg: &[f64],
        active_by_arg: Option<&[bool]>,
        opts: &SolverOptions,
    ) -> Solution {
        let base = self.to_positions(base_by_arg);
        let active = active_by_arg.map(|a| self.to_positions(a));
        let mut sigma = vec![0.0; base.len()];
        let (converged, iterations) = with_semantics!(kind, S => {
            if self.is_acyclic() {
                self.pass::<S>(&base, active.as_deref(), &mut sigma);
                (true, 1)
            } else {
                self.rk4::<S>(&base, active.as_deref(), opts, &mut sigma)
            }
        });
        Solution {
            strengths: self.to_arguments(&sigma),
            converged,
            iterations,
        }
    }

    /// dσ/dt = f(σ) − σ, written into `out`.
    fn derivative<S: Semantics>(
        &self,
        base: &[f64],
        active: Option<&[bool]>,
        sigma: &[f64],
        out: &mut [f64],
    ) {
        for p in 0..sigma.len() {
            out[p] = if active.is_none_or(|a| a[p]) {
                self.strength_at::<S>(p, base[p], sigma) - sigma[p]
            } else {
                0.0
            };
        }
    }

    /// Classic RK4 from σ(0) = τ; returns (converged, steps). Like Uncertainpy's
    /// `approximate_solution`, every step moves σ by h·(k1 + 2k2 + 2k3 + k4)/6 and the solver stops
    /// after the first step whose averaged slope is below ε in every argument (so at least one step).
    fn rk4<S: Semantics>(
        &self,
        base: &[f64],
        active: Option<&[bool]>,
        opts: &SolverOptions,
        sigma: &mut [f64],
    ) -> (bool, u32) {
        let n = base.len();
        for p in 0..n {
            sigma[p] = if active.is_none_or(|a| a[p]) {
                base[p]
            } else {
                0.0
            };
        }
        let h = opts.step;
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut tmp = vec![0.0; n];
        for step in 1..=opts.max_steps {
            if super::interrupt::interrupted() {
                return (false, step);
            }
            self.derivative::<S>(base, active, sigma, &mut k1);
            for p in 0..n {
                tmp[p] = sigma[p] + 0.5 * h * k1[p];
            }
            self.derivative::<S>(base, active, &tmp, &mut k2);
            for p in 0..n {
                tmp[p] = sigma[p] + 0.5 * h * k2[p];
            }
            self.derivative::<S>(base, active, &tmp, &mut k3);
            for p in 0..n {
                tmp[p] = sigma[p] + h * k3[p];
            }
            self.derivative::<S>(base, active, &tmp, &mut k4);
            // Uncertainpy's rule: move by the averaged slope and stop once it is below ε everywhere.
            let (mut max, mut finite) = (0.0f64, true);
            for p in 0..n {
                let d = (k1[p] + 2.0 * k2[p] + 2.0 * k3[p] + k4[p]) / 6.0;
                finite &= d.is_finite();
                max = max.max(d.abs());
                sigma[p] += h * d;
            }
            if !finite {
                return (false, step);
            }
            if max < opts.epsilon {
                return (true, step);
            }
        }
        self.derivative::<S>(base, active, sigma, &mut k1);
        let max = k1.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        (max < opts.epsilon, opts.max_steps)
    }
}

/// One cycle among the arguments Kahn's algorithm could not order (each has a remaining parent).
fn find_cycle(
    n: usize,
    remaining: &[u32],
    edges: impl Iterator<Item = (RelationKind, usize, usize)>,
) -> Vec<usize> {
    let mut parent = vec![usize::MAX; n];
    for (_, f, t) in edges {
        if remaining[t] > 0 && remaining[f] > 0 && parent[t] == usize::MAX {
            parent[t] = f;
        }
    }
    let Some(start) = (0..n).find(|&v| remaining[v] > 0) else {
        return Vec::new();
    };
    // Walk parents until a node repeats; the repeated stretch is a cycle.
    let mut seen = vec![usize::MAX; n];
    let mut walk = Vec::new();
    let mut v = start;
    while seen[v] == usize::MAX {
        seen[v] = walk.len();
        walk.push(v);
        v = parent[v];
    }
    let mut cycle: Vec<usize> = walk[seen[v]..].to_vec();
    cycle.reverse(); // parents were followed backwards; report in edge direction
    cycle
}

impl Qbaf {
    /// Strengths of every argument under `kind` with default solver options.
    pub fn solve(&self, kind: SemanticsKind) -> Solution {
        Topology::new(self).solve(kind, self.base_scores(), None, &SolverOptions::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qbaf::graph::Qbaf;

    fn approx(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn chain_by_hand_quadratic_energy() {
        // c supports b, a attacks b. σ(a)=0.5, σ(c)=0.5, E(b)=0 → σ(b)=τ(b)=0.4.
        let q = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("b", 0.4)
            .unwrap()
            .argument("c", 0.5)
            .unwrap()
            .attack("a", "b")
            .unwrap()
            .support("c", "b")
            .unwrap()
            .build();
        let s = q.solve(SemanticsKind::QuadraticEnergy);
        assert!(s.converged);
        assert_eq!(s.iterations, 1);
        assert!(approx(s.strengths[1], 0.4, 1e-15));
    }

    #[test]
    fn order_of_declaration_does_not_matter() {
        // b is declared before its attacker a: the topological pass still sees σ(a) first.
        let q = Qbaf::builder()
            .argument("b", 0.5)
            .unwrap()
            .argument("a", 0.5)
            .unwrap()
            .attack("a", "b")
            .unwrap()
            .build();
        let s = q.solve(SemanticsKind::QuadraticEnergy);
        // E = −0.5 → h = 0.2 → σ(b) = 0.5 − 0.1 = 0.4.
        assert!(approx(s.strengths[0], 0.4, 1e-15));
    }

    #[test]
    fn cycles_are_found_and_solved() {
        // a and b attack each other, both 0.5: symmetric fixed point x = 0.5 − 0.5·x²/(1+x²).
        let q = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("b", 0.5)
            .unwrap()
            .attack("a", "b")
            .unwrap()
            .attack("b", "a")
            .unwrap()
            .build();
        let t = Topology::new(&q);
        assert!(!t.is_acyclic());
        let mut cyc = t.cycle().unwrap().to_vec();
        cyc.sort();
        assert_eq!(cyc, vec![0, 1]);
        let s = q.solve(SemanticsKind::QuadraticEnergy);
        assert!(s.converged);
        let x = s.strengths[0];
        assert!(approx(x, 0.5 - 0.5 * x * x / (1.0 + x * x), 1e-9));
        assert!(approx(s.strengths[0], s.strengths[1], 1e-12));
    }

    #[test]
    fn self_attack_is_a_cycle() {
        let q = Qbaf::builder()
            .argument("a", 1.0)
            .unwrap()
            .attack("a", "a")
            .unwrap()
            .build();
        let s = q.solve(SemanticsKind::QuadraticEnergy);
        assert!(s.converged);
        let x = s.strengths[0];
        // Fixed point: x = 1 − x²/(1+x²) → x = 1/(1+x²).
        assert!(approx(x, 1.0 / (1.0 + x * x), 1e-9));
    }

    #[test]
    fn step_cap_returns_last_state() {
        let q = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("b", 0.5)
            .unwrap()
            .attack("a", "b")
            .unwrap()
            .attack("b", "a")
            .unwrap()
            .build();
        let opts = SolverOptions {
            max_steps: 2,
            ..SolverOptions::default()
        };
        let s =
            Topology::new(&q).solve(SemanticsKind::QuadraticEnergy, q.base_scores(), None, &opts);
        assert!(!s.converged);
        assert_eq!(s.iterations, 2);
    }

    #[test]
    fn masking_equals_removal() {
        let q = Qbaf::builder()
            .argument("a", 0.7)
            .unwrap()
            .argument("b", 0.5)
            .unwrap()
            .argument("c", 0.3)
            .unwrap()
            .attack("a", "b")
            .unwrap()
            .support("c", "b")
            .unwrap()
            .build();
        let removed = Qbaf::builder()
            .argument("b", 0.5)
            .unwrap()
            .argument("c", 0.3)
            .unwrap()
            .support("c", "b")
            .unwrap()
            .build();
        for kind in SemanticsKind::ALL {
            let t = Topology::new(&q);
            let masked = t.solve(
                kind,
                q.base_scores(),
                Some(&[false, true, true]),
                &SolverOptions::default(),
            );
            let r = removed.solve(kind);
            assert_eq!(masked.strengths[1], r.strengths[0], "{kind}");
        }
    }
}
