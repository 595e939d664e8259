//! Deciding with unknown observations (issue 25): arguments whose activation the robot does not
//! know. A *completion* sets every unknown active or inactive (derived arguments follow their
//! supporters as always, [`crate::mup::activation`]); the decision is *determined* when every
//! completion gives the same outcome (the same selected option, or the same tie), an unknown is
//! *relevant* when two completions differing only in it decide differently, and [`next`] ranks the
//! relevant unknowns by how much observing each settles the decision.
//!
//! Exact: the completions are the activation patterns of the combination analysis, walked by the
//! same incremental Gray-code plan (`combinations::Plan`), recording each pattern's outcome. Unknowns
//! without a path to an option through arguments active in some completion are never relevant and are not enumerated (each doubles every count).
//! The others are bounded by [`MAX_ENUMERATED`] by default (2^20 completions, a 2 MiB table);
//! beyond the caller's bound the analysis refuses ([`UnknownError::TooMany`]).
//!
//! The decision's `selected` is unchanged by unknowns: it is the outcome with every unknown
//! inactive (the state as given), so clients that ignore `determined` see what they saw before.

use rayon::prelude::*;

use super::combinations::{Enumeration, Plan};
use crate::mup::{MupFramework, State, activation};
use crate::qbaf::interrupt::{self, interrupted};
use crate::qbaf::semantics::Semantics;
use crate::with_semantics;

/// The default bound on unknowns that can be relevant (those with a path to an option).
pub const MAX_ENUMERATED: usize = 20;
/// The largest bound a caller may set: 2^24 completions (32 MiB of outcomes).
pub const MAX_ENUMERATED_LIMIT: usize = 24;
/// At most this many unknowns in all (the completion counts are `u64`).
pub const MAX_UNKNOWNS: usize = 63;

/// A decision outcome: an option chosen alone, or a tie (whatever the tie policy then picks).
/// Options are positions in [`MupFramework::options`].
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Outcome {
    Selected(usize),
    /// The tied options, ascending.
    Tie(Vec<usize>),
}

impl Outcome {
    fn from_mask(mask: u64) -> Self {
        if mask.count_ones() == 1 {
            Outcome::Selected(mask.trailing_zeros() as usize)
        } else {
            Outcome::Tie((0..64).filter(|k| mask >> k & 1 == 1).collect())
        }
    }

    /// "choose "Repeat the test"" or "find "A" and "B" tied", for sentences.
    pub fn words(&self, framework: &MupFramework) -> String {
        let name = |k: usize| {
            let o = framework.options()[k];
            let label = framework.info(o).label.clone();
            format!(
                "\"{}\"",
                label.unwrap_or_else(|| framework.qbaf().id(o).to_string())
            )
        };
        match self {
            Outcome::Selected(k) => format!("choose {}", name(*k)),
            Outcome::Tie(tied) => {
                let names: Vec<String> = tied.iter().map(|&k| name(k)).collect();
                format!("find {} tied", names.join(" and "))
            }
        }
    }
}

/// One possible outcome and how many completions lead to it.
#[derive(Clone, Debug, PartialEq)]
pub struct OutcomeCount {
    pub outcome: Outcome,
    pub completions: u64,
    /// Σ over those completions of Π p_active (or 1 − p_active); only when priors were given.
    pub probability: Option<f64>,
}

/// Why the unknowns cannot be analysed; `index` is the position in the unknown list.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnknownError {
    #[error("unknown[{index}]: an option is always active, it cannot be unknown")]
    Option { index: usize },
    #[error(
        "unknown[{index}]: a derived argument follows its supporters; name its supporters as unknown"
    )]
    Derived { index: usize },
    #[error("unknown[{index}]: the argument is active; an unknown cannot also be active")]
    Active { index: usize },
    #[error("unknown[{index}]: named twice")]
    Duplicate { index: usize },
    #[error("at most {MAX_UNKNOWNS} unknowns, not {count}")]
    TooManyUnknowns { count: usize },
    #[error(
        "{relevant} unknowns have a path to an option; at most {limit} are enumerated exactly \
         (2^{limit} completions)"
    )]
    TooMany { relevant: usize, limit: usize },
    #[error("p_active[{index}] must be a probability in [0, 1], not {value}")]
    Prior { index: usize, value: f64 },
    #[error("p_active has {given} entries for {unknowns} unknowns")]
    PriorCount { given: usize, unknowns: usize },
    #[error("the unknown-observation analysis handles at most 64 options")]
    TooManyOptions,
}

/// The completions of a set of unknowns, summarised.
#[derive(Clone, Debug, PartialEq)]
pub struct Completions {
    /// The unknowns as given (argument indices).
    pub unknown: Vec<usize>,
    /// The unknowns with a path to an option, enumerated (in `unknown` order); bit k of a
    /// completion is `enumerated[k]`.
    pub enumerated: Vec<usize>,
    /// Every completion gives the same outcome.
    pub determined: bool,
    /// The possible outcomes, the likeliest first (with priors), then most completions, then
    /// outcome order.
    pub outcomes: Vec<OutcomeCount>,
    /// The relevant unknowns (argument indices, in `unknown` order).
    pub relevant: Vec<usize>,
    /// Whether `p_active` priors were given (else every completion weighs the same).
    pub priors: bool,
    /// P(active) of each enumerated unknown (0.5 without priors).
    p: Vec<f64>,
    /// `table[completion]`: index into `distinct`.
    table: Vec<u16>,
    distinct: Vec<Outcome>,
}

/// Checks the unknowns against the state: not options, not derived, not active, not repeated, and
/// priors (one per unknown) in [0, 1]. The one home of these rules for every path.
pub fn check(
    framework: &MupFramework,
    state: &State,
    unknown: &[usize],
    p_active: Option<&[f64]>,
) -> Result<(), UnknownError> {
    if unknown.len() > MAX_UNKNOWNS {
        return Err(UnknownError::TooManyUnknowns {
            count: unknown.len(),
        });
    }
    if framework.options().len() > 64 {
        return Err(UnknownError::TooManyOptions);
    }
    for (index, &a) in unknown.iter().enumerate() {
        if framework.is_option(a) {
            return Err(UnknownError::Option { index });
        }
        if framework.is_derived(a) {
            return Err(UnknownError::Derived { index });
        }
        if state.explicit.get(a).copied().unwrap_or(false) {
            return Err(UnknownError::Active { index });
        }
        if unknown[..index].contains(&a) {
            return Err(UnknownError::Duplicate { index });
        }
    }
    if let Some(p) = p_active {
        if p.len() != unknown.len() {
            return Err(UnknownError::PriorCount {
                given: p.len(),
                unknowns: unknown.len(),
            });
        }
        if let Some((index, &value)) = p
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && (0.0..=1.0).contains(*v)))
        {
            return Err(UnknownError::Prior { index, value });
        }
    }
    Ok(())
}

/// Enumerates every completion of `unknown` (argument indices) for `state` and summarises them.
/// `p_active[i]` is the prior probability that `unknown[i]` is active (independent priors);
/// `limit` bounds the unknowns with a path to an option (at most [`MAX_ENUMERATED_LIMIT`]).
pub fn completions(
    framework: &MupFramework,
    state: &State,
    unknown: &[usize],
    p_active: Option<&[f64]>,
    limit: usize,
) -> Result<Completions, UnknownError> {
    check(framework, state, unknown, p_active)?;
    let limit = limit.min(MAX_ENUMERATED_LIMIT);
    // An unknown can matter only through arguments active in some completion: reach the options
    // through those (every explicit and unknown argument on, derived ones following).
    let mut possible = state.explicit.clone();
    possible.resize(framework.qbaf().len(), false);
    for &a in unknown {
        possible[a] = true;
    }
    let possible = activation::closure(framework, &possible, &[]);
    let reach = framework
        .topology()
        .reaching(framework.options(), |a| possible[a]);
    let enumerated: Vec<usize> = unknown.iter().copied().filter(|&a| reach[a]).collect();
    if enumerated.len() > limit {
        return Err(UnknownError::TooMany {
            relevant: enumerated.len(),
            limit,
        });
    }
    let p: Vec<f64> = enumerated
        .iter()
        .map(|a| {
            let i = unknown.iter().position(|u| u == a).unwrap_or_default();
            p_active.map_or(0.5, |p| p[i])
        })
        .collect();
    let masks = outcome_masks(framework, state, &enumerated);
    let mut distinct: Vec<u64> = Vec::new();
    let table: Vec<u16> = masks
        .iter()
        .map(|&m| {
            let i = distinct.iter().position(|&d| d == m).unwrap_or_else(|| {
                distinct.push(m);
                distinct.len() - 1
            });
            i as u16
        })
        .collect();
    let distinct: Vec<Outcome> = distinct.into_iter().map(Outcome::from_mask).collect();
    let weights = weights(&p);
    let idle = (unknown.len() - enumerated.len()) as u32;
    let mut counts = vec![0u64; distinct.len()];
    let mut mass = vec![0.0; distinct.len()];
    for (&o, &w) in table.iter().zip(&weights) {
        counts[o as usize] += 1;
        mass[o as usize] += w;
    }
    let mut outcomes: Vec<OutcomeCount> = distinct
        .iter()
        .zip(counts.iter().zip(&mass))
        .map(|(o, (&c, &m))| OutcomeCount {
            outcome: o.clone(),
            completions: c << idle,
            probability: p_active.map(|_| m),
        })
        .collect();
    outcomes.sort_by(|a, b| {
        let p = |o: &OutcomeCount| o.probability.unwrap_or(0.0);
        p(b).total_cmp(&p(a))
            .then(b.completions.cmp(&a.completions))
            .then_with(|| a.outcome.cmp(&b.outcome))
    });
    let relevant: Vec<usize> = enumerated
        .iter()
        .enumerate()
        .filter(|&(k, _)| {
            let bit = 1usize << k;
            (0..table.len()).any(|m| m & bit == 0 && table[m] != table[m | bit])
        })
        .map(|(_, &a)| a)
        .collect();
    Ok(Completions {
        unknown: unknown.to_vec(),
        enumerated,
        determined: distinct.len() == 1,
        outcomes,
        relevant,
        priors: p_active.is_some(),
        p,
        table,
        distinct,
    })
}

impl Completions {
    /// The distinct outcomes, in the order [`Completions::outcome_index`] numbers them.
    pub fn distinct(&self) -> &[Outcome] {
        &self.distinct
    }

    /// The index into [`Completions::distinct`] of completion `completion`'s outcome (bit k =
    /// `enumerated[k]` active); `None` beyond the completions.
    pub fn outcome_index(&self, completion: usize) -> Option<usize> {
        self.table.get(completion).map(|&i| usize::from(i))
    }
}

/// The probability of each completion under independent priors `p`: built one unknown at a time,
/// each step doubling the table.
fn weights(p: &[f64]) -> Vec<f64> {
    let mut w = vec![1.0];
    for &pk in p {
        let half = w.len();
        w.extend_from_within(..);
        for (m, v) in w.iter_mut().enumerate() {
            *v *= if m >= half { pk } else { 1.0 - pk };
        }
    }
    w
}

/// The candidate-top mask (`Plan::top_mask`) of every completion, indexed by completion (bit k =
/// `enumerated[k]` active), from the Gray-code walk of the combination analysis split over the cores.
fn outcome_masks(framework: &MupFramework, state: &State, enumerated: &[usize]) -> Vec<u64> {
    let e = Enumeration {
        free: enumerated.to_vec(),
        removed: Vec::new(),
        conditions: Vec::new(),
    };
    let plan = Plan::new(framework, state, &e);
    let topo = framework.topology();
    // The plan numbers its bits by how much each reaches; map them back to `enumerated`.
    let to_user: Vec<u32> = plan
        .free_pos
        .iter()
        .map(|&p| {
            let a = topo.order()[p as usize] as usize;
            enumerated.iter().position(|&u| u == a).unwrap_or_default() as u32
        })
        .collect();
    let bits = enumerated.len() as u32;
    let total = 1u64 << bits;
    let chunk_bits = bits.saturating_sub(12).min(12);
    let chunks = 1u64 << chunk_bits;
    let len = total >> chunk_bits;
    let token = interrupt::current();
    let parts: Vec<Vec<(u64, u64)>> = with_semantics!(state.semantics, S => (0..chunks)
        .into_par_iter()
        .map(|c| interrupt::carry(&token, || walk::<S>(&plan, &to_user, c * len, len)))
        .collect());
    let mut out = vec![0u64; total as usize];
    for (user, top) in parts.into_iter().flatten() {
        out[user as usize] = top;
    }
    out
}

/// Gray-code indices `start .. start + len`: (completion in `enumerated` bits, top mask) each.
fn walk<S: Semantics>(plan: &Plan<'_>, to_user: &[u32], start: u64, len: u64) -> Vec<(u64, u64)> {
    let n = plan.topo.len();
    let mut active = vec![false; n];
    let mut sigma = vec![0.0; n];
    let mut mask = start ^ (start >> 1);
    let user_of = |mask: u64| {
        (0..to_user.len())
            .filter(|&b| mask >> b & 1 == 1)
            .fold(0u64, |u, b| u | 1 << to_user[b])
    };
    let mut user = user_of(mask);
    plan.full::<S>(mask, &mut active, &mut sigma);
    let mut out = Vec::with_capacity(len as usize);
    out.push((user, plan.top_mask(&sigma)));
    for i in start + 1..start + len {
        if i % 1024 == 0 && interrupted() {
            break;
        }
        let bit = i.trailing_zeros() as usize;
        mask ^= 1 << bit;
        user ^= 1 << to_user[bit];
        plan.toggled::<S>(bit, mask, &mut active, &mut sigma);
        out.push((user, plan.top_mask(&sigma)));
    }
    out
}

/// What observing one relevant unknown would leave.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// The unknown (argument index).
    pub argument: usize,
    /// The probability that the decision is determined once it is observed.
    pub p_determined: f64,
    /// The expected number of outcomes still possible once it is observed.
    pub expected_outcomes: f64,
    /// The outcomes still possible if it is active, and if it is not (ascending).
    pub if_active: Vec<Outcome>,
    pub if_inactive: Vec<Outcome>,
    /// For the robot to say: "Whether "Lost balance …" holds settles it only if it does: …".
    pub sentence: String,
}

/// The relevant unknowns ranked by what observing each settles: the probability that the decision
/// is then determined (highest first), then the expected number of outcomes left (fewest first),
/// then the order of `unknown`. Probabilities use the priors, or 1/2 each without them. Empty when
/// the decision is determined; irrelevant unknowns settle nothing and are not listed.
pub fn next(framework: &MupFramework, c: &Completions) -> Vec<Check> {
    if c.determined {
        return Vec::new();
    }
    let mut checks: Vec<(usize, Check)> = c
        .enumerated
        .iter()
        .enumerate()
        .filter(|(_, a)| c.relevant.contains(a))
        .map(|(k, &a)| {
            let bit = 1usize << k;
            let mut seen = [vec![false; c.distinct.len()], vec![false; c.distinct.len()]];
            for (m, &o) in c.table.iter().enumerate() {
                seen[usize::from(m & bit != 0)][o as usize] = true;
            }
            let side = |s: &[bool]| -> Vec<Outcome> {
                let mut v: Vec<Outcome> = s
                    .iter()
                    .enumerate()
                    .filter(|(_, on)| **on)
                    .map(|(i, _)| c.distinct[i].clone())
                    .collect();
                v.sort();
                v
            };
            let (if_inactive, if_active) = (side(&seen[0]), side(&seen[1]));
            let p = c.p[k];
            let (n1, n0) = (if_active.len() as f64, if_inactive.len() as f64);
            let p_determined =
                p * f64::from(u8::from(n1 == 1.0)) + (1.0 - p) * f64::from(u8::from(n0 == 1.0));
            let expected_outcomes = p * n1 + (1.0 - p) * n0;
            let sentence = sentence(framework, a, &if_active, &if_inactive);
            let order = c.unknown.iter().position(|&u| u == a).unwrap_or_default();
            (
                order,
                Check {
                    argument: a,
                    p_determined,
                    expected_outcomes,
                    if_active,
                    if_inactive,
                    sentence,
                },
            )
        })
        .collect();
    checks.sort_by(|(ia, a), (ib, b)| {
        b.p_determined
            .total_cmp(&a.p_determined)
            .then(a.expected_outcomes.total_cmp(&b.expected_outcomes))
            .then(ia.cmp(ib))
    });
    checks.into_iter().map(|(_, c)| c).collect()
}

fn sentence(
    framework: &MupFramework,
    a: usize,
    if_active: &[Outcome],
    if_inactive: &[Outcome],
) -> String {
    let label = framework
        .info(a)
        .label
        .clone()
        .unwrap_or_else(|| framework.qbaf().id(a).to_string());
    let what = format!("Whether \"{label}\" holds");
    match (if_active, if_inactive) {
        ([yes], [no]) => format!(
            "{what} settles it: if it does, the robot would {}; if not, it would {}.",
            yes.words(framework),
            no.words(framework)
        ),
        ([yes], no) => format!(
            "{what} settles it only if it does: the robot would then {}; if not, {} outcomes stay possible.",
            yes.words(framework),
            no.len()
        ),
        (yes, [no]) => format!(
            "{what} settles it only if it does not: the robot would then {}; if it does, {} outcomes stay possible.",
            no.words(framework),
            yes.len()
        ),
        (yes, no) => format!(
            "{what} does not settle it alone: {} outcomes stay possible if it does, {} if not.",
            yes.len(),
            no.len()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::{Activation, ArgumentInfo, Profile, Sign, TiePolicy};
    use crate::qbaf::RelationKind::{Attack, Support};
    use crate::qbaf::{Qbaf, SemanticsKind};

    /// o1 ← d (attack), o2 ← d (support), d derived ← {y, z}; o1 ← x (support) ← w (attack).
    /// Two users in conflict (every option is a candidate).
    fn framework() -> (MupFramework, State) {
        let ids = ["o1", "o2", "x", "y", "z", "d", "w"];
        let q = Qbaf::of(
            &ids,
            &[
                (Support, "x", "o1"),
                (Support, "y", "d"),
                (Support, "z", "d"),
                (Attack, "d", "o1"),
                (Support, "d", "o2"),
                (Attack, "w", "x"),
            ],
        );
        let mut info = vec![ArgumentInfo::default(); ids.len()];
        info[5].activation = Activation::AnySupporter;
        info[3].label = Some("Y seen".into());
        let users = vec!["u1".to_string(), "u2".to_string()];
        let f = MupFramework::new(q, vec![0, 1], info, users.clone()).unwrap();
        let mut profile = Profile::new(users, 2);
        profile.set(0, 0, Sign::Plus);
        profile.set(0, 1, Sign::Minus);
        profile.set(1, 0, Sign::Minus);
        profile.set(1, 1, Sign::Plus);
        let state = State {
            explicit: vec![false; ids.len()],
            base: vec![0.5; ids.len()],
            profile,
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        };
        (f, state)
    }

    #[test]
    fn rules_name_the_unknown() {
        let (f, mut s) = framework();
        let e = |s: &State, u: &[usize]| completions(&f, s, u, None, 20).unwrap_err();
        assert_eq!(e(&s, &[2, 0]), UnknownError::Option { index: 1 });
        assert_eq!(e(&s, &[5]), UnknownError::Derived { index: 0 });
        assert_eq!(e(&s, &[2, 2]), UnknownError::Duplicate { index: 1 });
        s.explicit[3] = true;
        assert_eq!(e(&s, &[2, 3]), UnknownError::Active { index: 1 });
        s.explicit[3] = false;
        assert_eq!(
            completions(&f, &s, &[2], Some(&[1.5]), 20).unwrap_err(),
            UnknownError::Prior {
                index: 0,
                value: 1.5
            }
        );
        assert_eq!(
            completions(&f, &s, &[2, 3], Some(&[0.5]), 20).unwrap_err(),
            UnknownError::PriorCount {
                given: 1,
                unknowns: 2
            }
        );
        assert_eq!(
            completions(&f, &s, &[2, 3, 4], None, 2).unwrap_err(),
            UnknownError::TooMany {
                relevant: 3,
                limit: 2
            }
        );
    }

    #[test]
    fn counts_relevance_priors_and_next_by_hand() {
        let (f, s) = framework();
        // y, z, w unknown; x inactive, so w (which only attacks x) can change nothing and is not
        // enumerated. Without d the options tie at 0.5; with d, o2 is stronger.
        let c = completions(&f, &s, &[3, 4, 6], Some(&[0.2, 0.1, 0.9]), 20).unwrap();
        assert_eq!(c.enumerated, [3, 4]);
        assert!(!c.determined);
        assert_eq!(c.relevant, [3, 4]);
        let got: Vec<(Outcome, u64)> = c
            .outcomes
            .iter()
            .map(|o| (o.outcome.clone(), o.completions))
            .collect();
        // Each of the 4 completions of y, z counts twice (w either way); the likelier outcome
        // comes first: P(tie) = P(neither y nor z) = 0.8 · 0.9.
        assert_eq!(
            got,
            [(Outcome::Tie(vec![0, 1]), 2), (Outcome::Selected(1), 6)]
        );
        assert!((c.outcomes[0].probability.unwrap() - 0.72).abs() < 1e-12);
        assert!((c.outcomes[1].probability.unwrap() - 0.28).abs() < 1e-12);
        let n = next(&f, &c);
        assert_eq!(n.iter().map(|k| k.argument).collect::<Vec<_>>(), [3, 4]);
        // Observing y: determined (o2) if it holds (0.2), else both outcomes stay.
        assert!((n[0].p_determined - 0.2).abs() < 1e-12);
        assert!((n[0].expected_outcomes - 1.8).abs() < 1e-12);
        assert!((n[1].p_determined - 0.1).abs() < 1e-12);
        assert_eq!(
            n[0].sentence,
            "Whether \"Y seen\" holds settles it only if it does: the robot would then choose \"o2\"; if not, 2 outcomes stay possible."
        );
        // With x active, w is relevant too; without priors every completion weighs 1/2^k.
        let mut s = s;
        s.explicit[2] = true;
        let c = completions(&f, &s, &[3, 4, 6], None, 20).unwrap();
        assert_eq!(c.enumerated, [3, 4, 6]);
        assert!(c.outcomes.iter().all(|o| o.probability.is_none()));
        // A determined decision has nothing to check.
        let c = completions(&f, &s, &[], None, 20).unwrap();
        assert!(c.determined && next(&f, &c).is_empty());
        assert_eq!(c.outcomes[0].completions, 1);
    }

    #[test]
    fn weights_are_products_of_priors() {
        let w = weights(&[0.2, 0.7]);
        let want = [0.8 * 0.3, 0.2 * 0.3, 0.8 * 0.7, 0.2 * 0.7];
        for (a, b) in w.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
