//! What a computation will cost, known from its inputs before it starts (issue 21).
//!
//! One unit is one strength recomputed or one relation read while recomputing it: a whole pass of
//! an acyclic framework costs `arguments + relations` units. The estimates are upper bounds of
//! what the core's loops do (they follow the same caps: the exact limits, the samplers' work
//! budget [`rae::MAX_SAMPLE_WORK`], the permutation caps), so no number a client chooses
//! (`target_std_error`, `samples`, `max_steps`, topics) can make a computation cost more than its
//! estimate. The caller compares [`Cost`] with [`LIGHT`] (run at once) and with what its deadline
//! allows ([`Cost::within`]) to refuse at once what cannot finish.

use super::arguments::{EXACT_ARGUMENTS, MAX_PERMUTATIONS};
use super::rae::{self, MAX_EXACT, MAX_EXACT_CYCLIC, MAX_SAMPLE_WORK, MAX_SAMPLES_CYCLIC};
use super::{ExplainOptions, counterfactual};
use crate::mup::{Evaluation, MupFramework};
use crate::qbaf::{Qbaf, Relation, Topology};

/// Estimated work in units (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cost(pub u64);

/// Units per second of one core of the reference machine for the incremental loops (the
/// sampler, the Gray-code enumerations), measured by `cargo bench --bench explain`
/// (BENCHMARKS.md "Explanations at size"); the plain pass is faster (about 10^8 per second).
pub const UNITS_PER_SECOND: u64 = 50_000_000;

/// Work a light computation may take (about 20 ms): run at once, never queued.
pub const LIGHT: Cost = Cost(1_000_000);

impl Cost {
    pub fn plus(self, other: Cost) -> Cost {
        Cost(self.0.saturating_add(other.0))
    }

    pub fn times(self, k: u64) -> Cost {
        Cost(self.0.saturating_mul(k))
    }

    pub fn is_light(self) -> bool {
        self <= LIGHT
    }

    /// Estimated seconds on one core of the reference machine.
    pub fn seconds(self) -> f64 {
        self.0 as f64 / UNITS_PER_SECOND as f64
    }

    /// Whether it is expected to finish within `seconds` on one core.
    pub fn within(self, seconds: f64) -> bool {
        self.seconds() <= seconds
    }
}

/// The sizes an explanation's cost depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplainSize {
    /// Arguments and relations of the framework (active ones, for a decision).
    pub arguments: usize,
    pub relations: usize,
    /// Relations reaching each topic (the players of its game: [`rae::reaching`]).
    pub reaching: Vec<usize>,
    /// Whether the framework is acyclic (MUP-QBAFs always are).
    pub acyclic: bool,
    /// For a decision: the active non-option arguments with a path to an option (the players of
    /// the argument attributions); `None` for a plain QBAF's explanation.
    pub argument_players: Option<usize>,
    /// Counterfactual candidates (active non-option arguments reaching an option), when asked.
    pub counterfactual_candidates: Option<usize>,
}

impl ExplainSize {
    /// The sizes of explaining `topics` (argument indices) of a decision: the players are the
    /// relations among active arguments; `counterfactuals` when they are asked for. O(topics ×
    /// (arguments + relations)).
    pub fn of_decision(
        framework: &MupFramework,
        evaluation: &Evaluation,
        topics: &[usize],
        counterfactuals: bool,
    ) -> Self {
        let q = framework.qbaf();
        let active = &evaluation.active;
        let relations: Vec<Relation> = q
            .relations()
            .iter()
            .filter(|r| active[r.from] && active[r.to])
            .copied()
            .collect();
        let reach = framework
            .topology()
            .reaching(framework.options(), |a| active[a]);
        let candidates = (0..q.len())
            .filter(|&a| active[a] && reach[a] && !framework.is_option(a))
            .count();
        Self {
            arguments: active.iter().filter(|&&a| a).count(),
            relations: relations.len(),
            reaching: topics
                .iter()
                .map(|&t| rae::reaching(q.len(), &relations, t).len())
                .collect(),
            acyclic: true,
            argument_players: Some(candidates),
            counterfactual_candidates: counterfactuals.then_some(candidates),
        }
    }

    /// The sizes of explaining `topics` of a plain QBAF (every argument present).
    pub fn of_qbaf(qbaf: &Qbaf, topics: &[usize]) -> Self {
        Self {
            arguments: qbaf.len(),
            relations: qbaf.relations().len(),
            reaching: topics
                .iter()
                .map(|&t| rae::reaching(qbaf.len(), qbaf.relations(), t).len())
                .collect(),
            acyclic: Topology::new(qbaf).is_acyclic(),
            argument_players: None,
            counterfactual_candidates: None,
        }
    }
}

impl ExplainSize {
    /// An upper bound of the sizes from the counts alone, for when the framework is not built
    /// yet (a request body, a past decision): every relation reaches every topic and every
    /// argument is a player and a candidate. Linear-time estimates ([`ExplainSize::of_decision`])
    /// are tighter.
    pub fn bound(
        arguments: usize,
        relations: usize,
        topics: usize,
        acyclic: bool,
        decision: bool,
        counterfactuals: bool,
    ) -> Self {
        Self {
            arguments,
            relations,
            reaching: vec![relations; topics],
            acyclic,
            argument_players: decision.then_some(arguments),
            counterfactual_candidates: (decision && counterfactuals).then_some(arguments),
        }
    }
}

/// One acyclic pass over `arguments` and `relations`.
pub fn pass(arguments: usize, relations: usize) -> Cost {
    Cost((arguments as u64).saturating_add(relations as u64))
}

/// A cyclic solve: four passes per RK4 step, every step possibly needed.
pub fn solve_cyclic(arguments: usize, relations: usize, max_steps: u32) -> Cost {
    pass(arguments, relations).times(4 * u64::from(max_steps))
}

/// Permutations the adaptive sampler may draw for `target_std_error`: each antithetic pair's mean
/// marginal lies in [−1, 1], so its standard deviation is at most 1 and the error falls below the
/// target after at most (1 / target)² permutations; a non-finite or non-positive target, or one so
/// small the bound overflows, means the cap.
pub fn permutations_for(target_std_error: f64, samples: Option<u64>, cap: u64) -> u64 {
    if let Some(s) = samples {
        return s.clamp(2, cap);
    }
    if !(target_std_error.is_finite() && target_std_error > 0.0) {
        return cap;
    }
    let k = (1.0 / target_std_error).powi(2).ceil();
    if k >= cap as f64 {
        cap
    } else {
        (k as u64).max(2)
    }
}

/// Relation Attribution Explanations of one topic with `reaching` players.
pub fn topic(size: &ExplainSize, reaching: usize, opts: &ExplainOptions) -> Cost {
    let sub = pass(size.arguments, size.relations);
    if reaching == 0 {
        return sub;
    }
    let exact_cap = if size.acyclic {
        MAX_EXACT
    } else {
        MAX_EXACT_CYCLIC
    };
    if reaching <= opts.exact_limit.min(exact_cap) {
        // 2^n coalitions; each Gray-code step recomputes what one relation reaches, which the
        // subgraph bounds (cyclic: one solve per coalition, counted as a pass per RK4 step).
        let coalitions = 1u64 << reaching;
        let per = if size.acyclic {
            (reaching as u64).saturating_add(1)
        } else {
            sub.0.saturating_mul(4 * 1_000)
        };
        return sub.plus(Cost(coalitions.saturating_mul(per)));
    }
    if size.acyclic {
        // The sampler stops at its work budget whatever the target asks; a permutation costs
        // at least one recomputation per player, so fewer players stop it earlier.
        // Each batch stops after the pair that passes its share of the budget, and a
        // permutation moves at most the subgraph once per player.
        let perms = permutations_for(opts.target_std_error, opts.samples, rae::MAX_SAMPLES);
        let per = sub.0.saturating_mul(reaching as u64);
        let asked = Cost(perms.saturating_mul(per));
        let most = Cost(MAX_SAMPLE_WORK.saturating_add(per.saturating_mul(2 * 4)));
        sub.plus(asked.min(most))
    } else {
        // Every prefix of every permutation is a cyclic solve.
        let perms = permutations_for(opts.target_std_error, opts.samples, MAX_SAMPLES_CYCLIC);
        sub.plus(Cost(
            perms
                .saturating_mul(reaching as u64)
                .saturating_mul(sub.0.saturating_mul(4 * 1_000)),
        ))
    }
}

/// The whole explanation: every topic, the argument attributions of a decision, and its
/// counterfactuals when asked.
pub fn explain(size: &ExplainSize, opts: &ExplainOptions) -> Cost {
    let mut total = pass(size.arguments, size.relations);
    for &r in &size.reaching {
        total = total.plus(topic(size, r, opts));
    }
    if let Some(players) = size.argument_players {
        total = total.plus(arguments(size, players, opts));
    }
    if let Some(candidates) = size.counterfactual_candidates {
        total = total.plus(counterfactuals(size.arguments, size.relations, candidates));
    }
    total
}

/// Argument attributions of a decision with `players` players: one removal per active argument,
/// then 2^n Gray-code steps (exact) or the sampler (bounded by its work budget).
pub fn arguments(size: &ExplainSize, players: usize, opts: &ExplainOptions) -> Cost {
    let p = pass(size.arguments, size.relations);
    let removals = p.times(size.arguments as u64);
    let shapley = if players <= EXACT_ARGUMENTS {
        p.times(1u64 << players)
    } else {
        // The sampler stops after the permutation that passes its budget (at least two), and a
        // permutation moves at most the framework once per player.
        let perms = permutations_for(opts.target_std_error, opts.samples, MAX_PERMUTATIONS);
        let per = p.0.saturating_mul(players as u64);
        let most = super::arguments::MAX_SAMPLE_WORK.saturating_add(per.saturating_mul(2));
        Cost(perms.saturating_mul(per).min(most))
    };
    removals.plus(shapley)
}

/// Counterfactuals: for each candidate, a scan of base scores (each probe at most a pass) and one
/// removal.
pub fn counterfactuals(arguments: usize, relations: usize, candidates: usize) -> Cost {
    pass(arguments, relations)
        .times(counterfactual::MAX_PROBES + 1)
        .times(candidates as u64)
}

/// Laying out and writing a picture of `nodes` drawn nodes and `edges` drawn edges: the layout
/// adds at most [`DUMMIES_PER_ITEM`] dummies per item and sweeps over all of them a fixed number
/// of times, so the cost is linear in the drawing (draw `Picture::focused` to keep it small).
///
/// [`DUMMIES_PER_ITEM`]: crate::picture::layout::DUMMIES_PER_ITEM
pub fn picture(nodes: usize, edges: usize) -> Cost {
    let p = crate::picture::layout::Params::default();
    let items = (nodes as u64).saturating_add(edges as u64);
    let vertices = items.saturating_mul(1 + crate::picture::layout::DUMMIES_PER_ITEM as u64);
    // Each sweep sorts a layer and counts its crossings: a few units per vertex.
    Cost(vertices.saturating_mul(4 * (p.sweeps + p.passes) as u64 + 16))
}

/// Evaluating once: one pass, or a cyclic solve of at most `max_steps` RK4 steps.
pub fn evaluate(arguments: usize, relations: usize, acyclic: bool, max_steps: u32) -> Cost {
    if acyclic {
        pass(arguments, relations)
    } else {
        solve_cyclic(arguments, relations, max_steps)
    }
}

/// A change explanation between two states: both evaluated, then the search over the changed
/// items, which stops at its time budget ([`change::DEFAULT_BUDGET`]) whatever their number; a
/// search over few candidates takes 2^candidates reversals of a pass each.
///
/// [`change::DEFAULT_BUDGET`]: super::change::DEFAULT_BUDGET
pub fn change(arguments: usize, relations: usize, candidates: usize) -> Cost {
    let p = pass(arguments, relations);
    let budget =
        Cost((super::change::DEFAULT_BUDGET.as_secs_f64() * UNITS_PER_SECOND as f64) as u64);
    let search = if candidates < 63 {
        p.times(1u64 << candidates).min(budget)
    } else {
        budget
    };
    // One more pass per candidate for the sentences, and the last reversal the budget lets
    // finish.
    p.times(4 + candidates as u64).plus(search)
}

/// The completions of `unknowns` unknown observations (each one evaluated; the Gray-code walk
/// is cheaper, a pass is its bound) plus the ranking of what to check next (twice the
/// completions once more).
pub fn unknowns(arguments: usize, relations: usize, unknowns: usize, next: bool) -> Cost {
    let completions = if unknowns < 63 {
        1u64 << unknowns
    } else {
        u64::MAX
    };
    let walk = pass(arguments, relations).times(completions);
    if next { walk.times(3) } else { walk }
}

/// The pattern impact of a framework revision (issue 24): each revision's completions walked
/// once (`(arguments, relations, observations)` of each, as [`unknowns`]), then one step per
/// pattern of the union of their observations (`union` bits) comparing the two tables.
pub fn impact_patterns(
    old: (usize, usize, usize),
    new: (usize, usize, usize),
    union: usize,
) -> Cost {
    let compare = if union < 63 {
        Cost(1u64 << union)
    } else {
        Cost(u64::MAX)
    };
    unknowns(old.0, old.1, old.2, false)
        .plus(unknowns(new.0, new.1, new.2, false))
        .plus(compare)
}

/// A decision's margin ([`robustness::margin`](super::robustness::margin)): the interval pass
/// under bisection, per competing option a direction (two probes per argument) and a ray, and
/// when that finds nothing a ray per `candidates` argument and direction. A ray is a scan and a
/// bisection, a pass per step; counted with two passes per step (an interval pass has both ends)
/// and one ray per candidate and direction on top of the directions, it bounds the search for
/// up to a few hundred options.
pub fn margin(arguments: usize, relations: usize, candidates: usize) -> Cost {
    use super::robustness::{BISECTIONS, SCAN_STEPS};
    let ray = u64::from(SCAN_STEPS + BISECTIONS);
    pass(arguments, relations)
        .times(2)
        .times(ray)
        .times(2 + candidates as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn size(arguments: usize, relations: usize, reaching: Vec<usize>) -> ExplainSize {
        ExplainSize {
            arguments,
            relations,
            reaching,
            acyclic: true,
            argument_players: None,
            counterfactual_candidates: None,
        }
    }

    #[test]
    fn no_target_error_makes_a_small_explanation_unbounded() {
        let s = size(40, 60, vec![60, 60]);
        let default = explain(&s, &ExplainOptions::default());
        for target in [1e-300, 0.0, -1.0, f64::NAN, f64::MIN_POSITIVE] {
            let opts = ExplainOptions {
                target_std_error: target,
                ..ExplainOptions::default()
            };
            let c = explain(&s, &opts);
            assert!(c >= default, "{target}: {c:?} < {default:?}");
            // Bounded by the work budget of each sampled topic and its last batches.
            let per = 100 * 60;
            assert!(
                c <= Cost(2 * (MAX_SAMPLE_WORK + 8 * per + 100) + 100),
                "{target}: {c:?}"
            );
        }
        assert_eq!(permutations_for(1e-300, None, 200_000), 200_000);
        assert_eq!(permutations_for(0.005, None, 200_000), 40_000);
        assert_eq!(permutations_for(0.5, Some(7), 200_000), 7);
    }

    #[test]
    fn the_paper_scale_is_light_and_large_frameworks_are_not() {
        // Scenario 2 sized: 21 arguments, 20 relations reaching each option, exact.
        let paper = size(21, 26, vec![20, 20]);
        let c = explain(&paper, &ExplainOptions::default());
        assert!(!c.is_light(), "2^20 coalitions per topic are heavy: {c:?}");
        let small = size(8, 9, vec![9, 9]);
        assert!(explain(&small, &ExplainOptions::default()).is_light());
        let large = ExplainSize {
            argument_players: Some(9_990),
            counterfactual_candidates: Some(9_990),
            ..size(10_000, 50_000, vec![50_000; 2])
        };
        let c = explain(&large, &ExplainOptions::default());
        assert!(!c.within(30.0), "{c:?} = {} s", c.seconds());
        assert!(explain(&large, &ExplainOptions::default()) > Cost(u64::from(u32::MAX)));
    }

    #[test]
    fn sizes_of_a_decision_count_its_players() {
        let (f, state) = crate::explain::stops::framework(300, 3, 9);
        let e = f.evaluate(&state);
        let s = ExplainSize::of_decision(&f, &e, f.options(), true);
        assert_eq!(s.arguments, 300);
        assert_eq!(s.relations, f.qbaf().relations().len());
        // Every argument reaches an option here, so every non-option is a candidate.
        assert_eq!(s.argument_players, Some(298));
        assert_eq!(s.counterfactual_candidates, Some(298));
        let direct = rae::reaching(300, f.qbaf().relations(), 0).len();
        assert_eq!(s.reaching[0], direct);
        assert!(s.reaching[0] > MAX_EXACT);
        let c = explain(&s, &ExplainOptions::default());
        assert!(!c.is_light() && c.within(30.0), "{c:?}: {} s", c.seconds());
    }

    #[test]
    fn picture_cost_grows_with_the_drawing() {
        assert!(picture(23, 30).is_light());
        assert!(!picture(3_000, 3_000).is_light());
        assert_eq!(picture(2_000, 4_000).0, 2 * picture(1_000, 2_000).0);
    }

    #[test]
    fn the_pattern_impact_is_two_walks_and_a_comparison() {
        // The frailty framework (23 arguments, 30 relations, 20 observations) against a revision
        // without one observation and its relation, 21 observations in all.
        let p = impact_patterns((23, 30, 20), (22, 29, 19), 21);
        assert_eq!(p.0, 53 * (1 << 20) + 51 * (1 << 19) + (1 << 21));
        assert!(!p.is_light());
        assert_eq!(impact_patterns((3, 2, 1), (3, 2, 1), 63).0, u64::MAX);
    }
}
