//! Framework test suites (issue 24): cases resolved by the edge into sessions, each decided and
//! explained as a session's decision read is (`decision_result`), compared with what the case
//! expects, and the suite's coverage of the framework's arguments and relations.
//!
//! The suite format and its parsing are `api::suite`; the `mupqbaf test` command calls [`run`],
//! and the server (`POST /v1/frameworks/{id}/tests`, and every new revision that carries tests)
//! calls [`Service::run_suite`], which admits the same run by its estimate.

use std::collections::BTreeSet;
use std::sync::Arc;

use serde::Serialize;

use super::cache::Explain;
use super::compute::{EXPLAIN_REMEDY, Estimate, explain_estimate};
use super::error::AppError;
use super::rejection::{RejectKind, Rejection};
use super::session::{Session, SessionDecision, Template};
use super::sessions::{Service, decision_result};
use crate::explain::Explanation;
use crate::explain::cost::Cost as Units;
use crate::mup::DecisionStatus;

/// Attributions at most this far from zero count as zero: exact Shapley values of a relation
/// without effect come out as exact zeros or as the rounding of a few sums of strengths (1e-16
/// scale), never near this.
const ZERO: f64 = 1e-12;

/// A relation by its ends, as a case names it.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct RelationRef {
    pub from: String,
    pub to: String,
}

impl std::fmt::Display for RelationRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} -> {}", self.from, self.to)
    }
}

/// What a case expects; an absent field is not checked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expected {
    pub status: Option<DecisionStatus>,
    /// The selected option (`Some(None)`: none, as a reported tie has).
    pub selected: Option<Option<String>>,
    /// The tied options, in any order.
    pub tied: Option<Vec<String>>,
    /// The relation with the largest effect on the decision (see [`most_influential_relation`]).
    pub most_influential_relation: Option<RelationRef>,
    /// The argument with the largest effect on the decision (see [`most_influential_argument`]).
    pub most_influential_argument: Option<String>,
    /// Text the decision's summary must contain (case-sensitive).
    pub summary_contains: Option<String>,
}

/// One case, resolved: the session state `POST /v1/sessions` would create from it.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub session: Session,
    pub expected: Expected,
}

/// What a case's decision was.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observed {
    pub status: DecisionStatus,
    pub selected: Option<String>,
    pub tied: Vec<String>,
    pub most_influential_relation: Option<RelationRef>,
    pub most_influential_argument: Option<String>,
    pub summary: String,
    /// Every relation (argument) whose effect equals the largest one within [`TIE`]: an
    /// expectation naming any of them holds (symmetric relations, such as one argument attacking
    /// one option and supporting the other, have equal effects up to rounding).
    #[serde(skip)]
    pub strongest_relations: Vec<RelationRef>,
    #[serde(skip)]
    pub strongest_arguments: Vec<String>,
}

/// Effects closer than this to the largest count as equally large.
const TIE: f64 = 1e-9;

/// One case's outcome: passed when `failures` is empty.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseReport {
    pub name: String,
    pub passed: bool,
    /// One sentence per expectation not met, naming the field, what was expected and what came.
    pub failures: Vec<String>,
    pub observed: Observed,
}

/// Which of the framework's non-option arguments and relations the suite exercised: reached an
/// option with a non-zero attribution (a relation's Shapley value, an argument's Shapley value
/// over arguments) in at least one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coverage {
    pub arguments: usize,
    pub arguments_exercised: usize,
    pub relations: usize,
    pub relations_exercised: usize,
    /// Exercised arguments and relations over all of them, in percent (100 when there are none).
    pub percent: f64,
    /// Never exercised, in framework order.
    pub unexercised_arguments: Vec<String>,
    pub unexercised_relations: Vec<RelationRef>,
}

/// A suite's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuiteReport {
    pub framework: String,
    pub passed: usize,
    pub failed: usize,
    pub cases: Vec<CaseReport>,
    pub coverage: Coverage,
}

impl SuiteReport {
    pub fn all_passed(&self) -> bool {
        self.failed == 0
    }

    /// The refusal of a framework revision whose own cases (its body's `tests`) do not all
    /// pass: names the first failing case, `tests[i]`, and every expectation it missed.
    pub fn refusal(&self) -> Option<Rejection> {
        let (i, case) = self.cases.iter().enumerate().find(|(_, c)| !c.passed)?;
        let more = match self.failed {
            1 => String::new(),
            n => format!(" ({} more cases fail)", n - 1),
        };
        Some(
            Rejection::new(
                RejectKind::TestFailed,
                format!(
                    "test case {:?} of the framework fails: {}{more}; a revision is stored \
                     only when all of its test cases pass",
                    case.name,
                    case.failures.join("; ")
                ),
            )
            .with_field(format!("tests[{i}]")),
        )
    }
}

/// Decides and explains every case on `template`, compares each with what it expects, and
/// measures the suite's coverage of `template`'s arguments and relations.
pub fn run(template: &Template, cases: &[Case]) -> SuiteReport {
    let f = &template.framework;
    let q = f.qbaf();
    let arguments: Vec<usize> = (0..q.len()).filter(|&a| !f.is_option(a)).collect();
    let mut exercised_arguments: BTreeSet<String> = BTreeSet::new();
    let mut exercised_relations: BTreeSet<RelationRef> = BTreeSet::new();
    let reports: Vec<CaseReport> = cases
        .iter()
        // A stopped request's answer is discarded: the cases after the stop are not run.
        .take_while(|_| !crate::qbaf::interrupt::interrupted())
        .map(|case| {
            let (report, explanation) = run_case(case);
            if let Some(e) = &explanation {
                exercised(e, &mut exercised_arguments, &mut exercised_relations);
            }
            report
        })
        .collect();
    let unexercised_arguments: Vec<String> = arguments
        .iter()
        .map(|&a| q.id(a).to_string())
        .filter(|id| !exercised_arguments.contains(id))
        .collect();
    let all_relations: Vec<RelationRef> = q
        .relations()
        .iter()
        .map(|r| RelationRef {
            from: q.id(r.from).to_string(),
            to: q.id(r.to).to_string(),
        })
        .collect();
    let unexercised_relations: Vec<RelationRef> = all_relations
        .iter()
        .filter(|r| !exercised_relations.contains(r))
        .cloned()
        .collect();
    let total = arguments.len() + all_relations.len();
    let done = total - unexercised_arguments.len() - unexercised_relations.len();
    let coverage = Coverage {
        arguments: arguments.len(),
        arguments_exercised: arguments.len() - unexercised_arguments.len(),
        relations: all_relations.len(),
        relations_exercised: all_relations.len() - unexercised_relations.len(),
        percent: if total == 0 {
            100.0
        } else {
            100.0 * done as f64 / total as f64
        },
        unexercised_arguments,
        unexercised_relations,
    };
    let failed = reports.iter().filter(|r| !r.passed).count();
    SuiteReport {
        framework: template.id().to_string(),
        passed: reports.len() - failed,
        failed,
        cases: reports,
        coverage,
    }
}

/// What running `cases` costs: one decision read with relation attributions per case.
pub fn suite_estimate(cases: &[Case]) -> Estimate {
    let units = cases.iter().fold(Units(0), |total, case| {
        total.plus(explain_estimate(&case.session, Explain::Relations).units)
    });
    Estimate::new(units, "tests", EXPLAIN_REMEDY)
}

impl Service {
    /// [`run`] as admitted work: light when small, through the heavy queue when the deadline
    /// allows it, refused at once beyond.
    pub async fn run_suite(
        &self,
        template: Arc<Template>,
        cases: Vec<Case>,
    ) -> Result<SuiteReport, AppError> {
        self.compute_estimated(
            move || {
                let estimate = suite_estimate(&cases);
                Ok(((template, cases), estimate))
            },
            |(template, cases)| Ok(run(&template, &cases)),
        )
        .await
    }
}

/// One case through the session decision read with relation attributions.
fn run_case(case: &Case) -> (CaseReport, Option<Explanation>) {
    let session = &case.session;
    let decision = SessionDecision {
        // A suite's decisions are not recorded, so they carry no id.
        decision_id: String::new(),
        decision: session.evaluate().decision,
    };
    let result = decision_result(session, 1, &decision, Explain::Relations);
    let d = &result.decision.decision;
    // `Explain::Relations` always explains; were it ever absent, the influence and summary
    // checks of this case would fail by name and it would exercise nothing.
    let explanation = result.explanation;
    let observed = Observed {
        status: d.status,
        selected: d.selected.clone(),
        tied: d.tied.clone(),
        most_influential_relation: explanation
            .as_ref()
            .and_then(|e| most_influential_relation(d, e)),
        most_influential_argument: explanation
            .as_ref()
            .and_then(|e| most_influential_argument(d, e)),
        strongest_relations: explanation
            .as_ref()
            .map(|e| strongest_relations(d, e))
            .unwrap_or_default(),
        strongest_arguments: explanation
            .as_ref()
            .map(|e| strongest_arguments(d, e))
            .unwrap_or_default(),
        summary: explanation
            .as_ref()
            .map_or_else(String::new, |e| e.summary.clone()),
    };
    let failures = compare(&case.expected, &observed);
    let report = CaseReport {
        name: case.name.clone(),
        passed: failures.is_empty(),
        failures,
        observed,
    };
    (report, explanation)
}

/// The sentences of the expectations `observed` does not meet.
fn compare(expected: &Expected, observed: &Observed) -> Vec<String> {
    let mut failures = Vec::new();
    let name = |o: &Option<String>| o.clone().unwrap_or_else(|| "none".into());
    if let Some(status) = expected.status
        && status != observed.status
    {
        failures.push(format!(
            "status: expected {}, got {}",
            status_word(status),
            status_word(observed.status)
        ));
    }
    if let Some(selected) = &expected.selected
        && *selected != observed.selected
    {
        failures.push(format!(
            "selected: expected {}, got {}",
            name(selected),
            name(&observed.selected)
        ));
    }
    if let Some(tied) = &expected.tied {
        let want: BTreeSet<&String> = tied.iter().collect();
        let got: BTreeSet<&String> = observed.tied.iter().collect();
        if want != got {
            failures.push(format!(
                "tied: expected [{}], got [{}]",
                list(tied),
                list(&observed.tied)
            ));
        }
    }
    if let Some(r) = &expected.most_influential_relation
        && !observed.strongest_relations.contains(r)
    {
        failures.push(format!(
            "most_influential.relation: expected {r}, got {}",
            observed
                .most_influential_relation
                .as_ref()
                .map_or_else(|| "none".to_string(), ToString::to_string)
        ));
    }
    if let Some(a) = &expected.most_influential_argument
        && !observed.strongest_arguments.contains(a)
    {
        failures.push(format!(
            "most_influential.argument: expected {a}, got {}",
            name(&observed.most_influential_argument)
        ));
    }
    if let Some(phrase) = &expected.summary_contains
        && !observed.summary.contains(phrase.as_str())
    {
        failures.push(format!(
            "summary_contains: {phrase:?} is not in the summary {:?}",
            observed.summary
        ));
    }
    failures
}

fn status_word(s: DecisionStatus) -> &'static str {
    match s {
        DecisionStatus::Resolved => "resolved",
        DecisionStatus::Tie => "tie",
    }
}

fn list(items: &[String]) -> String {
    items.join(", ")
}

/// The options an effect on the decision is measured on: the chosen option and the strongest
/// other one (the margin, as the summary measures it), or the first tied option alone.
fn measured(d: &crate::mup::Decision) -> Option<(String, Option<String>)> {
    if d.tied.is_empty()
        && let Some(chosen) = &d.selected
    {
        let runner_up = d
            .strengths
            .iter()
            .filter(|(o, _)| *o != chosen)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(o, _)| o.clone());
        return Some((chosen.clone(), runner_up));
    }
    d.tied.first().map(|t| (t.clone(), None))
}

/// The effect of one attribution vector (by option id) on the measured options.
fn effect(on: &(String, Option<String>), of: impl Fn(&str) -> Option<f64>) -> Option<f64> {
    let chosen = of(&on.0)?;
    match &on.1 {
        Some(r) => Some(chosen - of(r).unwrap_or(0.0)),
        None => Some(chosen),
    }
}

/// The relation with the largest absolute effect on the decision: its Shapley value on the chosen
/// option minus that on the strongest other option (on the first tied option in a tie); `None`
/// when no relation has an effect.
pub fn most_influential_relation(
    d: &crate::mup::Decision,
    explanation: &Explanation,
) -> Option<RelationRef> {
    strongest_relations(d, explanation).into_iter().next()
}

/// The items whose effect is within [`TIE`] of the largest (none when nothing has an effect).
fn strongest<T>(items: Vec<(T, f64)>) -> Vec<T> {
    let top = items.iter().map(|(_, e)| e.abs()).fold(0.0, f64::max);
    if top <= ZERO {
        return Vec::new();
    }
    items
        .into_iter()
        .filter(|(_, e)| e.abs() >= top - TIE)
        .map(|(t, _)| t)
        .collect()
}

/// Every relation whose effect is the largest, within [`TIE`], in the explanation's order.
fn strongest_relations(d: &crate::mup::Decision, explanation: &Explanation) -> Vec<RelationRef> {
    let Some(on) = measured(d) else {
        return Vec::new();
    };
    strongest(
        explanation
            .relations
            .iter()
            .filter_map(|r| {
                let e = effect(&on, |o| r.contributions.get(o).copied())?;
                let at = RelationRef {
                    from: r.from.clone(),
                    to: r.to.clone(),
                };
                Some((at, e))
            })
            .collect(),
    )
}

/// Every argument whose effect is the largest, within [`TIE`], in the explanation's order.
fn strongest_arguments(d: &crate::mup::Decision, explanation: &Explanation) -> Vec<String> {
    let (Some(on), Some(arguments)) = (measured(d), explanation.arguments.as_ref()) else {
        return Vec::new();
    };
    let at = |o: &str| arguments.options.iter().position(|x| x == o);
    strongest(
        arguments
            .items
            .iter()
            .filter_map(|a| {
                let e = effect(&on, |o| at(o).and_then(|k| a.shapley.get(k).copied()))?;
                Some((a.id.clone(), e))
            })
            .collect(),
    )
}

/// The argument with the largest absolute effect on the decision, measured as for relations on
/// its Shapley value over arguments; `None` when no argument has an effect.
pub fn most_influential_argument(
    d: &crate::mup::Decision,
    explanation: &Explanation,
) -> Option<String> {
    strongest_arguments(d, explanation).into_iter().next()
}

/// Adds what `explanation` shows reaching an option: relations with a non-zero contribution to
/// some option, arguments with a non-zero Shapley value for some option.
fn exercised(
    explanation: &Explanation,
    arguments: &mut BTreeSet<String>,
    relations: &mut BTreeSet<RelationRef>,
) {
    for r in &explanation.relations {
        if r.contributions.values().any(|c| c.abs() > ZERO) {
            relations.insert(RelationRef {
                from: r.from.clone(),
                to: r.to.clone(),
            });
        }
    }
    if let Some(a) = &explanation.arguments {
        for item in &a.items {
            if item.shapley.iter().any(|s| s.abs() > ZERO) {
                arguments.insert(item.id.clone());
            }
        }
    }
}
