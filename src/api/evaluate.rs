//! Stateless evaluation (`POST /v1/evaluate`, `mupqbaf evaluate`): a QBAF, optionally with options and
//! preferences, in; strengths and a MUPCR decision out.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::app::compute::{EXPLAIN_REMEDY, Estimate};
use crate::explain::cost::{self as units, ExplainSize};
use crate::explain::{ExplainOptions, explain_decision, explain_qbaf, rae};
use crate::mup::{ArgumentInfo, MupFramework, Profile, State, TiePolicy};
use crate::qbaf::{ArgumentId, Qbaf, RelationKind, SemanticsKind, SolverOptions, Topology};

use super::dto::{ArgumentDto, ArgumentFields, Preferences, RelationDto, parse_preferences};
pub use super::unknowns::{
    MarginView, NextView, OutcomeView, UnknownsView, order_scores, unknown_problem, unknowns_view,
};
use super::unknowns::{check_unknowns, extras, needs_unknown, order_base_scores, unknown_indices};
use super::wire::{Decision, Explanation};
use crate::app::rejection::{RejectKind, Rejection};

/// Body of `POST /v1/evaluate`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"arguments": [{"id": "r", "label": "Repeat the test"}, {"id": "not_r", "label": "Do not repeat the test"}, {"id": "CG4", "owner": "caregiver", "label": "The robot sometimes fails to measure tests accurately"}, {"id": "CG5", "owner": "caregiver", "label": "Allow retaking tests after failures"}, {"id": "CR3", "owner": "care_recipient", "label": "No time to repeat the tests"}, {"id": "T3", "owner": "task", "label": "Lost balance in the SPPB standing-balance test"}, {"id": "T1", "owner": "task", "label": "Risk of falling detected"}], "relations": [{"type": "support", "from": "CG4", "to": "r"}, {"type": "attack", "from": "CG4", "to": "not_r"}, {"type": "support", "from": "CG5", "to": "r"}, {"type": "attack", "from": "CG5", "to": "not_r"}, {"type": "attack", "from": "CR3", "to": "r"}, {"type": "support", "from": "CR3", "to": "not_r"}, {"type": "support", "from": "T3", "to": "T1"}, {"type": "attack", "from": "T1", "to": "r"}, {"type": "support", "from": "T1", "to": "not_r"}], "options": ["r", "not_r"], "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}, "explain": true}))]
pub struct EvaluateRequest {
    /// At most `--max-evaluate-arguments` (default 10000).
    pub arguments: Vec<ArgumentDto>,
    /// At most `--max-evaluate-relations` (default 50000).
    #[serde(default)]
    pub relations: Vec<RelationDto>,
    /// Gradual semantics (default `quadratic_energy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantics: Option<SemanticsKind>,
    /// Ids of option arguments: when given, the QBAF must be a MUP-QBAF and a decision is made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub options: Option<Vec<String>>,
    /// user → option → sign; needs `options`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preferences: Option<Preferences>,
    /// Tie policy for the decision (default `report`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tie_policy: Option<TiePolicy>,
    /// Include Relation Attribution Explanations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explain: Option<bool>,
    /// Arguments to explain (default: the options); at most `--max-topics` (default 64).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topics: Option<Vec<String>>,
    /// Smallest single changes that flip the decision; needs `options`. The explanation object
    /// carries them even when `explain` is false (its `relations` are then empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterfactuals: Option<bool>,
    /// Sampled explanations: a fixed number of permutations per topic instead of drawing until every
    /// standard error is at most `target_std_error`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 2, maximum = 200000)]
    pub samples: Option<u64>,
    /// Sampled explanations: the seed (default 42); the same request gives the same estimates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Sampled explanations: the largest acceptable standard error (default 0.005).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.005)]
    pub target_std_error: Option<f64>,
    /// Settings of the iterative solver for cyclic graphs (acyclic graphs are solved exactly in one
    /// pass and ignore them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverSettings>,

    /// Arguments whose activation the robot does not know (issue 25; needs `options`): every
    /// completion (each unknown active or not; derived arguments follow their supporters) is
    /// evaluated, and the answer says whether the decision is `determined`, the `outcomes` and the
    /// `relevant` unknowns. The `decision` is the one with every unknown inactive. At most
    /// 20 unknowns with a path to an option (2^20 completions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = json!(["T2", "T3", "T4", "T5"]))]
    pub unknown: Option<Vec<String>>,
    /// Prior probability that each unknown is active, in `unknown` order (default: none; the
    /// outcomes then carry no probability and `next` weighs both answers equally).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_active: Option<Vec<f64>>,
    /// Rank the relevant unknowns by how much observing each settles the decision (needs `unknown`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub next: Option<bool>,
    /// Add the decision's `margin` (needs `options`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<bool>,
    /// Preference orders instead of base scores: user → order over the user's own arguments
    /// (`"CG1 > CG4 = CG5 >> CG3"`: `>` stronger, `=` as strong, `>>` much stronger), turned into
    /// base scores by `extraction`. An ordered argument must not also give a `base_score`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = json!({"caregiver": "CG4 > CG5"}))]
    pub orders: Option<BTreeMap<String, String>>,
    /// The base score extraction function for `orders` (default `from_rank_edged`, over [0, 1]):
    /// `from_rank`, `from_rank_edged[:t_min:t_max]`, `from_rank_edged_a_b:a:b`, `linear`,
    /// `inverse`, `inverse_quadratic`, `inverse_cubic`, `tanh`, `sigmoid`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extraction: Option<String>,
}

/// RK4 settings for cyclic graphs: dσ/dt = f(σ) − σ is integrated from σ(0) = τ.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverSettings {
    /// Step size h (default 0.1), 0 < h ≤ 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.1)]
    pub step: Option<f64>,
    /// Stop once the largest |dσ/dt| is below this (default 1e-10). Values below 1e-15, which
    /// double precision cannot resolve on strengths in [0, 1], are raised to 1e-15.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1e-10)]
    pub epsilon: Option<f64>,
    /// Give up after this many steps (default 100000, at most 1000000) and report `converged: false`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 1000000)]
    pub max_steps: Option<u32>,
}

/// The largest step cap a request may ask for (each step costs four passes over the graph).
pub const MAX_SOLVER_STEPS: u32 = 1_000_000;

/// The smallest tolerance the solver works to: a step of 1e-15 on a strength in [0, 1] is a few
/// units in the last place, so smaller tolerances only burn steps.
pub const MIN_SOLVER_EPSILON: f64 = 1e-15;

impl SolverSettings {
    /// Validates the settings over the defaults.
    fn options(&self) -> Result<SolverOptions, Rejection> {
        let mut o = SolverOptions::default();
        if let Some(h) = self.step {
            if !(h.is_finite() && h > 0.0 && h <= 1.0) {
                return Err(Rejection::invalid(
                    "solver.step",
                    "step must be a number in (0, 1]",
                ));
            }
            o.step = h;
        }
        if let Some(e) = self.epsilon {
            if !(e.is_finite() && e > 0.0) {
                return Err(Rejection::invalid(
                    "solver.epsilon",
                    "epsilon must be a positive number",
                ));
            }
            o.epsilon = e.max(MIN_SOLVER_EPSILON);
        }
        if let Some(m) = self.max_steps {
            if !(1..=MAX_SOLVER_STEPS).contains(&m) {
                return Err(Rejection::invalid(
                    "solver.max_steps",
                    format!("max_steps must be between 1 and {MAX_SOLVER_STEPS}"),
                ));
            }
            o.max_steps = m;
        }
        Ok(o)
    }
}

impl EvaluateRequest {
    /// What answering costs, known before the work starts: the request validated (linear) and
    /// its estimate ([`Parsed::estimate`]). Every path that evaluates a request body (JSON or
    /// picture answers, change explanations) admits it through this.
    pub fn estimated(&self) -> Result<(Parsed, Estimate), Rejection> {
        let parsed = self.parse()?;
        let estimate = parsed.estimate();
        Ok((parsed, estimate))
    }
}

impl Parsed {
    /// The estimate of evaluating this request with everything it asks for (`explain::cost`):
    /// the evaluation (a pass, or a cyclic solve to `max_steps`), the explanation of its topics
    /// with the sampling settings asked for, counterfactuals, unknowns and the margin. It names
    /// the costliest part's field, so a refusal says what to ask for less of.
    pub fn estimate(&self) -> Estimate {
        let q = &self.qbaf;
        let (n, m) = (q.len(), q.relations().len());
        let topics = self.topics.as_deref().unwrap_or(&[]);
        let mut parts: Vec<Estimate> = Vec::new();
        match &self.mup {
            Some((framework, state)) => {
                parts.push(Estimate::new(units::pass(n, m), "arguments", SMALLER));
                let evaluation = framework.evaluate(state);
                if self.topics.is_some() || self.counterfactuals {
                    let size = ExplainSize::of_decision(
                        framework,
                        &evaluation,
                        topics,
                        self.counterfactuals,
                    );
                    parts.push(Estimate::new(
                        units::explain(&size, &self.explain),
                        if self.topics.is_some() {
                            "explain"
                        } else {
                            "counterfactuals"
                        },
                        EXPLAIN_REMEDY,
                    ));
                }
                if let Some((u, _)) = &self.unknown {
                    parts.push(Estimate::new(
                        units::unknowns(n, m, u.len(), self.next),
                        "unknown",
                        "name fewer unknowns, or ask without next",
                    ));
                }
                if self.robustness {
                    let candidates = evaluation.active.iter().filter(|&&a| a).count();
                    parts.push(Estimate::new(
                        units::margin(n, m, candidates),
                        "robustness",
                        "ask without robustness",
                    ));
                }
            }
            None => {
                let acyclic = Topology::new(q).is_acyclic();
                parts.push(Estimate::new(
                    units::evaluate(n, m, acyclic, self.solver.max_steps),
                    if acyclic {
                        "arguments"
                    } else {
                        "solver.max_steps"
                    },
                    SMALLER,
                ));
                if self.topics.is_some() {
                    let size = ExplainSize::of_qbaf(q, topics);
                    parts.push(Estimate::new(
                        units::explain(&size, &self.explain),
                        "explain",
                        EXPLAIN_REMEDY,
                    ));
                }
            }
        }
        let total = parts
            .iter()
            .fold(units::Cost::default(), |t, p| t.plus(p.units));
        let costliest = parts
            .into_iter()
            .max_by_key(|p| p.units)
            .unwrap_or_else(|| Estimate::new(total, "arguments", SMALLER));
        Estimate {
            units: total,
            ..costliest
        }
    }
}

/// What to change when evaluating alone is too much.
const SMALLER: &str = "send a smaller framework, or (cyclic graphs) a smaller solver.max_steps";

/// Response of `POST /v1/evaluate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EvaluateResponse {
    pub semantics: SemanticsKind,
    /// σ of every argument.
    #[schema(value_type = BTreeMap<String, f64>)]
    pub strengths: Strengths,
    /// Whether the solver reached its tolerance (always true on acyclic graphs).
    pub converged: bool,
    /// Topological passes (1 on acyclic graphs) or RK4 steps (cyclic graphs).
    pub iterations: u32,
    /// Present when `options` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub decision: Option<Decision>,
    /// Present when `explain` or `counterfactuals` was true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Explanation>,
    /// Remarks about how the request was handled.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,

    /// With `unknown`: whether every completion gives the same outcome.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub determined: Option<bool>,
    /// With `unknown`: the possible outcomes, the likeliest first (with `p_active`), then most
    /// completions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub outcomes: Option<Vec<OutcomeView>>,
    /// With `unknown`: the unknowns two completions differing only in which decide differently.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub relevant: Option<Vec<String>>,
    /// With `next`: what to check next, best first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub next: Option<Vec<NextView>>,
    /// With `robustness`: the margin of the decision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub margin: Option<MarginView>,
}

/// σ by argument, written as a JSON object in id order (as a `BTreeMap<String, f64>` was) without
/// a map: the ids are kept in argument order with a permutation sorting them, so a response of
/// millions of arguments costs no copy of its ids and no tree.
#[derive(Clone, Debug, Default)]
pub struct Strengths {
    ids: Vec<String>,
    values: Vec<f64>,
    /// Positions in `ids`, by id.
    sorted: Vec<u32>,
}

impl Strengths {
    /// The strengths `values[i]` of `ids[i]` (distinct ids).
    pub fn new(ids: Vec<String>, values: Vec<f64>) -> Self {
        let sorted = id_order(&ids);
        Self::in_order(ids, values, sorted)
    }

    /// [`Strengths::new`] with the ids' order already known ([`id_order`] of `ids`).
    fn in_order(ids: Vec<String>, values: Vec<f64>, sorted: Vec<u32>) -> Self {
        debug_assert_eq!((ids.len(), ids.len()), (values.len(), sorted.len()));
        Strengths {
            ids,
            values,
            sorted,
        }
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// `(id, σ)` in id order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (&str, f64)> + '_ {
        self.sorted
            .iter()
            .map(|&i| (self.ids[i as usize].as_str(), self.values[i as usize]))
    }

    /// The ids in id order.
    pub fn keys(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.iter().map(|(id, _)| id)
    }

    /// σ of `id`.
    pub fn get(&self, id: &str) -> Option<f64> {
        self.position(id).map(|i| self.values[i])
    }

    /// The position of `id` in `ids`.
    fn position(&self, id: &str) -> Option<usize> {
        self.sorted
            .binary_search_by(|&i| self.ids[i as usize].as_str().cmp(id))
            .ok()
            .map(|k| self.sorted[k] as usize)
    }

    pub fn contains_key(&self, id: &str) -> bool {
        self.get(id).is_some()
    }
}

/// The positions of `ids` (distinct) in id order, as a `BTreeMap<String, _>` orders them.
fn id_order<T: AsRef<str>>(ids: &[T]) -> Vec<u32> {
    // A key of the first 8 bytes decides most comparisons without reading the ids again; equal
    // keys fall back to the whole ids.
    let key = |id: &str| {
        let mut prefix = [0u8; 8];
        let n = id.len().min(8);
        prefix[..n].copy_from_slice(&id.as_bytes()[..n]);
        u64::from_be_bytes(prefix)
    };
    let mut keyed: Vec<(u64, u32)> = ids
        .iter()
        .enumerate()
        .map(|(i, id)| (key(id.as_ref()), i as u32))
        .collect();
    keyed.sort_unstable_by(|a, b| {
        a.0.cmp(&b.0)
            .then_with(|| ids[a.1 as usize].as_ref().cmp(ids[b.1 as usize].as_ref()))
    });
    keyed.into_iter().map(|(_, i)| i).collect()
}

impl std::ops::Index<&str> for Strengths {
    type Output = f64;

    /// σ of `id`; panics when it is not an argument (as a map's index does).
    fn index(&self, id: &str) -> &f64 {
        match self.position(id) {
            Some(i) => &self.values[i],
            None => panic!("no strength for {id:?}"),
        }
    }
}

impl PartialEq for Strengths {
    /// The same ids with the same strengths, whatever their argument order.
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl Serialize for Strengths {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.iter())
    }
}

impl<'de> Deserialize<'de> for Strengths {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let map = BTreeMap::<String, f64>::deserialize(d)?;
        let (ids, values) = map.into_iter().unzip();
        Ok(Strengths::new(ids, values))
    }
}

impl From<BTreeMap<String, f64>> for Strengths {
    fn from(map: BTreeMap<String, f64>) -> Self {
        let (ids, values) = map.into_iter().unzip();
        Strengths::new(ids, values)
    }
}

/// A validated evaluation request: the QBAF and, when options were given, the MUP-QBAF with its state.
pub struct Parsed {
    pub qbaf: Qbaf,
    pub info: SparseInfo,
    pub semantics: SemanticsKind,
    pub mup: Option<(MupFramework, State)>,
    /// Argument indices to explain, when `explain` is true.
    pub topics: Option<Vec<usize>>,
    pub counterfactuals: bool,
    /// Sampling settings and `counterfactuals`, for [`explain_decision`] / [`explain_qbaf`].
    pub explain: ExplainOptions,
    /// RK4 settings for cyclic graphs.
    pub solver: SolverOptions,
    /// The unknowns (argument indices, in request order) and their priors.
    pub unknown: Option<(Vec<usize>, Option<Vec<f64>>)>,
    /// Rank what to check next.
    pub next: bool,
    /// Compute the margin.
    pub robustness: bool,
}

/// Argument metadata kept only for the arguments that have any: a million plain arguments need
/// none, and a full vector of defaults would cost ~72 bytes each.
#[derive(Clone, Debug, Default)]
pub struct SparseInfo {
    len: usize,
    /// `(argument, info)` in argument order.
    entries: Vec<(usize, ArgumentInfo)>,
}

/// The metadata of an argument that gave none.
static NO_INFO: ArgumentInfo = ArgumentInfo {
    label: None,
    owner: None,
    activation: crate::mup::Activation::Explicit,
};

impl SparseInfo {
    /// Argument `a`'s metadata (the default when it gave none).
    pub fn get(&self, a: usize) -> &ArgumentInfo {
        self.entries
            .binary_search_by_key(&a, |(i, _)| *i)
            .map_or(&NO_INFO, |k| &self.entries[k].1)
    }

    /// Every argument's metadata, in argument order.
    pub fn iter(&self) -> impl Iterator<Item = &ArgumentInfo> {
        let mut entries = self.entries.iter().peekable();
        (0..self.len).map(move |a| match entries.next_if(|(i, _)| *i == a) {
            Some((_, info)) => info,
            None => &NO_INFO,
        })
    }

    /// The full vector, for the decision layer and the explanations.
    pub fn to_vec(&self) -> Vec<ArgumentInfo> {
        self.iter().cloned().collect()
    }
}

/// The arguments and relations of an evaluate body, validated as they are added: the one home of
/// their rules (ids, base scores, lengths, duplicates, unknown ids, attack-and-support), for a
/// request read into its wire type ([`EvaluateRequest::parse`]) and for a body read in one pass
/// ([`super::evaluate_body::parse_fast`]) alike.
#[derive(Default)]
pub struct FrameworkBuilder {
    qbaf: Qbaf,
    info: SparseInfo,
    /// Whether each argument gave its own base score (an ordered one must not).
    scored: Vec<bool>,
}

impl FrameworkBuilder {
    /// A builder with room for about `arguments` and `relations` ([`Qbaf::with_capacity`]).
    pub fn with_capacity(arguments: usize, relations: usize) -> Self {
        FrameworkBuilder {
            qbaf: Qbaf::with_capacity(arguments, relations),
            info: SparseInfo::default(),
            scored: Vec::with_capacity(arguments),
        }
    }

    /// Adds `arguments[i]`: refused when a field is invalid or its id is taken.
    pub fn argument(&mut self, i: usize, a: &ArgumentFields<'_>) -> Result<(), Rejection> {
        let (id, score) = a.check(&|| format!("arguments[{i}]"))?;
        self.qbaf.push_argument(id, score).map_err(|e| {
            Rejection::from_qbaf(&e, "arguments", "relations")
                .with_field(format!("arguments[{i}].id"))
        })?;
        if let Some(info) = a.info() {
            self.info.entries.push((self.info.len, info));
        }
        self.info.len += 1;
        self.scored.push(a.base_score.is_some());
        Ok(())
    }

    /// A hint that `id` will be looked up or added soon ([`Qbaf::prefetch`]).
    pub fn prefetch(&self, id: &str) {
        self.qbaf.prefetch(id);
    }

    /// Adds `relations[i]`; its ends must be arguments added before.
    pub fn relation(
        &mut self,
        i: usize,
        kind: RelationKind,
        from: &str,
        to: &str,
    ) -> Result<(), Rejection> {
        self.qbaf
            .push_relation(kind, from, to, i)
            .map_err(|e| Rejection::from_qbaf(&e, "arguments", "relations"))
    }

    /// The position of argument `id`, if it was added: a batch of relations can look up all its
    /// ends first and add them after ([`FrameworkBuilder::relation_unchecked`]), so the lookups,
    /// cache misses at size, overlap.
    pub fn position(&self, id: &str) -> Option<usize> {
        self.qbaf.index_of(id)
    }

    /// Adds a relation between the arguments at `f` and `t` (from [`FrameworkBuilder::position`])
    /// without checking it against the others; [`FrameworkBuilder::distinct_relations`] must then
    /// say yes before the builder is used. For a large body read in one pass, which hands an
    /// invalid body back whole: what the check would name is left to [`FrameworkBuilder::relation`].
    /// `false` (nothing added) when `f` or `t` is no argument's position.
    pub fn relation_unchecked(&mut self, kind: RelationKind, f: usize, t: usize) -> bool {
        let known = f < self.qbaf.len() && t < self.qbaf.len();
        if known {
            self.qbaf.push_relation_unchecked(kind, f, t);
        }
        known
    }

    /// Whether no two relations have the same ends: the duplicate and attack-and-support rules
    /// of [`FrameworkBuilder::relation`], for every relation at once.
    pub fn distinct_relations(&self) -> bool {
        self.qbaf.distinct_pairs()
    }
}

impl EvaluateRequest {
    /// Validates the request into domain values; every error names the offending field.
    pub fn parse(&self) -> Result<Parsed, Rejection> {
        let mut framework = FrameworkBuilder::default();
        for (i, a) in self.arguments.iter().enumerate() {
            framework.argument(i, &a.fields())?;
        }
        for (i, r) in self.relations.iter().enumerate() {
            framework.relation(i, r.kind, &r.from, &r.to)?;
        }
        self.finish(framework)
    }

    /// The checks of every field but `arguments` and `relations` (already in `framework`), and
    /// the validated request: the one home of those rules, whichever way the body was read.
    pub fn finish(&self, framework: FrameworkBuilder) -> Result<Parsed, Rejection> {
        let FrameworkBuilder {
            mut qbaf,
            info,
            scored,
        } = framework;
        let owns = |a: usize, user: &str| info.get(a).owner.as_deref() == Some(user);
        let scores = order_base_scores(
            &qbaf,
            owns,
            self.orders.as_ref(),
            self.extraction.as_deref(),
            |a| scored[a],
        )?;
        for (a, score) in scores {
            qbaf.set_base_score(a, score);
        }
        let semantics = self.semantics.unwrap_or_default();
        let explain = self.explain.unwrap_or(false);
        let counterfactuals = self.counterfactuals.unwrap_or(false);
        let next = self.next.unwrap_or(false);
        let robustness = self.robustness.unwrap_or(false);
        if self.unknown.is_none() {
            if self.p_active.is_some() {
                return Err(needs_unknown("p_active"));
            }
            if next {
                return Err(needs_unknown("next"));
            }
        }
        if self.options.is_none() {
            if self.unknown.is_some() {
                return Err(Rejection::invalid(
                    "unknown",
                    "unknown observations need `options` (a decision)",
                ));
            }
            if robustness {
                return Err(Rejection::invalid(
                    "robustness",
                    "robustness needs `options` (a decision)",
                ));
            }
            if self.preferences.is_some() {
                return Err(Rejection::invalid(
                    "preferences",
                    "preferences need `options`",
                ));
            }
            if self.tie_policy.is_some() {
                return Err(Rejection::invalid(
                    "tie_policy",
                    "a tie policy needs `options`",
                ));
            }
            if counterfactuals {
                return Err(Rejection::invalid(
                    "counterfactuals",
                    "counterfactuals need `options`",
                ));
            }
            if explain && self.topics.is_none() {
                return Err(Rejection::invalid(
                    "explain",
                    "explain needs `options` or `topics` to say what to explain",
                ));
            }
        }
        let topics = match (&self.topics, explain) {
            (Some(t), _) if t.is_empty() => {
                return Err(Rejection::invalid(
                    "topics",
                    "topics must name at least one argument",
                ));
            }
            (Some(t), true) => Some(
                t.iter()
                    .enumerate()
                    .map(|(i, id)| {
                        qbaf.index_of(id).ok_or_else(|| {
                            Rejection::invalid(
                                format!("topics[{i}]"),
                                format!("topic {id:?} is not an argument"),
                            )
                            .with_argument(id)
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            (Some(_), false) => {
                return Err(Rejection::invalid(
                    "topics",
                    "topics are only used with \"explain\": true",
                ));
            }
            (None, true) => None, // filled with the options below
            (None, false) => None,
        };
        let mut topics = if explain {
            Some(topics.unwrap_or_default())
        } else {
            None
        };

        let mut unknowns = None;
        let mup = match &self.options {
            None => None,
            Some(ids) => {
                if ids.is_empty() {
                    return Err(Rejection::invalid(
                        "options",
                        "options must name at least one argument",
                    ));
                }
                let mut options = Vec::with_capacity(ids.len());
                for (i, id) in ids.iter().enumerate() {
                    let o = qbaf.index_of(id).ok_or_else(|| {
                        Rejection::invalid(
                            format!("options[{i}]"),
                            format!("option {id:?} is not an argument"),
                        )
                        .with_argument(id)
                    })?;
                    if options.contains(&o) {
                        return Err(Rejection::invalid(
                            format!("options[{i}]"),
                            format!("option {id:?} is listed twice"),
                        )
                        .with_argument(id));
                    }
                    options.push(o);
                }
                let framework = MupFramework::new(qbaf.clone(), options, info.to_vec(), Vec::new())
                    .map_err(|e| Rejection::from_structure(&e, "options"))?;
                let option_ids = framework.option_ids();
                let profile = match &self.preferences {
                    Some(p) => parse_preferences(p, &[], &option_ids, "preferences", true)?,
                    None => Profile::new(Vec::new(), option_ids.len()),
                };
                let tie_policy = self.tie_policy.clone().unwrap_or_default();
                tie_policy.check(&option_ids).map_err(|e| {
                    Rejection::invalid("tie_policy", format!("prefer:{} names no option", e.option))
                })?;
                if let Some(t) = topics.as_mut()
                    && t.is_empty()
                {
                    *t = framework.options().to_vec();
                }
                let mut state = State {
                    explicit: vec![true; qbaf.len()],
                    base: qbaf.base_scores().to_vec(),
                    profile,
                    semantics,
                    tie_policy,
                };
                if let Some(ids) = &self.unknown {
                    let u = unknown_indices(&qbaf, ids)?;
                    unobserved(&framework, &mut state.explicit, &u);
                    check_unknowns(&framework, &state, &u, self.p_active.as_deref())?;
                    unknowns = Some((u, self.p_active.clone()));
                }
                Some((framework, state))
            }
        };
        let explain = self.explain_options(counterfactuals)?;
        let solver = self
            .solver
            .as_ref()
            .map_or(Ok(SolverOptions::default()), SolverSettings::options)?;
        Ok(Parsed {
            qbaf,
            info,
            semantics,
            mup,
            topics,
            counterfactuals,
            explain,
            solver,
            unknown: unknowns,
            next,
            robustness,
        })
    }

    /// Validates `samples`, `seed` and `target_std_error`.
    fn explain_options(&self, counterfactuals: bool) -> Result<ExplainOptions, Rejection> {
        let mut opts = ExplainOptions {
            counterfactuals,
            ..ExplainOptions::default()
        };
        if let Some(n) = self.samples {
            if !(2..=rae::MAX_SAMPLES).contains(&n) {
                return Err(Rejection::invalid(
                    "samples",
                    format!("samples must be between 2 and {}", rae::MAX_SAMPLES),
                ));
            }
            opts.samples = Some(n);
        }
        if let Some(t) = self.target_std_error {
            if !(t.is_finite() && t > 0.0) {
                return Err(Rejection::invalid(
                    "target_std_error",
                    "target_std_error must be a positive number",
                ));
            }
            opts.target_std_error = t;
        }
        if let Some(seed) = self.seed {
            opts.seed = seed;
        }
        Ok(opts)
    }
}

/// Evaluates a request; the error is a problem document (422 for invalid values).
pub fn evaluate(req: &EvaluateRequest) -> Result<EvaluateResponse, Rejection> {
    evaluate_parsed(&req.parse()?)
}

/// Evaluates a validated request ([`EvaluateRequest::estimated`] gives it with its cost).
pub fn evaluate_parsed(parsed: &Parsed) -> Result<EvaluateResponse, Rejection> {
    let (response, strengths) = evaluate_without_ids(parsed)?;
    Ok(EvaluateResponse {
        strengths: Strengths::new(
            parsed
                .qbaf
                .ids()
                .iter()
                .map(|id| id.as_str().to_string())
                .collect(),
            strengths,
        ),
        ..response
    })
}

/// Evaluates a validated request it consumes: the response keeps the QBAF's ids instead of
/// copying them (a command-line body may hold millions).
pub fn evaluate_owned(parsed: Parsed) -> Result<EvaluateResponse, Rejection> {
    // The ids' order does not depend on the evaluation: at size it is sorted alongside it.
    let (result, sorted) = if parsed.qbaf.len() >= SORT_ALONGSIDE {
        std::thread::scope(|scope| {
            let sorting = scope.spawn(|| id_order(parsed.qbaf.ids()));
            let result = evaluate_without_ids(&parsed);
            (result, sorting.join().ok())
        })
    } else {
        (evaluate_without_ids(&parsed), None)
    };
    let (response, strengths) = result?;
    let ids: Vec<String> = parsed
        .qbaf
        .into_ids()
        .into_iter()
        .map(ArgumentId::into_string)
        .collect();
    let sorted = sorted.unwrap_or_else(|| id_order(&ids));
    Ok(EvaluateResponse {
        strengths: Strengths::in_order(ids, strengths, sorted),
        ..response
    })
}

/// From this many arguments the ids are sorted on a thread of their own (tens of milliseconds
/// at 10^6; a thread costs tens of microseconds).
const SORT_ALONGSIDE: usize = 50_000;

/// The response with its strengths still empty, and the strengths by argument index.
fn evaluate_without_ids(parsed: &Parsed) -> Result<(EvaluateResponse, Vec<f64>), Rejection> {
    let mut notes = Vec::new();
    let mut explanation = None;
    let mut extra = super::unknowns::Extras::default();
    let (strengths, converged, iterations, decision) = match &parsed.mup {
        Some((framework, state)) => {
            let e = framework.evaluate(state);
            if parsed.topics.is_some() || parsed.counterfactuals {
                let topics = parsed.topics.as_deref().unwrap_or(&[]);
                let ex = explain_decision(framework, state, &e, topics, &parsed.explain);
                explanation = Some(Explanation::from(&ex));
            }
            let unknown = parsed.unknown.as_ref().map(|(u, p)| (&u[..], p.as_deref()));
            extra = extras(
                framework,
                state,
                &e,
                unknown,
                parsed.next,
                parsed.robustness,
            )?;
            (e.strengths, true, 1, Some(Decision::from(&e.decision)))
        }
        None => {
            let s = Topology::new(&parsed.qbaf).solve(
                parsed.semantics,
                parsed.qbaf.base_scores(),
                None,
                &parsed.solver,
            );
            if !s.converged {
                notes.push(format!(
                    "the cyclic solver stopped after {} RK4 steps without reaching max |dσ/dt| < {:e}; strengths are the last state",
                    s.iterations, parsed.solver.epsilon
                ));
            }
            if let Some(topics) = &parsed.topics {
                let ex = explain_qbaf(
                    &parsed.qbaf,
                    &parsed.info.to_vec(),
                    parsed.semantics,
                    topics,
                    &parsed.explain,
                );
                explanation = Some(Explanation::from(&ex));
            }
            (s.strengths, s.converged, s.iterations, None)
        }
    };
    let response = EvaluateResponse {
        semantics: parsed.semantics,
        strengths: Strengths::default(),
        converged,
        iterations,
        decision,
        explanation,
        notes,
        determined: extra.determined,
        outcomes: extra.outcomes,
        relevant: extra.relevant,
        next: extra.next,
        margin: extra.margin,
    };
    Ok((response, strengths))
}

/// Marks the unknowns unobserved in a stateless request, where every listed argument is otherwise
/// observed: the unknowns, and the derived arguments they support (transitively), which then follow
/// their supporters instead of counting as observed.
pub fn unobserved(framework: &MupFramework, explicit: &mut [bool], unknown: &[usize]) {
    let t = framework.topology();
    let mut downstream = vec![false; t.len()];
    for &a in unknown {
        downstream[t.position(a)] = true;
        explicit[a] = false;
    }
    for p in 0..t.len() {
        let a = t.order()[p] as usize;
        if framework.is_derived(a) && t.supporters(p).iter().any(|&q| downstream[q as usize]) {
            downstream[p] = true;
            explicit[a] = false;
        }
    }
}

/// Parses a JSON body with the offending path in the error (`arguments[2].base_score: ...`).
/// Every body is one JSON object: an array or scalar at the top is refused (serde would read a
/// struct from an array), and so is anything after the object.
pub fn parse_json<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, Rejection> {
    let de = &mut serde_json::Deserializer::from_slice(body);
    let first = body.trim_ascii_start().first().copied();
    if first.is_some_and(|b| b != b'{')
        && serde_json::from_slice::<serde::de::IgnoredAny>(body).is_ok()
    {
        let kind = match first {
            Some(b'[') => "an array",
            Some(b'"') => "a string",
            Some(b't' | b'f') => "a boolean",
            Some(b'n') => "null",
            _ => "a number",
        };
        return Err(Rejection::new(
            RejectKind::InvalidValue,
            format!("the body must be a JSON object, not {kind}"),
        ));
    }
    // The plain parse first: tracking the path of every value costs a third of the time of a
    // large body, and only an error needs it (the body is then parsed again for the message).
    if let Ok(value) = serde_json::from_slice::<T>(body) {
        return Ok(value);
    }
    let value = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        // serde reports a type error before reading on, so `[1, 2` looks like a data error; a
        // second, schema-free parse tells whether the document is valid JSON at all.
        if inner.is_data()
            && let Err(syntax) = serde_json::from_slice::<serde::de::IgnoredAny>(body)
        {
            return Rejection::new(RejectKind::MalformedJson, syntax.to_string());
        }
        let kind = if inner.is_data() {
            RejectKind::InvalidValue
        } else {
            RejectKind::MalformedJson
        };
        let detail = inner.to_string();
        // serde names a missing field only in its message (`missing field `x``); the path points at
        // the object holding it.
        let missing = detail
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split('`').next())
            .map(str::to_string);
        // `?` is serde_path_to_error's "somewhere unknown" (a syntax error): no field to name.
        let mut field =
            (inner.is_data() && path != "." && path != "?" && !path.is_empty()).then_some(path);
        if let Some(name) = missing {
            field = Some(match field {
                Some(parent) => format!("{parent}.{name}"),
                None => name,
            });
        }
        if inner.is_data() && field.is_none() && !body.trim_ascii_start().starts_with(b"{") {
            return Rejection::new(kind, format!("the body must be a JSON object: {detail}"));
        }
        let mut p = Rejection::new(kind, detail);
        if let Some(f) = field {
            p = p.with_field(f);
        }
        p
    })?;
    de.end().map_err(|e| {
        Rejection::new(
            RejectKind::MalformedJson,
            format!("data after the JSON document: {e}"),
        )
    })?;
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(json: &str) -> Result<EvaluateResponse, Rejection> {
        evaluate(&parse_json::<EvaluateRequest>(json.as_bytes())?)
    }

    #[test]
    fn the_estimate_admits_small_requests_at_once_and_refuses_what_cannot_finish() {
        use crate::app::compute::admit;
        use crate::app::work::Cost;
        let admitted = |json: &str| {
            let (_, estimate) = parse_json::<EvaluateRequest>(json.as_bytes())
                .unwrap()
                .estimated()
                .unwrap();
            admit(&estimate, &crate::app::work::WorkLimits::default())
        };
        let pair = r#""arguments":[{"id":"a"},{"id":"b"}]"#;
        let chain = format!(r#"{{{pair},"relations":[{{"type":"attack","from":"a","to":"b"}}]"#);
        let cycle = format!(
            r#"{{{pair},"relations":[{{"type":"attack","from":"a","to":"b"}},{{"type":"attack","from":"b","to":"a"}}]"#
        );
        assert_eq!(admitted(&format!("{chain}}}")), Ok(Cost::Light));
        assert_eq!(
            admitted(&format!(r#"{chain},"explain":true,"topics":["b"]}}"#)),
            Ok(Cost::Light)
        );
        // One player is explained exactly: a sample count asks for nothing more.
        let sampled = format!(r#"{chain},"explain":true,"topics":["b"],"samples":200000}}"#);
        assert_eq!(admitted(&sampled), Ok(Cost::Light));
        // A cycle may need every step of its cap: light under a small cap, explained or not,
        // heavy under the default 100,000.
        let capped = r#""solver":{"max_steps":1000}"#;
        assert_eq!(admitted(&format!("{cycle},{capped}}}")), Ok(Cost::Light));
        assert_eq!(
            admitted(&format!(
                r#"{cycle},{capped},"explain":true,"topics":["b"]}}"#
            )),
            Ok(Cost::Light)
        );
        assert_eq!(admitted(&format!("{cycle}}}")), Ok(Cost::Heavy));
        let args: Vec<String> = (0..300).map(|i| format!(r#"{{"id":"x{i}"}}"#)).collect();
        let ring: Vec<String> = (0..300)
            .map(|i| {
                format!(
                    r#"{{"type":"attack","from":"x{i}","to":"x{}"}}"#,
                    (i + 1) % 300
                )
            })
            .collect();
        let big_cycle = |steps: u32| {
            format!(
                r#"{{"arguments":[{}],"relations":[{}],"solver":{{"max_steps":{steps}}}}}"#,
                args.join(","),
                ring.join(",")
            )
        };
        assert_eq!(admitted(&big_cycle(1_000)), Ok(Cost::Heavy));
        // A million RK4 steps of a 300-cycle may take longer than the deadline: refused at once,
        // naming the field to change.
        let refused = admitted(&big_cycle(1_000_000)).expect_err("refused");
        assert_eq!(refused.field.as_deref(), Some("solver.max_steps"));
        assert_eq!(
            refused.limit.map(|l| l.name),
            Some("request_timeout".into())
        );
        // No target error makes the explanation of a sampled ring light.
        let ring_explained = format!(
            r#"{{"arguments":[{}],"relations":[{}],"explain":true,"topics":["x0"],"target_std_error":1e-300}}"#,
            args.join(","),
            ring.join(",")
        );
        assert_ne!(admitted(&ring_explained), Ok(Cost::Light));
    }

    #[test]
    fn paper_example_2_via_request() {
        let body = r#"{
          "arguments": [{"id":"r"},{"id":"not_r"},
                        {"id":"CG1","base_score":0.9,"owner":"caregiver"},
                        {"id":"CR2","base_score":0.7,"owner":"care_recipient"}],
          "relations": [{"type":"attack","from":"CG1","to":"r"},{"type":"support","from":"CG1","to":"not_r"},
                        {"type":"support","from":"CR2","to":"r"},{"type":"attack","from":"CR2","to":"not_r"}],
          "options": ["r","not_r"],
          "preferences": {"caregiver":{"r":"-","not_r":"+"},"care_recipient":{"r":"+","not_r":"-"}}
        }"#;
        let r = eval(body).unwrap();
        let d = r.decision.unwrap();
        assert_eq!(d.selected.as_deref(), Some("not_r"));
        // E(r) = 0.7 − 0.9 = −0.2: σ(r) = 0.5 − 0.5·0.04/1.04 = 0.48077 (paper: 0.48).
        assert!((d.strengths["r"] - (0.5 - 0.5 * 0.04 / 1.04)).abs() < 1e-12);
        assert!(d.warnings.is_empty());
    }

    #[test]
    fn errors_name_fields() {
        let p = eval(r#"{"arguments":[{"id":"a","base_score":2}]}"#).unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("arguments[0].base_score"))
        );
        let p = eval(r#"{"arguments":[{"id":"a"}],"options":[]}"#).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("options"));
        let p = eval(r#"{"arguments":[{"id":"a"}],"options":["a"],"preferences":{"u":{"b":"+"}}}"#)
            .unwrap_err();
        assert_eq!(p.field.as_deref(), Some("preferences.u.b"));
        let p =
            eval(r#"{"arguments":[{"id":"a"}],"options":["a"],"preferences":{"u":{"a":"++"}}}"#)
                .unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("preferences.u.a"))
        );
        let p = eval(r#"{"arguments":[{"id":"a"}],"explain":true}"#).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("explain"));
        let p = eval(r#"{"arguments":[{"id":"a"}],"counterfactuals":true}"#).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("counterfactuals"));
        let p = eval(
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"attack","from":"a","to":"b"}]}"#,
        )
        .unwrap_err();
        assert_eq!(
            (p.field.as_deref(), p.argument.as_deref()),
            (Some("relations[0].to"), Some("b"))
        );
        let p = eval(r#"{"arguments":[{"id":"a"}],"semantics":"nope"}"#).unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("semantics"))
        );
        let p = eval(r#"{"arguments":[{"id":"a"}"#).unwrap_err();
        assert_eq!(crate::api::Problem::from(&p).status, 400);
        // A missing field is named; a body that is not an object says so.
        let p = eval("{}").unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("arguments"))
        );
        let p = eval(r#"{"arguments":[{"base_score":0.5}]}"#).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("arguments[0].id"));
        let p = eval("[]").unwrap_err();
        assert_eq!(crate::api::Problem::from(&p).status, 422);
        assert!(p.detail.contains("JSON object"), "{}", p.detail);
        // An explicit null base score is refused (only absence means the default 0.5).
        let p = eval(r#"{"arguments":[{"id":"a","base_score":null}]}"#).unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("arguments[0].base_score"))
        );
        // A type error before the syntax error is still malformed JSON.
        let p = eval("[1, 2").unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (400, None)
        );
        let p = eval(r#"{"arguments": 5"#).unwrap_err();
        assert_eq!(crate::api::Problem::from(&p).status, 400);
        let p = eval(r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"}],"options":["b"]}"#).unwrap_err();
        assert_eq!(
            crate::api::Problem::from(&p).type_,
            format!("{}invalid-structure", super::super::problem::TYPE_BASE)
        );
    }

    const EXAMPLE_2: &str = r#""arguments": [{"id":"r"},{"id":"not_r"},
        {"id":"CG1","base_score":0.9,"label":"Packed schedule"},{"id":"CR2","base_score":0.7}],
      "relations": [{"type":"attack","from":"CG1","to":"r"},{"type":"support","from":"CG1","to":"not_r"},
        {"type":"support","from":"CR2","to":"r"},{"type":"attack","from":"CR2","to":"not_r"}],
      "options": ["r","not_r"]"#;

    #[test]
    fn explanations_are_included_when_asked() {
        let r = eval(&format!(r#"{{{EXAMPLE_2}, "explain": true}}"#)).unwrap();
        assert!(r.notes.is_empty(), "{:?}", r.notes);
        let e = r.explanation.unwrap();
        assert_eq!(e.method, crate::explain::Method::Exact);
        assert_eq!(e.relations.len(), 4);
        assert!(e.counterfactuals.is_none());
        // (attack, CG1, r) is a null player for not_r and lowers r.
        let c = &e.relations[0].contributions;
        assert_eq!(c["not_r"], 0.0);
        assert!(c["r"] < 0.0);
        // Efficiency per option: σ(o) − τ(o).
        for o in ["r", "not_r"] {
            let total: f64 = e.relations.iter().map(|x| x.contributions[o]).sum();
            assert!((total - (r.strengths[o] - 0.5)).abs() < 1e-12);
        }
        assert!(
            e.summary.starts_with("The robot chose \"not_r\""),
            "{}",
            e.summary
        );
        assert!(e.summary.contains("Packed schedule"), "{}", e.summary);
    }

    #[test]
    fn counterfactuals_alone_come_in_an_explanation_without_relations() {
        let r = eval(&format!(r#"{{{EXAMPLE_2}, "counterfactuals": true}}"#)).unwrap();
        let e = r.explanation.unwrap();
        assert!(e.relations.is_empty());
        let cf = e.counterfactuals.unwrap();
        use crate::api::wire::{BaseScoreCounterfactual, Counterfactual as C, DeactivateKind};
        // CG1 at 0.7 balances CR2 (a tie); r wins just below, beyond the ~3e-5 tie band.
        let to = cf
            .iter()
            .find_map(|c| match c {
                C::BaseScore(BaseScoreCounterfactual {
                    argument,
                    to,
                    selected,
                    ..
                }) if argument == "CG1" => {
                    assert_eq!(selected, "r");
                    Some(*to)
                }
                _ => None,
            })
            .unwrap();
        assert!(to < 0.7 - 3e-5 && to > 0.699, "{to}");
        let without = cf
            .iter()
            .find_map(|c| match c {
                C::Deactivate(d) if d.argument == "CG1" => Some(d),
                _ => None,
            })
            .unwrap();
        assert_eq!(without.kind, DeactivateKind::Deactivate);
        assert_eq!(without.selected, "r");
        assert!(
            without.sentence.starts_with("Without "),
            "{}",
            without.sentence
        );
        // Removing CR2 only strengthens not_r.
        assert!(
            !cf.iter()
                .any(|c| matches!(c, C::Deactivate(d) if d.argument == "CR2"))
        );
    }

    #[test]
    fn general_qbafs_explain_topics_and_sampling_settings_are_checked() {
        let r = eval(r#"{"arguments":[{"id":"a"},{"id":"b","base_score":0.8}],
            "relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"}],
            "explain": true, "topics": ["b"]}"#)
        .unwrap();
        let e = r.explanation.unwrap();
        let total: f64 = e.relations.iter().map(|x| x.contributions["b"]).sum();
        // Cyclic: RK4 accuracy.
        assert!((total - (r.strengths["b"] - 0.8)).abs() < 1e-6);
        for (body, field) in [
            (r#""samples": 1"#, "samples"),
            (r#""target_std_error": 0"#, "target_std_error"),
        ] {
            let p = eval(&format!(r#"{{{EXAMPLE_2}, "explain": true, {body}}}"#)).unwrap_err();
            assert_eq!(
                (crate::api::Problem::from(&p).status, p.field.as_deref()),
                (422, Some(field))
            );
        }
    }

    #[test]
    fn solver_settings_are_validated_and_used() {
        let cyc = r#""arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"}]"#;
        let r = eval(&format!(r#"{{{cyc},"solver":{{"max_steps":3}}}}"#)).unwrap();
        assert_eq!((r.converged, r.iterations), (false, 3));
        assert!(r.notes[0].contains("3 RK4 steps"), "{:?}", r.notes);
        // A looser tolerance stops earlier than the default one.
        let loose = eval(&format!(r#"{{{cyc},"solver":{{"epsilon":1e-4}}}}"#)).unwrap();
        let tight = eval(&format!("{{{cyc}}}")).unwrap();
        assert!(loose.converged && loose.iterations < tight.iterations);
        for (body, field) in [
            (r#""solver":{"step":0}"#, "solver.step"),
            (r#""solver":{"step":1.5}"#, "solver.step"),
            (r#""solver":{"epsilon":-1}"#, "solver.epsilon"),
            (r#""solver":{"max_steps":0}"#, "solver.max_steps"),
            (r#""solver":{"max_steps":2000000}"#, "solver.max_steps"),
            (r#""solver":{"steps":5}"#, "solver"),
        ] {
            let p = eval(&format!("{{{cyc},{body}}}")).unwrap_err();
            assert_eq!(crate::api::Problem::from(&p).status, 422, "{body}");
            assert!(
                p.field.as_deref().is_some_and(|f| f.starts_with(field)),
                "{body}: {p:?}"
            );
        }
    }

    #[test]
    fn cyclic_general_qbafs_are_solved() {
        let r = eval(r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"}]}"#).unwrap();
        assert!(r.converged);
        assert!(r.iterations > 1);
        assert!(r.decision.is_none());
    }

    /// Example 1 with T2-T5 unknown (T1 derived from them), as a stateless body.
    fn example_1_unknown(extra: serde_json::Value) -> serde_json::Value {
        let mut body = serde_json::json!({
            "arguments": [
                {"id": "r", "label": "Repeat the test"},
                {"id": "not_r", "label": "Do not repeat the test"},
                {"id": "CG4", "owner": "caregiver"},
                {"id": "CG5", "owner": "caregiver"},
                {"id": "CR3", "owner": "care_recipient"},
                {"id": "T1", "owner": "task", "activation": "any_supporter"},
                {"id": "T2", "owner": "task"},
                {"id": "T3", "owner": "task", "label": "Lost balance"},
                {"id": "T4", "owner": "task"},
                {"id": "T5", "owner": "task"}
            ],
            "relations": [
                {"type": "support", "from": "CG4", "to": "r"},
                {"type": "attack", "from": "CG4", "to": "not_r"},
                {"type": "support", "from": "CG5", "to": "r"},
                {"type": "attack", "from": "CG5", "to": "not_r"},
                {"type": "attack", "from": "CR3", "to": "r"},
                {"type": "support", "from": "CR3", "to": "not_r"},
                {"type": "support", "from": "T2", "to": "T1"},
                {"type": "support", "from": "T3", "to": "T1"},
                {"type": "support", "from": "T4", "to": "T1"},
                {"type": "support", "from": "T5", "to": "T1"},
                {"type": "attack", "from": "T1", "to": "r"},
                {"type": "support", "from": "T1", "to": "not_r"}
            ],
            "options": ["r", "not_r"],
            "preferences": {
                "caregiver": {"r": "+", "not_r": "-"},
                "care_recipient": {"r": "-", "not_r": "+"}
            },
            "unknown": ["T2", "T3", "T4", "T5"]
        });
        for (k, v) in extra.as_object().expect("an object") {
            body[k] = v.clone();
        }
        body
    }

    #[test]
    fn unknowns_next_and_margin_of_example_1() {
        let r = eval(
            &example_1_unknown(serde_json::json!({
                "p_active": [0.1, 0.3, 0.2, 0.1], "next": true, "robustness": true
            }))
            .to_string(),
        )
        .unwrap();
        // With every unknown inactive T1 follows them out: the decision is Example 1's, r.
        assert_eq!(r.decision.unwrap().selected.as_deref(), Some("r"));
        assert_eq!(r.determined, Some(false));
        let o = r.outcomes.unwrap();
        assert_eq!(o[0].selected.as_deref(), Some("not_r"));
        assert_eq!((o[0].completions, o[1].completions), (15, 1));
        // P(r) = P(no unknown active) = 0.9 · 0.7 · 0.8 · 0.9.
        let p = 0.9 * 0.7 * 0.8 * 0.9;
        assert!((o[1].probability.unwrap() - p).abs() < 1e-12);
        assert_eq!(r.relevant.unwrap(), ["T2", "T3", "T4", "T5"]);
        // The likeliest observation settles it most often: T3 first.
        let next = r.next.unwrap();
        assert_eq!(next[0].argument, "T3");
        assert!((next[0].p_determined - 0.3).abs() < 1e-12);
        assert!(
            next[0]
                .sentence
                .starts_with("Whether \"Lost balance\" holds settles it only if it does")
        );
        let m = r.margin.unwrap();
        assert!(m.lower > 0.0 && m.upper.is_some_and(|u| u >= m.lower));
        assert!(!m.perturbation.is_empty());
    }

    #[test]
    fn unknown_errors_name_the_field() {
        let field = |extra: serde_json::Value| {
            let p = eval(&example_1_unknown(extra).to_string()).unwrap_err();
            assert_eq!(crate::api::Problem::from(&p).status, 422, "{p:?}");
            p.field.unwrap_or_default()
        };
        assert_eq!(
            field(serde_json::json!({"unknown": ["T2", "X"]})),
            "unknown[1]"
        );
        assert_eq!(
            field(serde_json::json!({"unknown": ["T2", "r"]})),
            "unknown[1]"
        );
        assert_eq!(field(serde_json::json!({"unknown": ["T1"]})), "unknown[0]");
        assert_eq!(
            field(serde_json::json!({"unknown": ["T2", "T2"]})),
            "unknown[1]"
        );
        assert_eq!(
            field(serde_json::json!({"p_active": [0.5, 2.0, 0.5, 0.5]})),
            "p_active[1]"
        );
        assert_eq!(field(serde_json::json!({"p_active": [0.5]})), "p_active");
        assert_eq!(
            field(serde_json::json!({"options": null, "preferences": null})),
            "unknown"
        );
        assert_eq!(
            field(serde_json::json!({"unknown": null, "next": true})),
            "next"
        );
        assert_eq!(
            field(serde_json::json!({"orders": {"caregiver": "CG4 > "}})),
            "orders.caregiver"
        );
        assert_eq!(
            field(serde_json::json!({"orders": {"caregiver": "CG4 > CR3"}})),
            "orders.caregiver"
        );
        assert_eq!(
            field(serde_json::json!({"orders": {"caregiver": "CG4 > CG5"}, "extraction": "cubic"})),
            "extraction"
        );
        assert_eq!(
            field(serde_json::json!({"extraction": "linear"})),
            "extraction"
        );
    }

    #[test]
    fn too_many_relevant_unknowns_is_a_422_with_the_limit() {
        let mut body = example_1_unknown(serde_json::json!({}));
        let mut unknown = Vec::new();
        for i in 0..21 {
            let id = format!("X{i}");
            body["arguments"]
                .as_array_mut()
                .unwrap()
                .push(serde_json::json!({"id": id, "owner": "task"}));
            body["relations"]
                .as_array_mut()
                .unwrap()
                .push(serde_json::json!({"type": "support", "from": id, "to": "T1"}));
            unknown.push(id);
        }
        body["unknown"] = serde_json::json!(unknown);
        let p = eval(&body.to_string()).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("unknown"));
        assert!(p.detail.contains("at most 20"), "{}", p.detail);
    }

    #[test]
    fn orders_become_base_scores() {
        let r = eval(
            &example_1_unknown(serde_json::json!({
                "unknown": null,
                "orders": {"caregiver": "CG4 >> CG5"},
                "extraction": "from_rank"
            }))
            .to_string(),
        )
        .unwrap();
        // R = 4: CG4 (4 − 1 + 1)/5 = 0.8, CG5 (4 − 4 + 1)/5 = 0.2; both weigh in on r and not_r.
        let s = r.strengths;
        assert!(
            (s["CG4"] - 0.8).abs() < 1e-12 && (s["CG5"] - 0.2).abs() < 1e-12,
            "{s:?}"
        );
    }
}
