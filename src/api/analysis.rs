//! Sensitivity analysis of a session (`POST /v1/sessions/{id}/analysis/combinations` and `.../sweep`,
//! `mupqbaf analyze`; SPEC §7): request validation into an [`Enumeration`], the exact enumeration,
//! and the response shapes. The session itself is never modified.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::{self, Enumeration, Outcome, Progress, Tally};
use crate::mup::{MupFramework, State};

use crate::app::rejection::{RejectKind, Rejection};

/// The key under which ties are counted next to the options.
pub const TIE: &str = "tie";

/// Body of `POST /v1/sessions/{id}/analysis/combinations`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"vary": ["T2", "T3", "T4", "T5", "CG1", "CR1"], "condition_on": ["T3"]}))]
pub struct CombinationsRequest {
    /// Free arguments whose every activation pattern is evaluated. Default: every argument that is
    /// neither an option nor `any_supporter` and has a path to an option (after `remove`). Options
    /// and `any_supporter` arguments are refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = json!(["CG1", "CR1", "CR2", "T2", "T3", "T4", "T5"]))]
    pub vary: Option<Vec<String>>,
    /// Arguments taken out of the framework, with their relations, before anything else.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remove: Option<Vec<String>>,
    /// Arguments for which the statistics are repeated over the patterns where they are active.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = json!(["T1"]))]
    pub condition_on: Option<Vec<String>>,
}

/// Mean and population standard deviation of σ(o₁) − σ(o₂) (options in framework order).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Difference {
    pub mean: f64,
    pub std: f64,
}

/// The statistics restricted to the patterns where one argument is (effectively) active.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ConditionStatistics {
    /// Patterns where the argument is active.
    pub patterns: u64,
    /// Patterns per selected option, and `tie`.
    pub outcomes: BTreeMap<String, u64>,
    /// The same as percentages (0-100) of `patterns`; all 0 when `patterns` is 0.
    pub percent: BTreeMap<String, f64>,
    /// Two-option frameworks with at least one pattern only; null otherwise.
    #[schema(required = true)]
    pub difference: Option<Difference>,
}

/// Response of the combination analysis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CombinationsResponse {
    /// Patterns evaluated: 2^|varied|.
    pub patterns: u64,
    /// The enumerated free arguments.
    pub varied: Vec<String>,
    /// Free arguments not enumerated because they have no path to an option (after `remove`).
    pub ignored: Vec<String>,
    /// Patterns per selected option, and `tie` (a tie whatever the tie policy).
    pub outcomes: BTreeMap<String, u64>,
    /// The same as percentages (0-100).
    pub percent: BTreeMap<String, f64>,
    /// σ(o₁) − σ(o₂) over the patterns, for two-option frameworks; null otherwise.
    #[schema(required = true)]
    pub difference: Option<Difference>,
    /// Per `condition_on` argument: the statistics over the patterns where it is active.
    pub conditions: BTreeMap<String, ConditionStatistics>,
}

/// Body of `POST /v1/sessions/{id}/analysis/sweep`: a grid for one argument's base score, plus the
/// combination fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"argument": "CG4", "from": 0.0, "to": 1.0, "step": 0.25, "vary": ["T2", "T3", "CG1", "CR1"], "condition_on": ["T3"]}))]
pub struct SweepRequest {
    /// The argument whose base score runs over the grid (not an option).
    #[schema(example = "T1")]
    pub argument: String,
    /// First grid value, in [0, 1].
    #[schema(example = 0.0)]
    pub from: f64,
    /// Last grid value (included within 1e-9), in [0, 1], at least `from`.
    #[schema(example = 1.0)]
    pub to: f64,
    /// Grid spacing, greater than 0; at most 1001 points.
    #[schema(example = 0.05)]
    pub step: f64,
    /// As in the combination analysis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vary: Option<Vec<String>>,
    /// As in the combination analysis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remove: Option<Vec<String>>,
    /// As in the combination analysis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub condition_on: Option<Vec<String>>,
}

impl SweepRequest {
    /// The combination fields of the request.
    pub fn combinations(&self) -> CombinationsRequest {
        CombinationsRequest {
            vary: self.vary.clone(),
            remove: self.remove.clone(),
            condition_on: self.condition_on.clone(),
        }
    }
}

/// One grid point of a sweep: the base score and the combination analysis at it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SweepPoint {
    pub base_score: f64,
    #[serde(flatten)]
    pub result: CombinationsResponse,
}

/// Response of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SweepResponse {
    pub argument: String,
    /// One per grid value `from + k·step`, in increasing order.
    pub points: Vec<SweepPoint>,
}

/// Refusal thresholds that keep one request from tying up the server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AnalysisLimits {
    /// Most patterns (2^|varied|) one combination analysis (or one sweep point) may enumerate.
    pub max_patterns: u64,
    /// Most grid points of a sweep.
    pub max_points: usize,
    /// Most patterns a whole sweep may enumerate (points × patterns), so a large grid over a large
    /// framework is refused up front instead of tying up the server for minutes.
    pub max_sweep_patterns: u64,
}

/// A sweep may enumerate this many times the per-analysis pattern limit in total.
pub const SWEEP_PATTERN_FACTOR: u64 = 16;

impl AnalysisLimits {
    /// Limits for a server whose per-analysis pattern limit is `max_patterns`.
    pub fn new(max_patterns: u64, max_points: usize) -> Self {
        Self {
            max_patterns,
            max_points,
            max_sweep_patterns: max_patterns.saturating_mul(SWEEP_PATTERN_FACTOR),
        }
    }
}

impl Default for AnalysisLimits {
    fn default() -> Self {
        Self::new(1 << 24, 1001)
    }
}

/// A validated combination request.
struct Prepared {
    enumeration: Enumeration,
    patterns: u64,
    varied: Vec<String>,
    ignored: Vec<String>,
    conditions: Vec<String>,
}

/// Looks up each id of `ids` (the request field `field`), refusing unknown and repeated ones.
fn indices(framework: &MupFramework, ids: &[String], field: &str) -> Result<Vec<usize>, Rejection> {
    let mut out = Vec::with_capacity(ids.len());
    for (i, id) in ids.iter().enumerate() {
        let at = format!("{field}[{i}]");
        let a = framework.qbaf().index_of(id).ok_or_else(|| {
            Rejection::new(
                RejectKind::UnknownArgument,
                format!("{at}: {id:?} is not an argument of the framework"),
            )
            .with_field(&at)
            .with_argument(id)
        })?;
        if out.contains(&a) {
            return Err(
                Rejection::invalid(&at, format!("{at}: {id:?} is listed twice")).with_argument(id),
            );
        }
        out.push(a);
    }
    Ok(out)
}

fn prepare(
    framework: &MupFramework,
    req: &CombinationsRequest,
    limits: &AnalysisLimits,
) -> Result<Prepared, Rejection> {
    let q = framework.qbaf();
    if framework.option_ids().contains(&TIE) {
        return Err(Rejection::new(
            RejectKind::InvalidValue,
            format!(
                "the framework has an option named {TIE:?}, which collides with the tie count; \
                 rename the option to analyse this framework"
            ),
        )
        .with_argument(TIE));
    }
    let mut removed = vec![false; q.len()];
    let remove = indices(
        framework,
        req.remove.as_deref().unwrap_or_default(),
        "remove",
    )?;
    for (i, &a) in remove.iter().enumerate() {
        if framework.is_option(a) {
            return Err(Rejection::invalid(
                format!("remove[{i}]"),
                format!("{} is an option; options cannot be removed", q.id(a)),
            )
            .with_argument(q.id(a).as_str()));
        }
        removed[a] = true;
    }
    let requested = match &req.vary {
        None => None,
        Some(ids) => {
            let vary = indices(framework, ids, "vary")?;
            for (i, &a) in vary.iter().enumerate() {
                let why = if framework.is_option(a) {
                    "an option (options are always active)"
                } else if framework.is_derived(a) {
                    "derived (any_supporter): it follows its supporters in each pattern"
                } else {
                    continue;
                };
                return Err(Rejection::invalid(
                    format!("vary[{i}]"),
                    format!("{} cannot be varied: it is {why}", q.id(a)),
                )
                .with_argument(q.id(a).as_str()));
            }
            Some(vary)
        }
    };
    let conditions = indices(
        framework,
        req.condition_on.as_deref().unwrap_or_default(),
        "condition_on",
    )?;
    let (free, ignored) = analysis::split_free(framework, &removed, requested.as_deref());
    let names = |v: &[usize]| -> Vec<String> { v.iter().map(|&a| q.id(a).to_string()).collect() };
    let patterns = u32::try_from(free.len())
        .ok()
        .and_then(|n| 1u64.checked_shl(n))
        .filter(|&p| p <= limits.max_patterns && free.len() < 64);
    let Some(patterns) = patterns else {
        return Err(Rejection {
            arguments: Some(names(&free)),
            ..Rejection::new(RejectKind::TooManyPatterns, format!(
                    "varying {} arguments gives 2^{} patterns, more than the limit of {}; vary fewer arguments",
                    free.len(),
                    free.len(),
                    limits.max_patterns
                ),
            )
            .with_field("vary")
        });
    };
    Ok(Prepared {
        varied: names(&free),
        ignored: names(&ignored),
        conditions: names(&conditions),
        patterns,
        enumeration: Enumeration {
            free,
            removed,
            conditions,
        },
    })
}

/// Outcome counts keyed by option id and `tie`, and the same as percentages.
type Counts = (BTreeMap<String, u64>, BTreeMap<String, f64>);

fn counts(framework: &MupFramework, t: &Tally) -> Counts {
    let keys = framework.option_ids().into_iter().chain([TIE]);
    let outcomes: BTreeMap<String, u64> = keys
        .zip(&t.counts)
        .map(|(k, &c)| (k.to_string(), c))
        .collect();
    let percent = outcomes
        .iter()
        .map(|(k, &c)| {
            let p = if t.patterns == 0 {
                0.0
            } else {
                c as f64 * 100.0 / t.patterns as f64
            };
            (k.clone(), p)
        })
        .collect();
    (outcomes, percent)
}

fn difference(outcome: &Outcome, t: &Tally) -> Option<Difference> {
    if !outcome.two_options {
        return None;
    }
    Some(Difference {
        mean: t.mean()?,
        std: t.std()?,
    })
}

fn response(framework: &MupFramework, p: &Prepared, outcome: &Outcome) -> CombinationsResponse {
    let (outcomes, percent) = counts(framework, &outcome.all);
    let conditions = p
        .conditions
        .iter()
        .zip(&outcome.conditions)
        .map(|(id, t)| {
            let (outcomes, percent) = counts(framework, t);
            let stats = ConditionStatistics {
                patterns: t.patterns,
                outcomes,
                percent,
                difference: difference(outcome, t),
            };
            (id.clone(), stats)
        })
        .collect();
    CombinationsResponse {
        patterns: outcome.all.patterns,
        varied: p.varied.clone(),
        ignored: p.ignored.clone(),
        outcomes,
        percent,
        difference: difference(outcome, &outcome.all),
        conditions,
    }
}

/// The combination analysis of a session's `state` (SPEC §7). Arguments outside `vary` keep the
/// session's activation and base score; arguments both in `vary` and `remove` are removed. Invalid requests are 422 problems naming the field and
/// argument.
pub fn combinations(
    framework: &MupFramework,
    state: &State,
    req: &CombinationsRequest,
    limits: &AnalysisLimits,
) -> Result<CombinationsResponse, Rejection> {
    combinations_with_progress(framework, state, req, limits, &())
}

/// [`combinations`], reporting progress (the CLI's progress bar).
pub fn combinations_with_progress(
    framework: &MupFramework,
    state: &State,
    req: &CombinationsRequest,
    limits: &AnalysisLimits,
    progress: &dyn Progress,
) -> Result<CombinationsResponse, Rejection> {
    let p = prepare(framework, req, limits)?;
    progress.start(p.patterns);
    let outcome = analysis::enumerate(framework, state, &p.enumeration, progress);
    Ok(response(framework, &p, &outcome))
}

/// The combination analysis repeated over a grid of one argument's base score (SPEC §7).
pub fn sweep(
    framework: &MupFramework,
    state: &State,
    req: &SweepRequest,
    limits: &AnalysisLimits,
) -> Result<SweepResponse, Rejection> {
    sweep_with_progress(framework, state, req, limits, &())
}

/// [`sweep`], reporting progress over all grid points.
pub fn sweep_with_progress(
    framework: &MupFramework,
    state: &State,
    req: &SweepRequest,
    limits: &AnalysisLimits,
    progress: &dyn Progress,
) -> Result<SweepResponse, Rejection> {
    let q = framework.qbaf();
    let a = q.index_of(&req.argument).ok_or_else(|| {
        Rejection::new(
            RejectKind::UnknownArgument,
            format!(
                "argument: {:?} is not an argument of the framework",
                req.argument
            ),
        )
        .with_field("argument")
        .with_argument(&req.argument)
    })?;
    if framework.is_option(a) {
        return Err(Rejection::invalid(
            "argument",
            format!(
                "{} is an option; option base scores stay equal for fairness (SPEC §3)",
                req.argument
            ),
        )
        .with_argument(&req.argument));
    }
    let grid = analysis::grid(req.from, req.to, req.step, limits.max_points)
        .map_err(|e| Rejection::invalid(e.field(), e.to_string()))?;
    let p = prepare(framework, &req.combinations(), limits)?;
    if p.enumeration.removed[a] {
        return Err(Rejection::invalid(
            "argument",
            format!(
                "{} is in `remove`; its base score has no effect",
                req.argument
            ),
        )
        .with_argument(&req.argument));
    }
    let total = p.patterns.saturating_mul(grid.len() as u64);
    if total > limits.max_sweep_patterns {
        return Err(Rejection::new(RejectKind::TooManyPatterns, format!(
                "{} points × {} patterns = {total} patterns exceed this server's sweep limit of {}; \
                 use a coarser step, fewer varied arguments or a narrower range",
                grid.len(),
                p.patterns,
                limits.max_sweep_patterns
            ),
        )
        .with_field("step"));
    }
    progress.start(total);
    let mut point_state = state.clone();
    let points = grid
        .into_iter()
        .map(|base_score| {
            if let Some(b) = point_state.base.get_mut(a) {
                *b = base_score;
            }
            let outcome = analysis::enumerate(framework, &point_state, &p.enumeration, progress);
            SweepPoint {
                base_score,
                result: response(framework, &p, &outcome),
            }
        })
        .collect();
    Ok(SweepResponse {
        argument: req.argument.clone(),
        points,
    })
}

/// One group's per-point statistics, as the plot needs them.
struct GroupPoint {
    patterns: u64,
    outcomes: Vec<u64>,
    difference: Option<(f64, f64)>,
}

impl GroupPoint {
    fn of(
        keys: &[&str],
        patterns: u64,
        outcomes: &BTreeMap<String, u64>,
        d: Option<Difference>,
    ) -> Self {
        Self {
            patterns,
            outcomes: keys
                .iter()
                .map(|k| outcomes.get(*k).copied().unwrap_or(0))
                .collect(),
            difference: d.map(|d| (d.mean, d.std)),
        }
    }

    /// The patterns in `self` but not in `part` (a condition's complement): counts subtract, and
    /// the mean and variance follow from the first two moments.
    fn minus(&self, part: &GroupPoint) -> GroupPoint {
        let patterns = self.patterns - part.patterns;
        let outcomes = self
            .outcomes
            .iter()
            .zip(&part.outcomes)
            .map(|(a, b)| a - b)
            .collect();
        let difference = match (self.difference, part.difference) {
            _ if patterns == 0 => None,
            (Some((m, s)), None) => Some((m, s)),
            (Some((m, s)), Some((mc, sc))) => {
                let (n, nc, ni) = (self.patterns as f64, part.patterns as f64, patterns as f64);
                let mean = (n * m - nc * mc) / ni;
                let second = (n * (s * s + m * m) - nc * (sc * sc + mc * mc)) / ni;
                Some((mean, (second - mean * mean).max(0.0).sqrt()))
            }
            (None, _) => None,
        };
        GroupPoint {
            patterns,
            outcomes,
            difference,
        }
    }
}

impl GroupPoint {
    /// Percentage of outcome `k` (0 for an empty group).
    fn percent(&self, k: usize) -> f64 {
        match self.patterns {
            0 => 0.0,
            n => self.outcomes[k] as f64 * 100.0 / n as f64,
        }
    }
}

impl CombinationsResponse {
    /// The plots' groups: every pattern, then for each condition the patterns with it active and
    /// inactive. `keys`: the outcomes in plot order.
    fn groups(&self, keys: &[&str]) -> Vec<(String, GroupPoint)> {
        let all = GroupPoint::of(keys, self.patterns, &self.outcomes, self.difference);
        let mut groups = Vec::with_capacity(1 + 2 * self.conditions.len());
        for (c, s) in &self.conditions {
            let with = GroupPoint::of(keys, s.patterns, &s.outcomes, s.difference);
            let without = all.minus(&with);
            groups.push((format!("{c} active"), with));
            groups.push((format!("{c} inactive"), without));
        }
        groups.insert(0, ("all patterns".to_string(), all));
        groups
    }

    /// Table 1 of the paper for this analysis of `framework`, drawn: per group the band
    /// (mean ± std of σ(o₁) − σ(o₂)) and the outcome percentages as a stacked bar.
    pub fn plot(&self, framework: &MupFramework) -> analysis::plot::CombinationPlot {
        let names = PlotNames::of(framework);
        let keys = names.keys();
        let groups = self
            .groups(&keys)
            .into_iter()
            .map(|(label, g)| analysis::plot::CombinationGroup {
                label,
                patterns: g.patterns,
                difference: g.difference,
                percent: (0..keys.len()).map(|k| g.percent(k)).collect(),
            })
            .collect();
        analysis::plot::CombinationPlot {
            difference: names.difference,
            outcomes: names.outcomes,
            groups,
        }
    }
}

/// The framework's options as the plots name them.
struct PlotNames<'a> {
    ids: Vec<&'a str>,
    outcomes: Vec<analysis::plot::Named>,
    difference: Option<(analysis::plot::Named, analysis::plot::Named)>,
}

impl<'a> PlotNames<'a> {
    fn of(framework: &'a MupFramework) -> Self {
        let options: Vec<analysis::plot::Named> = framework
            .options()
            .iter()
            .map(|&o| named(framework, o))
            .collect();
        let difference = match options.as_slice() {
            [o1, o2] => Some((o1.clone(), o2.clone())),
            _ => None,
        };
        Self {
            ids: framework.option_ids(),
            outcomes: options
                .into_iter()
                .chain([analysis::plot::Named::new(TIE, None)])
                .collect(),
            difference,
        }
    }

    /// Outcome keys in plot order: the options, then `tie`.
    fn keys(&self) -> Vec<&'a str> {
        self.ids.iter().copied().chain([TIE]).collect()
    }
}

fn named(framework: &MupFramework, i: usize) -> analysis::plot::Named {
    analysis::plot::Named::new(
        framework.qbaf().id(i).as_str(),
        framework.info(i).label.as_deref(),
    )
}

impl SweepResponse {
    /// The paper's sensitivity figure for this sweep of `framework`: every pattern, then for each
    /// condition the patterns with it active and inactive. Options and the swept argument are
    /// named by their labels.
    pub fn plot(&self, framework: &MupFramework) -> analysis::plot::SweepPlot {
        let names = PlotNames::of(framework);
        let keys = names.keys();
        // Every point has the same conditions, so the same groups in the same order.
        let mut groups: Vec<(String, Vec<GroupPoint>)> = Vec::new();
        for p in &self.points {
            for (i, (label, g)) in p.result.groups(&keys).into_iter().enumerate() {
                match groups.get_mut(i) {
                    Some((_, points)) => points.push(g),
                    None => groups.push((label, vec![g])),
                }
            }
        }
        let groups = groups
            .into_iter()
            .map(|(label, points)| analysis::plot::PlotGroup {
                label,
                difference: points.iter().map(|g| g.difference).collect(),
                percent: (0..keys.len())
                    .map(|k| points.iter().map(|g| g.percent(k)).collect())
                    .collect(),
            })
            .collect();
        let argument = match framework.qbaf().index_of(&self.argument) {
            Some(a) => named(framework, a),
            None => analysis::plot::Named::new(&self.argument, None),
        };
        analysis::plot::SweepPlot {
            argument,
            difference: names.difference,
            x: self.points.iter().map(|p| p.base_score).collect(),
            outcomes: names.outcomes,
            groups,
        }
    }
}
