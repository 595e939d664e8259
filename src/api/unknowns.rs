//! Unknown observations, what to check next, the margin and preference orders at the edge (issue
//! 25): the one reading of `unknown`, `p_active`, `orders` and `extraction` and the wire shapes of
//! their answers, shared by `POST /v1/evaluate`, sessions, change sets, interactions and what-if.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::unknown::{self, Check, Outcome, OutcomeCount, UnknownError};
use crate::app::rejection::Rejection;
use crate::explain::robustness::Margin;
use crate::mup::extraction::{Extraction, PreferenceOrder};
use crate::mup::{MupFramework, State};
use crate::qbaf::Qbaf;

/// One possible outcome of the completions of the unknowns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct OutcomeView {
    /// `resolved` (one option chosen) or `tie`.
    pub status: crate::mup::DecisionStatus,
    /// The option chosen; null for a tie.
    #[schema(required = true)]
    pub selected: Option<String>,
    /// The tied options (empty when resolved).
    pub tied: Vec<String>,
    /// Completions leading to it.
    pub completions: u64,
    /// Its probability under `p_active`; absent without priors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub probability: Option<f64>,
}

/// An unknown worth observing, with what observing it settles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct NextView {
    pub argument: String,
    /// The probability that the decision is determined once it is observed.
    pub p_determined: f64,
    /// The expected number of outcomes still possible once it is observed.
    pub expected_outcomes: f64,
    /// For the robot to say.
    pub sentence: String,
}

/// The margin ε of a decision: no change of at most `lower` in each active non-option argument's
/// base score changes the outcome; the `perturbation` (at most `upper` each) does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MarginView {
    /// Sound lower bound.
    pub lower: f64,
    /// The largest change of a perturbation found to change the outcome; null when none was found.
    #[schema(required = true)]
    pub upper: Option<f64>,
    /// That perturbation: argument id → new base score.
    pub perturbation: BTreeMap<String, f64>,
    /// For people.
    pub sentence: String,
}

impl OutcomeView {
    /// The wire form of a domain outcome.
    pub fn new(framework: &MupFramework, o: &OutcomeCount) -> Self {
        let ids = framework.option_ids();
        let (status, selected, tied) = match &o.outcome {
            Outcome::Selected(k) => (
                crate::mup::DecisionStatus::Resolved,
                Some(ids[*k].to_string()),
                Vec::new(),
            ),
            Outcome::Tie(t) => (
                crate::mup::DecisionStatus::Tie,
                None,
                t.iter().map(|&k| ids[k].to_string()).collect(),
            ),
        };
        Self {
            status,
            selected,
            tied,
            completions: o.completions,
            probability: o.probability,
        }
    }
}

impl NextView {
    pub fn new(framework: &MupFramework, c: &Check) -> Self {
        Self {
            argument: framework.qbaf().id(c.argument).to_string(),
            p_determined: c.p_determined,
            expected_outcomes: c.expected_outcomes,
            sentence: c.sentence.clone(),
        }
    }
}

impl MarginView {
    pub fn new(framework: &MupFramework, m: &Margin) -> Self {
        Self {
            lower: m.lower,
            upper: m.upper,
            perturbation: m
                .perturbation
                .iter()
                .map(|&(a, v)| (framework.qbaf().id(a).to_string(), v))
                .collect(),
            sentence: m.sentence.clone(),
        }
    }
}

/// The unknown-observation answer of a framework and state (the fields `determined`, `outcomes`,
/// `relevant` and, when asked, `next`), with errors naming `unknown[i]` / `p_active[i]`. `unknown`
/// and `p_active` are as the request gave them (ids resolved to indices by the caller).
pub fn unknowns_view(
    framework: &MupFramework,
    state: &State,
    unknown: &[usize],
    p_active: Option<&[f64]>,
    with_next: bool,
) -> Result<UnknownsView, Rejection> {
    let c = unknown::completions(framework, state, unknown, p_active, unknown::MAX_ENUMERATED)
        .map_err(|e| unknown_problem(framework, unknown, &e))?;
    let q = framework.qbaf();
    Ok(UnknownsView {
        determined: c.determined,
        outcomes: c
            .outcomes
            .iter()
            .map(|o| OutcomeView::new(framework, o))
            .collect(),
        relevant: c.relevant.iter().map(|&a| q.id(a).to_string()).collect(),
        next: with_next.then(|| {
            unknown::next(framework, &c)
                .iter()
                .map(|k| NextView::new(framework, k))
                .collect()
        }),
    })
}

/// The unknown-observation fields of a decision, in wire form.
#[derive(Clone, Debug, PartialEq)]
pub struct UnknownsView {
    pub determined: bool,
    pub outcomes: Vec<OutcomeView>,
    pub relevant: Vec<String>,
    pub next: Option<Vec<NextView>>,
}

/// The problem document of an unknown-observation error, naming the field and argument.
pub fn unknown_problem(framework: &MupFramework, unknown: &[usize], e: &UnknownError) -> Rejection {
    let id = |i: usize| framework.qbaf().id(unknown[i]).to_string();
    let detail = e.to_string();
    match *e {
        UnknownError::Option { index }
        | UnknownError::Derived { index }
        | UnknownError::Active { index }
        | UnknownError::Duplicate { index } => {
            Rejection::invalid(format!("unknown[{index}]"), detail).with_argument(id(index))
        }
        UnknownError::Prior { index, .. } => {
            Rejection::invalid(format!("p_active[{index}]"), detail).with_argument(id(index))
        }
        UnknownError::PriorCount { .. } => Rejection::invalid("p_active", detail),
        UnknownError::TooMany { limit, .. } => {
            Rejection::invalid("unknown", detail).with_limit("unknown", limit as u64)
        }
        UnknownError::TooManyUnknowns { .. } => Rejection::invalid("unknown", detail)
            .with_limit("unknown", unknown::MAX_UNKNOWNS as u64),
        UnknownError::TooManyOptions => Rejection::invalid("unknown", detail),
    }
}

/// Base scores from preference orders (issue 25): user → order over the user's own arguments,
/// under the extraction function named (default `from_rank_edged`). Errors name `orders.<user>`
/// with the position in the order, or `extraction`. `owns(a, user)` says whether argument a is
/// the user's own; `scored(a)` says whether argument a was given
/// a base score explicitly (then it may not be ordered too). Returns (argument index, score).
pub fn order_scores(
    qbaf: &Qbaf,
    owns: impl Fn(usize, &str) -> bool,
    orders: &BTreeMap<String, String>,
    extraction: Option<&str>,
    scored: impl Fn(usize) -> bool,
) -> Result<Vec<(usize, f64)>, Rejection> {
    let f: Extraction = match extraction {
        Some(name) => name
            .parse()
            .map_err(|e: String| Rejection::invalid("extraction", e))?,
        None => Extraction::default(),
    };
    let mut out = Vec::new();
    for (user, text) in orders {
        let field = format!("orders.{user}");
        let order = PreferenceOrder::parse(text)
            .map_err(|e| Rejection::invalid(&field, format!("{text:?} {e}")))?;
        for (item, (_, score)) in order.items.iter().zip(order.base_scores(f)) {
            let at = |what: String| {
                Rejection::invalid(
                    &field,
                    format!("{text:?} at position {}: {what}", item.position),
                )
                .with_argument(&item.id)
            };
            let a = qbaf
                .index_of(&item.id)
                .ok_or_else(|| at(format!("{} is not an argument", item.id)))?;
            if !owns(a, user) {
                return Err(at(format!(
                    "{} is not an argument of {user}; an order ranks its user's own arguments",
                    item.id
                )));
            }
            if scored(a) {
                return Err(at(format!(
                    "{} also gives a base_score; give an argument either a score or a place in an order",
                    item.id
                )));
            }
            out.push((a, score));
        }
    }
    Ok(out)
}

/// The argument indices of `unknown` ids, in their order; an id that is not an argument is
/// refused naming `unknown[i]`.
pub fn unknown_indices(qbaf: &Qbaf, ids: &[String]) -> Result<Vec<usize>, Rejection> {
    ids.iter()
        .enumerate()
        .map(|(i, id)| qbaf.index_of(id).ok_or_else(|| not_an_argument(i, id)))
        .collect()
}

/// `unknown[i]` names no argument.
pub fn not_an_argument(i: usize, id: &str) -> Rejection {
    Rejection::invalid(
        format!("unknown[{i}]"),
        format!("unknown {id:?} is not an argument"),
    )
    .with_argument(id)
}

/// `p_active` of another length than `unknown`, refused before the unknowns are split or
/// resolved (as `analysis::unknown::check` words it).
pub fn check_prior_count(unknown: &[String], p_active: Option<&[f64]>) -> Result<(), Rejection> {
    match p_active {
        Some(p) if p.len() != unknown.len() => Err(Rejection::invalid(
            "p_active",
            UnknownError::PriorCount {
                given: p.len(),
                unknowns: unknown.len(),
            }
            .to_string(),
        )),
        _ => Ok(()),
    }
}

/// Checks resolved unknowns and their priors against the state they apply to (not options, not
/// derived, not active, not repeated; priors in [0, 1], one per unknown): the one rule of every
/// path, refusing with the field and argument.
pub fn check_unknowns(
    framework: &MupFramework,
    state: &State,
    unknown: &[usize],
    p_active: Option<&[f64]>,
) -> Result<(), Rejection> {
    unknown::check(framework, state, unknown, p_active)
        .map_err(|e| unknown_problem(framework, unknown, &e))
}

/// `p_active` or `next` without `unknown`: the refusal every path gives.
pub fn needs_unknown(field: &str) -> Rejection {
    match field {
        "next" => Rejection::invalid("next", "what to check next needs `unknown`"),
        _ => Rejection::invalid(field, format!("{field} needs `unknown`")),
    }
}

/// The issue-25 parts of a decision in wire form: the unknowns' answer (with `next` when asked)
/// and the margin (when asked). One function for `POST /v1/evaluate` and the session decision, so
/// both answer the same.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Extras {
    pub determined: Option<bool>,
    pub outcomes: Option<Vec<OutcomeView>>,
    pub relevant: Option<Vec<String>>,
    pub next: Option<Vec<NextView>>,
    pub margin: Option<MarginView>,
}

/// [`Extras`] of `state` (evaluated as `evaluation`) with the unknowns `unknown` (argument
/// indices and priors, already checked), `next` and `robustness` as asked.
pub fn extras(
    framework: &MupFramework,
    state: &State,
    evaluation: &crate::mup::Evaluation,
    unknown: Option<(&[usize], Option<&[f64]>)>,
    next: bool,
    robustness: bool,
) -> Result<Extras, Rejection> {
    let mut out = Extras::default();
    if let Some((u, p)) = unknown {
        let v = unknowns_view(framework, state, u, p, next)?;
        out.determined = Some(v.determined);
        out.outcomes = Some(v.outcomes);
        out.relevant = Some(v.relevant);
        out.next = v.next;
    }
    if robustness {
        let m = crate::explain::robustness::margin(framework, state, evaluation, None);
        out.margin = Some(MarginView::new(framework, &m));
    }
    Ok(out)
}

/// The base scores `orders` give under `extraction` ([`order_scores`]), or none without orders;
/// an extraction function without orders is refused. The one reading of both fields.
pub fn order_base_scores(
    qbaf: &Qbaf,
    owns: impl Fn(usize, &str) -> bool,
    orders: Option<&BTreeMap<String, String>>,
    extraction: Option<&str>,
    scored: impl Fn(usize) -> bool,
) -> Result<Vec<(usize, crate::qbaf::BaseScore)>, Rejection> {
    match orders {
        Some(orders) => order_scores(qbaf, owns, orders, extraction, scored)?
            .into_iter()
            .map(|(a, score)| {
                crate::qbaf::BaseScore::new(score)
                    .map(|s| (a, s))
                    .map_err(|e| Rejection::invalid("extraction", e.to_string()))
            })
            .collect(),
        None if extraction.is_some() => Err(Rejection::invalid(
            "extraction",
            "an extraction function needs `orders`",
        )),
        None => Ok(Vec::new()),
    }
}
