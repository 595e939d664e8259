//! Counterfactuals (SPEC §6): for each active non-option argument, the base score nearest its current
//! one at which the decision changes, and whether removing it alone changes the decision.
//!
//! A decision *changes* when, re-evaluated, it is resolved with a different selected option; a tie
//! is not a change. The option-strength gap is monotone in a base score only for an argument whose
//! paths to an option all have the same parity, so the search scans a grid on each side of the
//! current score and then bisects the first cell where the decision changes, keeping the changing
//! end: re-evaluating at `to` gives `selected`. With quadratic energy the strengths are flat near a
//! balance point, so the 1e-9 tie band spans about ±3e-5 in base score; `to` lies beyond it.

use crate::mup::{DecisionStatus, Evaluation, MupFramework, Selection, State, activation, mupcr};
use crate::qbaf::incremental::Propagator;
use crate::qbaf::interrupt::interrupted;
use crate::qbaf::semantics::Semantics;
use crate::with_semantics;

/// The scan visits base scores `from ± k·SCAN_STEP` (and the ends 0 and 1).
pub const SCAN_STEP: f64 = 1.0 / 256.0;
/// Bisection stops once the bracket is this narrow; `to` is then within it of the boundary.
const BISECT_WIDTH: f64 = 2e-7;
/// At most this many re-evaluations per argument: 256 grid points and about 15 bisection steps on
/// each side, plus the rounded point (the cost estimate's bound, `explain::cost`).
pub const MAX_PROBES: u64 = 600;
/// `to` is reported on this grid when that keeps it on the changing side.
const REPORT_GRID: f64 = 1e6;

/// A single change that flips the decision (API.md "Explanation").
#[derive(Clone, Debug, PartialEq)]
pub enum Counterfactual {
    /// Setting `argument`'s base score from `from` to `to` makes the decision `selected`.
    BaseScore {
        argument: String,
        from: f64,
        to: f64,
        selected: String,
        /// The same for people: `If the caregiver's "…" weighed 0.37 instead of 0.50, …`.
        sentence: String,
    },
    /// Removing `argument` (alone) makes the decision `selected`.
    Deactivate {
        argument: String,
        selected: String,
        /// The same for people: `Without the robot's observation "…", the robot would choose …`.
        sentence: String,
    },
}

/// Re-evaluates decisions of one state with one argument changed.
struct Probe<'a, S> {
    framework: &'a MupFramework,
    state: &'a State,
    current: Option<usize>,
    /// Option positions in the topological order, and their ids.
    option_pos: Vec<usize>,
    ids: Vec<&'a str>,
    /// The state's strengths, updated incrementally when one base score moves.
    pr: Propagator<'a, S>,
    /// Strengths by position for whole re-evaluations (a removal re-derives the activation).
    sigma: Vec<f64>,
}

impl<'a, S: Semantics> Probe<'a, S> {
    fn new(framework: &'a MupFramework, state: &'a State, evaluation: &Evaluation) -> Self {
        let t = framework.topology();
        Self {
            framework,
            state,
            current: evaluation.selection.selected,
            option_pos: framework.options().iter().map(|&o| t.position(o)).collect(),
            ids: framework.option_ids(),
            pr: Propagator::new(
                t,
                t.to_positions(&state.base),
                t.to_positions(&evaluation.active),
            ),
            sigma: vec![0.0; t.len()],
        }
    }

    fn select(&self, sigma: &[f64]) -> Selection {
        let os: Vec<f64> = self.option_pos.iter().map(|&p| sigma[p]).collect();
        mupcr(&os, &self.state.profile, &self.state.tie_policy, &self.ids)
    }

    /// MUPCR with the base score of position `p` set to `x` (only what `p` reaches is
    /// recomputed; the strengths equal those of [`MupFramework::evaluate`]'s pass).
    fn decide_base(&mut self, p: usize, x: f64) -> Selection {
        self.pr.set_base(p, x);
        self.select(&self.pr.sigma)
    }

    /// MUPCR on the strengths of one whole acyclic pass with activation `active_pos`.
    fn decide_active(&mut self, active_pos: &[bool]) -> Selection {
        let t = self.framework.topology();
        t.pass::<S>(&self.pr.base, Some(active_pos), &mut self.sigma);
        self.select(&self.sigma)
    }

    /// The newly selected option (position) when `sel` is a change.
    fn change(&self, sel: &Selection) -> Option<usize> {
        match (sel.status, sel.selected) {
            (DecisionStatus::Resolved, Some(k)) if Some(k) != self.current => Some(k),
            _ => None,
        }
    }
}

/// Every counterfactual of the decision `evaluation` of `state`, arguments in framework order
/// (`base_score` before `deactivate` for the same argument).
pub fn counterfactuals(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
) -> Vec<Counterfactual> {
    with_semantics!(state.semantics, S => counterfactuals_with::<S>(framework, state, evaluation))
}

fn counterfactuals_with<S: Semantics>(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
) -> Vec<Counterfactual> {
    let mut probe = Probe::<S>::new(framework, state, evaluation);
    let t = framework.topology();
    let ids = framework.option_ids();
    let qbaf = framework.qbaf();
    // Arguments whose every path to the options is cut by inactive ones cannot change anything.
    let reach = t.reaching(framework.options(), |a| evaluation.active[a]);
    let reaches = |a: usize| reach[a];
    let mut out = Vec::new();
    for a in 0..qbaf.len() {
        if interrupted() {
            break;
        }
        if !evaluation.active[a] || framework.is_option(a) || !reaches(a) {
            continue;
        }
        let argument = qbaf.id(a).to_string();
        let info = framework.info(a);
        let who = super::text::owned(
            info.owner.as_deref(),
            info.label.as_deref().unwrap_or(argument.as_str()),
        );
        let choose = |k: usize| {
            let o = framework.options()[k];
            let label = framework.info(o).label.as_deref().unwrap_or(ids[k]);
            format!("the robot would choose \"{label}\"")
        };
        let p = t.position(a);
        let flip = nearest_flip(&mut probe, p);
        // Back to the state's own base score (recomputes exactly the strengths it had).
        probe.decide_base(p, state.base[a]);
        if let Some((to, k)) = flip {
            let from = state.base[a];
            out.push(Counterfactual::BaseScore {
                argument: argument.clone(),
                from,
                to,
                selected: ids[k].to_string(),
                sentence: {
                    let (to, from) = apart(to, from);
                    format!("If {who} weighed {to} instead of {from}, {}.", choose(k))
                },
            });
        }
        // Only removals a session can make: a derived argument with an active supporter stays active
        // whatever its own flag says (deactivating its supporters is the actionable change).
        let Some(without) = remove(framework, &evaluation.active, &state.explicit, a) else {
            continue;
        };
        let sel = probe.decide_active(&without);
        if let Some(k) = probe.change(&sel) {
            out.push(Counterfactual::Deactivate {
                sentence: format!("Without {who}, {}.", choose(k)),
                argument,
                selected: ids[k].to_string(),
            });
        }
    }
    out
}

/// `a` and `b` written with two decimals, or as many more (up to six) as it takes for them to
/// read differently: a flip point just beside the current score (a tie) must not read "0.50
/// instead of 0.50".
fn apart(a: f64, b: f64) -> (String, String) {
    let mut digits = 2;
    loop {
        let (x, y) = (format!("{a:.digits$}"), format!("{b:.digits$}"));
        if x != y || digits >= 6 {
            return (x, y);
        }
        digits += 1;
    }
}

/// The base score of the argument at position `p` nearest its current one at which the decision
/// changes, with the new selection (`None` as well when interrupted). Leaves `p`'s base score
/// moved: the caller puts it back.
fn nearest_flip<S: Semantics>(probe: &mut Probe<'_, S>, p: usize) -> Option<(f64, usize)> {
    let from = probe.pr.base[p];
    let mut at = |x: f64| {
        let sel = probe.decide_base(p, x);
        probe.change(&sel)
    };
    let mut best: Option<(f64, usize)> = None;
    for dir in [1.0, -1.0] {
        // First grid point on this side where the decision changes.
        let mut lo = from;
        let mut found = None;
        let mut k = 1u32;
        loop {
            let x = (from + dir * f64::from(k) * SCAN_STEP).clamp(0.0, 1.0);
            if x == lo || interrupted() {
                break;
            }
            if let Some(sel) = at(x) {
                found = Some((x, sel));
                break;
            }
            lo = x;
            k += 1;
        }
        let Some((mut hi, mut sel)) = found else {
            continue;
        };
        if best.is_some_and(|(b, _)| (b - from).abs() <= (lo - from).abs()) {
            continue; // this side cannot beat the other one
        }
        while (hi - lo).abs() > BISECT_WIDTH {
            let mid = 0.5 * (lo + hi);
            match at(mid) {
                Some(s) => {
                    hi = mid;
                    sel = s;
                }
                None => lo = mid,
            }
        }
        // A round number on the changing side, when it still changes the decision.
        let rounded = if dir > 0.0 {
            (hi * REPORT_GRID).ceil() / REPORT_GRID
        } else {
            (hi * REPORT_GRID).floor() / REPORT_GRID
        };
        if let Some(s) = at(rounded.clamp(0.0, 1.0)).filter(|_| (rounded - lo).abs() < 1e-6) {
            hi = rounded.clamp(0.0, 1.0);
            sel = s;
        }
        if best.is_none_or(|(b, _)| (hi - from).abs() < (b - from).abs()) {
            best = Some((hi, sel));
        }
    }
    best
}

/// Effective activation by position with `a` deactivated, as `PATCH {"deactivate": [a]}` would leave
/// it: the [`activation::closure`] of the explicit flags without `a`, so derived (`any_supporter`)
/// arguments are re-derived without it. `None` when `a` is itself derived and one of its supporters
/// is active ([`activation::kept_active_by`]), so it cannot be deactivated alone.
fn remove(
    framework: &MupFramework,
    active: &[bool],
    explicit: &[bool],
    a: usize,
) -> Option<Vec<bool>> {
    if !activation::kept_active_by(framework, active, a).is_empty() {
        return None;
    }
    let mut explicit = explicit.to_vec();
    if let Some(flag) = explicit.get_mut(a) {
        *flag = false;
    }
    Some(activation::closure_positions(framework, &explicit, &[]))
}

#[cfg(test)]
mod tests {
    use super::apart;

    #[test]
    fn numbers_in_sentences_read_differently() {
        assert_eq!(apart(0.37, 0.5), ("0.37".into(), "0.50".into()));
        assert_eq!(apart(0.499968, 0.5), ("0.49997".into(), "0.50000".into()));
        assert_eq!(apart(0.599, 0.6), ("0.599".into(), "0.600".into()));
    }
}
