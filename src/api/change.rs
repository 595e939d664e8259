//! Change explanations at the edge (`POST /v1/evaluate/change`, a session event's explanation,
//! what-if, `mupqbaf evaluate --change`): two evaluated MUP-QBAF states in, both decisions, whether
//! the options' order changed, and the minimal sufficient, counterfactual and necessary sets out
//! ([`crate::explain::change`]).

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::app::session::Session;
use crate::explain::change::{
    self, Cmp, Decided, Mood, MupChange, explain_change_within, selects, semantics_strengths,
};

use super::evaluate::EvaluateRequest;
use super::wire::Decision;
use crate::app::compute::{Estimate, change_estimate_of};
use crate::app::rejection::Rejection;
use crate::mup::{MupFramework, State};

/// Body of `POST /v1/evaluate/change`: two `POST /v1/evaluate` bodies with the same options and
/// semantics (their `explain`, `counterfactuals` and `topics` are not used here).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "before": {"arguments": [{"id": "r", "label": "Repeat the test"}, {"id": "not_r", "label": "Do not repeat the test"}, {"id": "CG5", "owner": "caregiver", "label": "Allow retaking tests after failures"}], "relations": [{"type": "support", "from": "CG5", "to": "r"}, {"type": "attack", "from": "CG5", "to": "not_r"}], "options": ["r", "not_r"]},
    "after": {"arguments": [{"id": "r", "label": "Repeat the test"}, {"id": "not_r", "label": "Do not repeat the test"}, {"id": "CG5", "owner": "caregiver", "label": "Allow retaking tests after failures"}, {"id": "T3", "owner": "task", "base_score": 0.9, "label": "Lost balance in the SPPB standing-balance test"}], "relations": [{"type": "support", "from": "CG5", "to": "r"}, {"type": "attack", "from": "CG5", "to": "not_r"}, {"type": "attack", "from": "T3", "to": "r"}, {"type": "support", "from": "T3", "to": "not_r"}], "options": ["r", "not_r"]}
}))]
pub struct ChangeRequest {
    pub before: EvaluateRequest,
    pub after: EvaluateRequest,
}

/// The relation of two options' strengths (equal within MUPCR's 1e-9 tie band).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PairOrder {
    pub a: String,
    pub b: String,
    /// `<`, `=` or `>`: σ(a) against σ(b).
    #[schema(pattern = "^(<|=|>)$", example = ">")]
    pub relation: String,
}

/// How far the search for explanations went. It visits subsets of the candidates by increasing
/// size under a time budget: exact (every subset) while the budget lasts; when it runs out, every
/// minimal set up to `max_size` is listed, with those of the next size found before it ran out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ChangeSearch {
    /// Every subset of the candidates was examined: the sets are all the minimal ones.
    pub exact: bool,
    /// Every subset up to this size was examined; larger minimal sets may exist when not exact.
    pub max_size: usize,
    /// Reversals evaluated.
    pub evaluated: usize,
    /// The time the search was given, in milliseconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false, example = 2000)]
    pub budget_ms: Option<u64>,
    /// Subsets of the candidates whose sufficiency was decided, the empty set included
    /// (2^candidates when exact).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub subsets_examined: Option<u64>,
    /// Subsets of size `max_size` + 1 examined before the budget ran out (0 when exact).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub next_size_examined: Option<u64>,
    /// Remarks, e.g. that the search was cut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub note: Option<String>,
}

/// Why the decision changed from one state to another (Kampik, Čyras & Ruiz Alarcón 2024): the
/// minimal sets of arguments (ids) that explain the change of the options' order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ChangeExplanationView {
    pub before: Decision,
    pub after: Decision,
    /// Whether the selected option (or the tie) differs.
    pub decision_changed: bool,
    /// Whether the options' order differs (a strength inconsistency): explanations other than
    /// the empty set exist exactly then.
    pub order_changed: bool,
    pub order_before: Vec<PairOrder>,
    pub order_after: Vec<PairOrder>,
    /// The arguments searched: those that differ between the states and reach an option.
    pub candidates: Vec<String>,
    /// Minimal S such that reverting everything outside S keeps the order changed.
    pub sufficient: Vec<Vec<String>>,
    /// Minimal sufficient S such that reverting S alone restores the earlier order.
    pub counterfactual: Vec<Vec<String>>,
    /// Minimal necessary S (the paper's Sec. 4: sufficient, and no sufficient set avoids it);
    /// absent when the search was not exact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub necessary: Option<Vec<Vec<String>>>,
    pub search: ChangeSearch,
    /// The change in one sentence ("The robot changed its mind because ...").
    pub sentence: String,
    /// One sentence per counterfactual set, in the same order.
    pub counterfactual_sentences: Vec<String>,
}

/// Explains the change from `before` to `after` (both MUP-QBAF states with the same options and
/// semantics, which the caller checked), the search taking at most
/// [`change::DEFAULT_BUDGET`]. Every path (two evaluate bodies, a session's event, what-if)
/// comes here, so one reading of a change holds for all of them
/// ([`crate::explain::change`]'s module doc).
pub fn explain(before: Decided<'_>, after: Decided<'_>) -> ChangeExplanationView {
    explain_within(before, after, change::DEFAULT_BUDGET)
}

/// Explains the change from session state `before` to `after` (the same framework, so the same
/// options; a semantics switch is explained under the new one): a session event's explanation
/// (`Service::change_at` renders it) and what-if.
pub fn explain_sessions(before: &Session, after: &Session) -> ChangeExplanationView {
    let (b, a) = (before.evaluate(), after.evaluate());
    explain(decided(before, &b), decided(after, &a))
}

/// A session's state as the core sees it.
fn decided<'a>(session: &'a Session, evaluation: &'a crate::mup::Evaluation) -> Decided<'a> {
    Decided {
        framework: session.framework(),
        state: session.state(),
        evaluation,
    }
}

/// [`explain_sessions`] for a change only tried (what-if): the sentences in the conditional.
pub fn explain_what_if(before: &Session, after: &Session) -> ChangeExplanationView {
    let (b, a) = (before.evaluate(), after.evaluate());
    explain_in(
        decided(before, &b),
        decided(after, &a),
        change::DEFAULT_BUDGET,
        Mood::Hypothetical,
    )
}

/// [`explain`] with the search's time budget given.
pub fn explain_within(
    before: Decided<'_>,
    after: Decided<'_>,
    budget: Duration,
) -> ChangeExplanationView {
    explain_in(before, after, budget, Mood::Indicative)
}

/// [`explain_within`] with the sentences in `mood`.
fn explain_in(
    before: Decided<'_>,
    after: Decided<'_>,
    budget: Duration,
    mood: Mood,
) -> ChangeExplanationView {
    let change = MupChange::new(before, after);
    let strengths = semantics_strengths(after.state.semantics);
    let e = explain_change_within(&change.problem, &strengths, budget);
    let ids = |set: &[usize]| {
        set.iter()
            .map(|&u| change.ids[u].clone())
            .collect::<Vec<_>>()
    };
    let option_ids = after.framework.option_ids();
    let chosen = |d: Decided<'_>| {
        let s = &d.evaluation.selection;
        s.selected
            .filter(|_| s.status == crate::mup::DecisionStatus::Resolved)
    };
    let undone: Vec<Option<usize>> = e
        .undone
        .iter()
        .map(|s| selects(after.state, &option_ids, s))
        .collect();
    let (sentence, counterfactual_sentences) =
        change::sentences(&change, &e, chosen(before), chosen(after), &undone, mood);
    let pairs = |order: &[Cmp]| {
        let mut out = Vec::with_capacity(order.len());
        let mut it = order.iter();
        for i in 0..option_ids.len() {
            for j in i + 1..option_ids.len() {
                let rel = match it.next() {
                    Some(Cmp::Less) => "<",
                    Some(Cmp::Equal) => "=",
                    _ => ">",
                };
                out.push(PairOrder {
                    a: option_ids[i].to_string(),
                    b: option_ids[j].to_string(),
                    relation: rel.to_string(),
                });
            }
        }
        out
    };
    let c = &e.coverage;
    let note = (!c.exact).then(|| {
        format!(
            "the search had {} ms for {} candidates: every subset of up to {} of them was examined, and {} of size {} ({} subsets, {} reversals), so larger minimal sets may be missing and necessary sets were not searched",
            budget.as_millis(),
            e.candidates.len(),
            c.max_size,
            c.next_size_examined,
            c.max_size + 1,
            c.examined,
            c.evaluated
        )
    });
    let bd = &before.evaluation.decision;
    let ad = &after.evaluation.decision;
    ChangeExplanationView {
        before: Decision::from(bd),
        after: Decision::from(ad),
        decision_changed: bd.selected != ad.selected || bd.status != ad.status,
        order_changed: e.changed,
        order_before: pairs(&e.order_before),
        order_after: pairs(&e.order_after),
        candidates: ids(&e.candidates),
        sufficient: e.sufficient.iter().map(|s| ids(s)).collect(),
        counterfactual: e.counterfactual.iter().map(|s| ids(s)).collect(),
        necessary: e
            .necessary
            .as_ref()
            .map(|l| l.iter().map(|s| ids(s)).collect()),
        search: ChangeSearch {
            exact: c.exact,
            max_size: c.max_size,
            evaluated: c.evaluated,
            budget_ms: Some(u64::try_from(budget.as_millis()).unwrap_or(u64::MAX)),
            subsets_examined: Some(c.examined),
            next_size_examined: Some(c.next_size_examined),
            note,
        },
        sentence,
        counterfactual_sentences,
    }
}

/// `POST /v1/evaluate/change`: validates both bodies (errors name `before.…` / `after.…`) and
/// explains the change.
pub fn evaluate_change(req: &ChangeRequest) -> Result<ChangeExplanationView, Rejection> {
    Ok(parse_change(req)?.explain())
}

/// Both sides of a change request, validated: MUP-QBAFs with the same options in the same order
/// and the same semantics.
pub struct ChangeSides {
    pub before: (MupFramework, State),
    pub after: (MupFramework, State),
}

/// Validates both sides of a change request (errors name `before.…` / `after.…`).
pub fn parse_change(req: &ChangeRequest) -> Result<ChangeSides, Rejection> {
    let side = |body: &EvaluateRequest, name: &str| {
        for (set, field) in [
            (body.explain.is_some(), "explain"),
            (body.counterfactuals.is_some(), "counterfactuals"),
            (body.topics.is_some(), "topics"),
        ] {
            if set {
                return Err(Rejection::invalid(
                    format!("{name}.{field}"),
                    format!("{field} is not used by /v1/evaluate/change (ask POST /v1/evaluate)"),
                ));
            }
        }
        if body.options.is_none() {
            return Err(Rejection::invalid(
                format!("{name}.options"),
                "a change explanation needs `options` on both sides",
            ));
        }
        body.parse().map_err(|p| {
            let field = p.field.clone().map(|f| format!("{name}.{f}"));
            match field {
                Some(f) => p.with_field(f),
                None => p,
            }
        })
    };
    let b = side(&req.before, "before")?;
    let a = side(&req.after, "after")?;
    let (Some((bf, bs)), Some((af, as_))) = (&b.mup, &a.mup) else {
        return Err(Rejection::invalid(
            "before.options",
            "both sides need options",
        ));
    };
    if bf.option_ids() != af.option_ids() {
        return Err(Rejection::invalid(
            "after.options",
            format!(
                "the options must be the same on both sides, in the same order ({})",
                bf.option_ids().join(", ")
            ),
        ));
    }
    if bs.semantics != as_.semantics {
        return Err(Rejection::invalid(
            "after.semantics",
            "both sides must use the same semantics",
        ));
    }
    let (Some(before), Some(after)) = (b.mup, a.mup) else {
        return Err(Rejection::invalid(
            "before.options",
            "both sides need options",
        ));
    };
    Ok(ChangeSides { before, after })
}

impl ChangeSides {
    /// The change explanation from `before` to `after`.
    pub fn explain(&self) -> ChangeExplanationView {
        let ((bf, bs), (af, as_)) = (&self.before, &self.after);
        let (be, ae) = (bf.evaluate(bs), af.evaluate(as_));
        explain(
            Decided {
                framework: bf,
                state: bs,
                evaluation: &be,
            },
            Decided {
                framework: af,
                state: as_,
                evaluation: &ae,
            },
        )
    }

    /// What [`ChangeSides::explain`] costs (`app::compute::change_estimate_of`, as for
    /// sessions).
    pub fn estimate(&self) -> Estimate {
        let ((bf, bs), (af, as_)) = (&self.before, &self.after);
        change_estimate_of((bf, bs), (af, as_), "after", "explain a smaller change")
    }
}

/// What a change set would lead to (`POST /v1/sessions/{id}/what-if`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WhatIfView {
    /// The session version the change set was tried on (nothing was written: it stays current).
    pub version: i64,
    /// The decision the change set would lead to.
    pub decision: Decision,
    /// Its explanation; the summaries in the conditional ("The robot would choose ...").
    pub explanation: super::wire::Explanation,
    /// Why it would differ from the current decision, in the conditional ("The robot would
    /// change its mind and choose ... if ... were observed").
    pub change: ChangeExplanationView,
    /// When the session would have unknown observations (issue 25): whether the decision would be
    /// settled whatever they are, as the decision read reports it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub determined: Option<bool>,
    /// With unknowns: the possible outcomes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub outcomes: Option<Vec<super::unknowns::OutcomeView>>,
    /// With unknowns: the relevant ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub relevant: Option<Vec<String>>,
    /// With unknowns: what to check next, best first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub next: Option<Vec<super::unknowns::NextView>>,
}

/// What a change from `current` to `next` (the session at `version`) would lead to: the decision,
/// its explanation and the change explanation, as what-if answers it (computed on a worker).
pub fn what_if_view(current: &Session, next: &Session, version: i64) -> WhatIfView {
    let evaluation = next.evaluate();
    let f = next.framework();
    let explanation = crate::explain::explain_decision(
        f,
        next.state(),
        &evaluation,
        f.options(),
        &crate::explain::ExplainOptions::default(),
    );
    let u = next.unknown_indices();
    let unknown = (!u.is_empty()).then(|| (&u[..], next.unknown().p_active.as_deref()));
    // The rule chain checked these unknowns and bounded their number, so the analysis does not
    // refuse them; an answer without the unknowns' part is what a refusal would leave.
    let extras = super::unknowns::extras(f, next.state(), &evaluation, unknown, true, false)
        .unwrap_or_default();
    let mut explanation = super::wire::Explanation::from(&explanation);
    explanation.summary = crate::explain::text::hypothetical_summary(&explanation.summary);
    explanation.summary_short =
        crate::explain::text::hypothetical_short(&explanation.summary_short);
    WhatIfView {
        version,
        decision: super::wire::Decision::from(&evaluation.decision),
        explanation,
        change: explain_what_if(current, next),
        determined: extras.determined,
        outcomes: extras.outcomes,
        relevant: extras.relevant,
        next: extras.next,
    }
}
