//! Robustness of a decision (issue 25): the margin ε such that no change of the base scores of the
//! chosen arguments (default: every active non-option argument) by at most ε each changes the
//! outcome (the selected option, or the tie with its tied options). Reported as a bracket
//! `lower ≤ margin ≤ upper`:
//!
//! - `lower` is sound: the base scores are widened to intervals [τ − ε, τ + ε] ∩ [0, 1] and pushed
//!   through the acyclic pass. Every semantics here is monotone in each input (σ grows with the base
//!   score and the supporters' strengths and falls with the attackers'), so the lowest strength of
//!   an argument comes from its lowest base score, lowest supporters and highest attackers, and
//!   every reachable strength lies inside its interval. When the selected option's lowest strength
//!   clears every other candidate's highest by MUPCR's tie tolerance, no perturbation inside ε can
//!   change the outcome; ε is the largest such value found by bisection (the test is monotone: the
//!   intervals grow with ε). MUP-QBAFs are acyclic (structure rules), so nothing else is needed;
//!   the bound is exact where a single argument's paths to the options all push the same way and
//!   conservative where they mix. A tie has margin 0.
//! - `upper` comes from a concrete perturbation that changes the outcome: every chosen argument
//!   moved by ε in the direction that narrows the selected option's lead over one competitor
//!   (read from a finite difference), ε found by a scan and bisection that keeps the changing end;
//!   if that finds nothing, each argument alone is searched. `upper` is the largest change the
//!   perturbation makes, `None` when no perturbation was found (the decision may well be robust
//!   to every change of the chosen base scores).

use crate::analysis::unknown::Outcome;
use crate::mup::select::TIE_TOLERANCE;
use crate::mup::{DecisionStatus, Evaluation, MupFramework, Selection, State, mupcr};
use crate::qbaf::interrupt::interrupted;
use crate::qbaf::semantics::Semantics;
use crate::with_semantics;

/// The scan of the flipping search visits ε = k/SCAN_STEPS.
pub(crate) const SCAN_STEPS: u32 = 256;
/// Bisection steps: the brackets end about 2^-40 wide.
pub(crate) const BISECTIONS: u32 = 40;
/// The finite-difference step that picks each argument's direction.
const PROBE: f64 = 0.05;

/// A decision's margin (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Margin {
    /// Sound: no change of at most `lower` in each chosen base score changes the outcome.
    pub lower: f64,
    /// The largest change of the flipping perturbation; `None` when none was found.
    pub upper: Option<f64>,
    /// The flipping perturbation: (argument index, new base score) for each argument it changes.
    pub perturbation: Vec<(usize, f64)>,
    /// The outcome the perturbation leads to.
    pub flips_to: Option<Outcome>,
    /// For people: "No change of up to 0.08 in any reason's weight can change this decision; …".
    pub sentence: String,
}

impl Outcome {
    /// The outcome of a MUPCR selection (a tie is a tie whatever the tie policy picks).
    pub fn of(selection: &Selection) -> Self {
        match (selection.status, selection.selected) {
            (DecisionStatus::Resolved, Some(k)) => Outcome::Selected(k),
            _ => {
                let mut tied = selection.tied.clone();
                tied.sort_unstable();
                Outcome::Tie(tied)
            }
        }
    }
}

/// The margin of the decision `evaluation` of `state`. `chosen` are the argument indices whose base
/// scores may change (default: every active non-option argument).
pub fn margin(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    chosen: Option<&[usize]>,
) -> Margin {
    let default: Vec<usize>;
    let chosen = match chosen {
        Some(c) => c,
        None => {
            default = (0..framework.qbaf().len())
                .filter(|&a| evaluation.active[a] && !framework.is_option(a))
                .collect();
            &default
        }
    };
    with_semantics!(state.semantics, S => search::<S>(framework, state, evaluation, chosen))
}

/// Evaluates perturbed base scores of one state by position.
struct Probe<'a> {
    framework: &'a MupFramework,
    state: &'a State,
    active: Vec<bool>,
    base: Vec<f64>,
    option_pos: Vec<usize>,
    ids: Vec<&'a str>,
    candidates: Vec<usize>,
    current: Outcome,
}

impl Probe<'_> {
    fn strengths<S: Semantics>(&self, base: &[f64]) -> Vec<f64> {
        let mut sigma = vec![0.0; base.len()];
        self.framework
            .topology()
            .pass::<S>(base, Some(&self.active), &mut sigma);
        sigma
    }

    fn outcome<S: Semantics>(&self, base: &[f64]) -> Outcome {
        let sigma = self.strengths::<S>(base);
        let os: Vec<f64> = self.option_pos.iter().map(|&p| sigma[p]).collect();
        Outcome::of(&mupcr(
            &os,
            &self.state.profile,
            &self.state.tie_policy,
            &self.ids,
        ))
    }

    /// σ(reference) − σ(competitor) under `base`.
    fn gap<S: Semantics>(&self, base: &[f64], reference: usize, competitor: usize) -> f64 {
        let sigma = self.strengths::<S>(base);
        sigma[self.option_pos[reference]] - sigma[self.option_pos[competitor]]
    }

    /// Interval propagation: can no perturbation of the `chosen` positions by at most `eps` change
    /// a resolved outcome?
    fn safe<S: Semantics>(&self, chosen: &[bool], eps: f64) -> bool {
        let Outcome::Selected(s) = self.current else {
            return false;
        };
        let t = self.framework.topology();
        let n = t.len();
        let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
        for p in 0..n {
            if !self.active[p] {
                continue;
            }
            let w = self.base[p];
            let (w_lo, w_hi) = if chosen[p] {
                ((w - eps).max(0.0), (w + eps).min(1.0))
            } else {
                (w, w)
            };
            let att = t.attackers(p);
            let sup = t.supporters(p);
            let at = |v: &[f64]| att.iter().map(|&q| v[q as usize]).collect::<Vec<f64>>();
            let su = |v: &[f64]| sup.iter().map(|&q| v[q as usize]).collect::<Vec<f64>>();
            let (att_lo, att_hi, sup_lo, sup_hi) = (at(&lo), at(&hi), su(&lo), su(&hi));
            lo[p] = S::influence(w_lo, S::energy(att_hi.into_iter(), sup_lo.into_iter()));
            hi[p] = S::influence(w_hi, S::energy(att_lo.into_iter(), sup_hi.into_iter()));
        }
        let floor = lo[self.option_pos[s]];
        self.candidates
            .iter()
            .filter(|&&c| c != s)
            .all(|&c| hi[self.option_pos[c]] < floor - TIE_TOLERANCE)
    }

    /// The smallest ε on the ray `base + ε·direction` (clamped to [0, 1]) found to change the
    /// outcome, with the base scores there.
    fn ray<S: Semantics>(&self, direction: &[f64]) -> Option<(f64, Vec<f64>)> {
        let at = |eps: f64| -> Vec<f64> {
            self.base
                .iter()
                .zip(direction)
                .map(|(&b, &d)| (b + eps * d).clamp(0.0, 1.0))
                .collect()
        };
        let flips = |eps: f64| self.outcome::<S>(&at(eps)) != self.current;
        let mut below = 0.0;
        let mut above = None;
        for k in 1..=SCAN_STEPS {
            let eps = f64::from(k) / f64::from(SCAN_STEPS);
            if flips(eps) {
                above = Some(eps);
                break;
            }
            below = eps;
        }
        let mut above = above?;
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (below + above);
            if flips(mid) {
                above = mid;
            } else {
                below = mid;
            }
        }
        Some((above, at(above)))
    }
}

fn search<S: Semantics>(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    chosen: &[usize],
) -> Margin {
    let t = framework.topology();
    let n = t.len();
    let option_pos: Vec<usize> = framework.options().iter().map(|&o| t.position(o)).collect();
    let probe = Probe {
        framework,
        state,
        active: t.to_positions(&evaluation.active),
        base: t.to_positions(&state.base),
        option_pos,
        ids: framework.option_ids(),
        candidates: evaluation.selection.candidates.clone(),
        current: Outcome::of(&evaluation.selection),
    };
    let mut chosen_pos = vec![false; n];
    for &a in chosen {
        chosen_pos[t.position(a)] = true;
    }
    // Only active chosen arguments can move anything (σ = 0 otherwise).
    let movable: Vec<usize> = (0..n)
        .filter(|&p| chosen_pos[p] && probe.active[p])
        .collect();

    let lower = if probe.safe::<S>(&chosen_pos, 1.0) {
        1.0
    } else if !probe.safe::<S>(&chosen_pos, 0.0) {
        0.0
    } else {
        let (mut good, mut bad) = (0.0, 1.0);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (good + bad);
            if probe.safe::<S>(&chosen_pos, mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        good
    };

    let reference = match &probe.current {
        Outcome::Selected(s) => *s,
        Outcome::Tie(tied) => tied.first().copied().unwrap_or_default(),
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    let consider = |best: &mut Option<(f64, Vec<f64>)>, found: Option<(f64, Vec<f64>)>| {
        if let Some((_, base)) = found {
            let size = movable
                .iter()
                .map(|&p| (base[p] - probe.base[p]).abs())
                .fold(0.0, f64::max);
            if best.as_ref().is_none_or(|(b, _)| size < *b) {
                *best = Some((size, base));
            }
        }
    };
    if lower < 1.0 {
        for &c in probe.candidates.iter().filter(|&&c| c != reference) {
            if interrupted() {
                break;
            }
            // Move each argument the way that narrows the reference's lead over c.
            let mut direction = vec![0.0; n];
            for &p in &movable {
                let mut b = probe.base.clone();
                b[p] = (probe.base[p] + PROBE).min(1.0);
                let up = probe.gap::<S>(&b, reference, c);
                b[p] = (probe.base[p] - PROBE).max(0.0);
                let down = probe.gap::<S>(&b, reference, c);
                direction[p] = if up < down {
                    1.0
                } else if down < up {
                    -1.0
                } else {
                    0.0
                };
            }
            consider(&mut best, probe.ray::<S>(&direction));
        }
        if best.is_none() {
            for &p in &movable {
                if interrupted() {
                    break;
                }
                for d in [1.0, -1.0] {
                    let mut direction = vec![0.0; n];
                    direction[p] = d;
                    consider(&mut best, probe.ray::<S>(&direction));
                }
            }
        }
    }

    let (upper, perturbation, flips_to) = match best {
        Some((size, base)) => {
            let changed = (0..n)
                .filter(|&p| base[p] != probe.base[p])
                .map(|p| (t.order()[p] as usize, base[p]))
                .collect();
            let to = probe.outcome::<S>(&base);
            (Some(size.max(lower)), changed, Some(to))
        }
        None => (None, Vec::new(), None),
    };
    Margin {
        sentence: sentence(lower, upper),
        lower,
        upper,
        perturbation,
        flips_to,
    }
}

/// `x` with the fewest decimals (2 to 6) that say it, rounded down (`up`: up), so the sentence
/// never claims more than the bound.
fn decimals(x: f64, up: bool) -> String {
    for d in 2..=6 {
        let scale = 10f64.powi(d);
        let v = if up {
            (x * scale).ceil()
        } else {
            (x * scale).floor()
        } / scale;
        // Down: the first non-zero; up: the first within half the value of it (not "0.01" for 8e-6).
        let close = if up { v <= 1.5 * x } else { v > 0.0 };
        if close || d == 6 {
            return format!("{v:.*}", d as usize);
        }
    }
    format!("{x}")
}

fn sentence(lower: f64, upper: Option<f64>) -> String {
    if lower >= 1.0 {
        return "No change of the reasons' weights can change this decision.".into();
    }
    let head = if lower > 0.0 {
        format!(
            "No change of up to {} in any reason's weight can change this decision",
            decimals(lower, false)
        )
    } else {
        "A small change in the reasons' weights can change this decision".into()
    };
    match upper {
        Some(u) => format!("{head}; changes of {} can.", decimals(u, true)),
        None => format!("{head}; the search found no change that does."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::{ArgumentInfo, Profile, Sign, TiePolicy};
    use crate::qbaf::RelationKind::Support;
    use crate::qbaf::{Qbaf, SemanticsKind};

    /// o1 ← a (support), o2 ← b (support); users in conflict.
    fn two(a: f64, b: f64) -> (MupFramework, State) {
        let q = Qbaf::of(
            &["o1", "o2", "a", "b"],
            &[(Support, "a", "o1"), (Support, "b", "o2")],
        );
        let users = vec!["u1".to_string(), "u2".to_string()];
        let f = MupFramework::new(
            q,
            vec![0, 1],
            vec![ArgumentInfo::default(); 4],
            users.clone(),
        )
        .unwrap();
        let mut profile = Profile::new(users, 2);
        profile.set(0, 0, Sign::Plus);
        profile.set(0, 1, Sign::Minus);
        profile.set(1, 0, Sign::Minus);
        profile.set(1, 1, Sign::Plus);
        let state = State {
            explicit: vec![false, false, true, true],
            base: vec![0.5, 0.5, a, b],
            profile,
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        };
        (f, state)
    }

    #[test]
    fn bracket_holds_and_is_tight_when_every_path_pushes_one_way() {
        // E(o1) = τ(a), E(o2) = τ(b): o1 wins while τ(a) > τ(b), so lowering a and raising b by
        // ε = (0.8 − 0.4)/2 = 0.2 ties the options; that is the margin exactly.
        let (f, s) = two(0.8, 0.4);
        let e = f.evaluate(&s);
        assert_eq!(e.decision.selected.as_deref(), Some("o1"));
        let m = margin(&f, &s, &e, None);
        let upper = m.upper.unwrap();
        assert!(m.lower > 0.0 && m.lower <= upper, "{m:?}");
        // Every path pushes one way: interval propagation is exact here.
        assert!(
            (m.lower - 0.2).abs() < 1e-6 && (upper - 0.2).abs() < 1e-6,
            "{m:?}"
        );
        let mut t = s.clone();
        for &(a, v) in &m.perturbation {
            t.base[a] = v;
        }
        assert_ne!(Outcome::of(&f.evaluate(&t).selection), Outcome::Selected(0));
        assert!(
            m.sentence.starts_with("No change of up to "),
            "{}",
            m.sentence
        );
    }

    #[test]
    fn a_tie_has_margin_zero_and_nothing_chosen_cannot_flip() {
        let (f, s) = two(0.5, 0.0);
        let e = f.evaluate(&s);
        let m = margin(&f, &s, &e, Some(&[]));
        // Nothing may move: safe at every ε (resolved) or margin 0 (tie); never a perturbation.
        assert!(m.upper.is_none() && m.perturbation.is_empty());
        assert!(m.lower == 1.0 || e.selection.status == DecisionStatus::Tie);
    }

    #[test]
    fn decimals_round_towards_the_claim() {
        assert_eq!(decimals(0.0849, false), "0.08");
        assert_eq!(decimals(0.0841, true), "0.09");
        assert_eq!(decimals(0.00042, false), "0.0004");
        assert_eq!(decimals(7.9e-6, true), "0.00001");
    }
}
