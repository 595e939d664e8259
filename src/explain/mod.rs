//! Explanations of strengths and decisions (paper Sec. 5.4; SPEC §6): Relation Attribution
//! Explanations (exact or sampled Shapley values of relations), a summary in plain words, and
//! counterfactuals (the smallest single changes that flip a decision).

pub mod arguments;
pub mod change;
pub mod cost;
pub mod counterfactual;
pub mod rae;
pub mod robustness;
#[cfg(test)]
pub(crate) mod stops;
pub mod text;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::mup::{ArgumentInfo, Evaluation, MupFramework, State};
use crate::qbaf::interrupt::interrupted;
use crate::qbaf::{Qbaf, Relation, RelationKind, SemanticsKind};

pub use arguments::{ArgumentAttribution, ArgumentAttributions, attribute_arguments};
pub use counterfactual::{Counterfactual, counterfactuals};
pub use rae::{TopicAttribution, attribute, reaching};

/// How the contributions were computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Every topic's Shapley values were computed exactly.
    Exact,
    /// At least one topic had more than `exact_limit` reaching relations and was sampled.
    Sampled,
}

/// One relation's contribution to each topic (API.md "Explanation").
#[derive(Clone, Debug, PartialEq)]
pub struct RelationAttribution {
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
    /// Topic id → Shapley value; exactly 0.0 when the relation has no path to the topic.
    pub contributions: BTreeMap<String, f64>,
    /// Topic id → standard error of the sampled estimate (0 for exact topics); only when sampled.
    pub std_error: Option<BTreeMap<String, f64>>,
}

/// Relation Attribution Explanations of a set of topics, with a summary and, on request,
/// counterfactuals (API.md "Explanation").
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    pub method: Method,
    /// Permutations drawn per sampled topic (the largest count when several were sampled); 0 when
    /// exact.
    pub samples: u64,
    /// The seed of the sampler, when sampled: the same request gives the same estimates.
    pub seed: Option<u64>,
    /// Every relation among active arguments, in framework order.
    pub relations: Vec<RelationAttribution>,
    /// Two or three sentences for the people involved.
    pub summary: String,
    /// At most [`text::SHORT_WORDS`] words, for the robot to say aloud.
    pub summary_short: String,
    /// Decisions: what spoke for the choice and what despite it, naming who raised each argument
    /// (from the argument attributions).
    pub for_and_despite: Option<String>,
    /// Decisions: removal contributions and Shapley values of the active arguments.
    pub arguments: Option<ArgumentAttributions>,
    /// Only when requested.
    pub counterfactuals: Option<Vec<Counterfactual>>,
}

/// The seed used when a request does not choose one.
pub const DEFAULT_SEED: u64 = 42;

/// What to compute and how precisely.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplainOptions {
    /// Also compute counterfactuals (decisions only).
    pub counterfactuals: bool,
    /// Topics with at most this many reaching relations are computed exactly (SPEC §6: 24).
    pub exact_limit: usize,
    /// The sampler draws until every standard error is at most this (or [`rae::MAX_SAMPLES`]).
    pub target_std_error: f64,
    /// A fixed number of permutations per sampled topic instead of the adaptive count (rounded up
    /// to an even number, at least 4: they are drawn as antithetic pairs).
    pub samples: Option<u64>,
    pub seed: u64,
}

impl Default for ExplainOptions {
    fn default() -> Self {
        Self {
            counterfactuals: false,
            exact_limit: 24,
            target_std_error: 0.005,
            samples: None,
            seed: DEFAULT_SEED,
        }
    }
}

/// Contributions of `relations` to each topic.
struct Attributions {
    topics: Vec<usize>,
    relations: Vec<Relation>,
    per_topic: Vec<TopicAttribution>,
}

impl Attributions {
    fn compute(
        base: &[f64],
        relations: Vec<Relation>,
        topics: &[usize],
        semantics: SemanticsKind,
        opts: &ExplainOptions,
    ) -> Self {
        let mut unique: Vec<usize> = Vec::with_capacity(topics.len());
        for &t in topics {
            if !unique.contains(&t) {
                unique.push(t);
            }
        }
        let budget = rae::Budget {
            exact_limit: opts.exact_limit,
            target_std_error: opts.target_std_error,
            samples: opts.samples,
            seed: opts.seed,
        };
        let per_topic = unique
            .iter()
            .map(|&t| {
                if interrupted() {
                    // Cut short: the caller drops the result (qbaf::interrupt).
                    return rae::TopicAttribution {
                        contributions: vec![0.0; relations.len()],
                        std_error: None,
                        samples: 0,
                        players: 0,
                    };
                }
                attribute(base, &relations, t, semantics, &budget)
            })
            .collect();
        Self {
            topics: unique,
            relations,
            per_topic,
        }
    }

    fn sampled(&self) -> bool {
        self.per_topic.iter().any(|t| t.std_error.is_some())
    }

    /// Contribution of relation `r` to the topic with argument index `topic`, if it is a topic.
    fn contribution(&self, r: usize, topic: usize) -> Option<f64> {
        let k = self.topics.iter().position(|&t| t == topic)?;
        Some(self.per_topic[k].contributions[r])
    }

    fn into_explanation(
        self,
        qbaf: &Qbaf,
        opts: &ExplainOptions,
        words: Words,
        counterfactuals: Option<Vec<Counterfactual>>,
    ) -> Explanation {
        let sampled = self.sampled();
        let id = |a: usize| qbaf.id(a).to_string();
        // Without topics there is nothing to attribute (counterfactuals alone were asked for).
        let listed = if self.topics.is_empty() {
            &[][..]
        } else {
            &self.relations[..]
        };
        let relations = listed
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let by_topic = |f: &dyn Fn(&TopicAttribution) -> f64| -> BTreeMap<String, f64> {
                    self.topics
                        .iter()
                        .zip(&self.per_topic)
                        .map(|(&t, a)| (id(t), f(a)))
                        .collect()
                };
                RelationAttribution {
                    kind: r.kind,
                    from: id(r.from),
                    to: id(r.to),
                    contributions: by_topic(&|a| a.contributions[i]),
                    std_error: sampled
                        .then(|| by_topic(&|a| a.std_error.as_ref().map_or(0.0, |s| s[i]))),
                }
            })
            .collect();
        Explanation {
            method: if sampled {
                Method::Sampled
            } else {
                Method::Exact
            },
            samples: self.per_topic.iter().map(|t| t.samples).max().unwrap_or(0),
            seed: sampled.then_some(opts.seed),
            relations,
            summary: words.summary,
            summary_short: words.short,
            for_and_despite: words.for_and_despite,
            arguments: words.arguments,
            counterfactuals,
        }
    }
}

/// The parts of an explanation besides the relation attributions.
struct Words {
    summary: String,
    short: String,
    for_and_despite: Option<String>,
    arguments: Option<ArgumentAttributions>,
}

/// A person-readable name: the label when known, else the id.
fn name(qbaf: &Qbaf, info: &[ArgumentInfo], a: usize) -> String {
    info.get(a)
        .and_then(|i| i.label.clone())
        .unwrap_or_else(|| qbaf.id(a).to_string())
}

/// Explains a MUP-QBAF decision for `topics` (argument indices; normally `framework.options()`).
/// The players are the relations among the active arguments of `evaluation`; counterfactuals
/// (SPEC §6) are added when `opts.counterfactuals` is set.
pub fn explain_decision(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    topics: &[usize],
    opts: &ExplainOptions,
) -> Explanation {
    let qbaf = framework.qbaf();
    let active = &evaluation.active;
    let relations: Vec<Relation> = qbaf
        .relations()
        .iter()
        .filter(|r| active[r.from] && active[r.to])
        .copied()
        .collect();
    let att = Attributions::compute(&state.base, relations, topics, state.semantics, opts);
    if interrupted() {
        return cut_short();
    }
    let info: Vec<ArgumentInfo> = (0..qbaf.len()).map(|a| framework.info(a).clone()).collect();
    let names = |a: usize| name(qbaf, &info, a);
    let summary = text::decision_summary(
        &names,
        framework.options(),
        &evaluation.strengths,
        &evaluation.selection,
        &ranked(&att, decision_effect(framework.options(), evaluation, &att)),
    );
    let cf = opts
        .counterfactuals
        .then(|| counterfactuals(framework, state, evaluation));
    if interrupted() {
        return cut_short();
    }
    let arguments = attribute_arguments(framework, state, evaluation, opts);
    if interrupted() {
        return cut_short();
    }
    let reasons = argument_reasons(framework, evaluation, &arguments, &names);
    let sel = &evaluation.selection;
    let chosen = sel
        .selected
        .filter(|_| sel.tied.is_empty())
        .map(|k| names(framework.options()[k]));
    let tied: Vec<String> = sel
        .tied
        .iter()
        .map(|&k| format!("\"{}\"", names(framework.options()[k])))
        .collect();
    let words = Words {
        summary,
        short: text::short(chosen.as_deref(), &tied, &reasons),
        for_and_despite: Some(text::for_and_despite(chosen.as_deref(), &reasons)),
        arguments: Some(arguments),
    };
    att.into_explanation(qbaf, opts, words, cf)
}

/// What an interrupted explanation returns: nothing, cheaply (the caller drops it, see
/// `qbaf::interrupt`), instead of words and tables over a large framework.
fn cut_short() -> Explanation {
    Explanation {
        method: Method::Exact,
        samples: 0,
        seed: None,
        relations: Vec::new(),
        summary: String::new(),
        summary_short: String::new(),
        for_and_despite: None,
        arguments: None,
        counterfactuals: None,
    }
}

/// `(owner, label, effect)` of each attributed argument, largest effect first: the effect is its
/// Shapley value for the chosen option minus that for the strongest other option (or for the
/// chosen option alone when there is no other), so positive means it spoke for the choice.
fn argument_reasons(
    framework: &MupFramework,
    evaluation: &Evaluation,
    arguments: &ArgumentAttributions,
    names: &dyn Fn(usize) -> String,
) -> Vec<(Option<String>, String, f64)> {
    let sel = &evaluation.selection;
    let options = framework.options();
    let Some(chosen) = sel.selected.filter(|_| sel.tied.is_empty()) else {
        return Vec::new();
    };
    let runner_up = (0..options.len())
        .filter(|&k| k != chosen)
        .max_by(|&a, &b| {
            evaluation.strengths[options[a]].total_cmp(&evaluation.strengths[options[b]])
        });
    let mut out: Vec<(Option<String>, String, f64)> = arguments
        .items
        .iter()
        .map(|it| {
            let e = it.shapley[chosen] - runner_up.map_or(0.0, |r| it.shapley[r]);
            (
                framework.info(it.argument).owner.clone(),
                names(it.argument),
                e,
            )
        })
        .collect();
    out.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()));
    out
}

/// Explains the strengths of `topics` in a general QBAF (all arguments present, possibly cyclic:
/// then every coalition is solved iteratively, which is slow but correct).
pub fn explain_qbaf(
    qbaf: &Qbaf,
    info: &[ArgumentInfo],
    semantics: SemanticsKind,
    topics: &[usize],
    opts: &ExplainOptions,
) -> Explanation {
    let att = Attributions::compute(
        qbaf.base_scores(),
        qbaf.relations().to_vec(),
        topics,
        semantics,
        opts,
    );
    if interrupted() {
        return cut_short();
    }
    let strengths = qbaf.solve(semantics).strengths;
    let names = |a: usize| name(qbaf, info, a);
    let first = att.topics.first().copied();
    let effect = Effect::Topic(first.unwrap_or(0));
    let summary = text::qbaf_summary(
        &names,
        &att.topics,
        &strengths,
        qbaf.base_scores(),
        &ranked(&att, effect),
    );
    let words = Words {
        short: text::cut(&summary),
        summary,
        for_and_despite: None,
        arguments: None,
    };
    att.into_explanation(qbaf, opts, words, None)
}

/// What a relation's effect in the summary is measured on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Effect {
    /// Its contribution to this topic.
    Topic(usize),
    /// Its contribution to the chosen option minus that to the runner-up: how much it moved the
    /// decision towards the choice.
    Margin { chosen: usize, runner_up: usize },
}

/// The summary's measure for a decision: the margin between the chosen option and the strongest
/// other one when both are topics, else the contribution to the chosen (or first tied) option.
fn decision_effect(options: &[usize], evaluation: &Evaluation, att: &Attributions) -> Effect {
    let sel = &evaluation.selection;
    let is_topic = |a: usize| att.topics.contains(&a);
    let chosen = sel
        .selected
        .filter(|_| sel.tied.is_empty())
        .map(|k| options[k]);
    if let Some(c) = chosen {
        let runner_up = options
            .iter()
            .copied()
            .filter(|&o| o != c)
            .max_by(|&a, &b| evaluation.strengths[a].total_cmp(&evaluation.strengths[b]));
        if let Some(r) = runner_up.filter(|&r| is_topic(c) && is_topic(r)) {
            return Effect::Margin {
                chosen: c,
                runner_up: r,
            };
        }
    }
    let reference = chosen
        .or(sel.tied.first().map(|&k| options[k]))
        .filter(|&a| is_topic(a))
        .or(att.topics.first().copied())
        .unwrap_or(options[0]);
    Effect::Topic(reference)
}

/// Relations ordered by the size of their effect (largest first), with the effect.
fn ranked(att: &Attributions, effect: Effect) -> Vec<(Relation, f64, Effect)> {
    let mut out: Vec<(Relation, f64, Effect)> = att
        .relations
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let e = match effect {
                Effect::Topic(t) => att.contribution(i, t)?,
                Effect::Margin { chosen, runner_up } => {
                    att.contribution(i, chosen)? - att.contribution(i, runner_up)?
                }
            };
            Some((*r, e, effect))
        })
        .collect();
    out.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    out
}
