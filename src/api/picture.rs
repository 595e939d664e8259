//! Pictures of evaluated frameworks (`graph.svg`, `graph.dot`, `POST /v1/evaluate` with an image
//! `Accept`): the [`Picture`] description built from what the decision and explain paths already
//! compute, then drawn by the pure `picture` module.

use std::collections::HashMap;

use crate::explain::cost as units;
use crate::explain::{self, ExplainOptions, Method, explain_decision, text};
use crate::mup::{Decision, Evaluation, MupFramework, State};
use crate::picture::svg::MAX_SVG_BYTES;
use crate::picture::{self, Contributions, Edge, FOCUS_NODES, Node, Picture};
use crate::qbaf::Qbaf;

use super::evaluate::Parsed;
use crate::app::rejection::{RejectKind, Rejection};

/// The two drawings of a picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `image/svg+xml`.
    Svg,
    /// Graphviz DOT, `text/vnd.graphviz`.
    Dot,
}

impl Format {
    pub fn content_type(self) -> &'static str {
        match self {
            Format::Svg => "image/svg+xml",
            Format::Dot => "text/vnd.graphviz",
        }
    }

    /// The whole drawing of `picture`, uncapped (benchmarks, tests; the service draws through
    /// [`Format::draw`]).
    pub fn render(self, picture: &Picture) -> String {
        match self {
            Format::Svg => picture::svg::render(picture),
            Format::Dot => picture::dot::render(picture),
        }
    }

    /// The drawing of `picture`: what a reader needs by default ([`Picture::focused`]: the
    /// options and the active arguments with a path to one, at most [`FOCUS_NODES`] of them, and
    /// a note saying what was left out), everything with `all`; an SVG larger than
    /// [`MAX_SVG_BYTES`] is refused (the writer stops at the cap), naming `all` and the limit.
    pub fn draw(self, picture: &Picture, all: bool) -> Result<String, Rejection> {
        let focused;
        let drawn = if all {
            picture
        } else {
            focused = picture.focused(FOCUS_NODES);
            &focused
        };
        match self {
            Format::Svg => picture::svg::render_capped(drawn, MAX_SVG_BYTES).map_err(|e| {
                Rejection::new(
                    RejectKind::LimitExceeded,
                    format!(
                        "the whole picture is larger than the server's limit of {} bytes for an \
                         SVG: ask without all=true for the focused picture (the active \
                         arguments with paths to the options)",
                        e.max
                    ),
                )
                .with_field("all")
                .with_limit("max_svg_bytes", e.max as u64)
            }),
            Format::Dot => Ok(picture::dot::render(drawn)),
        }
    }
}

/// What drawing a framework of `arguments` and `relations` costs (`all` as for
/// [`Format::draw`]): the whole drawing is linear in its size; a focused one walks the
/// framework once and draws at most [`FOCUS_NODES`] arguments with the relations among them.
pub fn drawing_cost(arguments: usize, relations: usize, all: bool) -> units::Cost {
    let whole = || units::pass(arguments, relations);
    if all {
        whole().plus(units::picture(arguments, relations))
    } else {
        let edges = relations.min(FOCUS_NODES * FOCUS_NODES);
        whole()
            .times(4)
            .plus(units::picture(arguments.min(FOCUS_NODES), edges))
    }
}

/// Frameworks with more relations than this are drawn without contribution colouring: their
/// explanation (sampled Shapley values over every relation) would take longer than a picture
/// should; `GET /v1/sessions/{id}/decision?explain=true` still computes it.
pub const PICTURE_RAE_RELATIONS: usize = 1_000;

/// Why a framework of `relations` relations is drawn without contributions, if it is.
pub fn too_many_relations(relations: usize) -> Option<String> {
    (relations > PICTURE_RAE_RELATIONS).then(|| {
        format!(
            "{relations} relations are more than the {PICTURE_RAE_RELATIONS} a picture explains \
             (the decision's explain=true gives the numbers)"
        )
    })
}

/// What the edges are coloured by: an explanation, or the reason there is none.
pub type Rae<'a> = Result<&'a explain::Explanation, String>;

/// The picture of a MUP-QBAF `framework` in `state` as `evaluation` found it, with the decision
/// as recorded (`decision`) and the explanation of its options when there is one.
pub fn framework_picture(
    title: &str,
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    decision: &Decision,
    rae: Rae<'_>,
) -> Picture {
    let qbaf = framework.qbaf();
    let labels: Vec<Option<String>> = (0..qbaf.len())
        .map(|i| framework.info(i).label.clone())
        .collect();
    let summary = match rae {
        Ok(e) => e.summary.clone(),
        Err(_) => plain_summary(framework, evaluation),
    };
    let parts = Parts {
        qbaf,
        labels: &labels,
        options: framework.options(),
        base: &state.base,
        active: &evaluation.active,
        strengths: &evaluation.strengths,
    };
    parts.picture(title, decision.selected.clone(), summary, rae)
}

/// A decision's summary sentence without an explanation's ranked relations (for a picture or
/// a list drawn without one).
pub fn plain_summary(framework: &MupFramework, evaluation: &Evaluation) -> String {
    let qbaf = framework.qbaf();
    let names = |a: usize| {
        framework
            .info(a)
            .label
            .clone()
            .unwrap_or_else(|| qbaf.id(a).to_string())
    };
    text::decision_summary(
        &names,
        framework.options(),
        &evaluation.strengths,
        &evaluation.selection,
        &[],
    )
}

/// A framework's arguments as evaluated, by argument index.
struct Parts<'a> {
    qbaf: &'a Qbaf,
    labels: &'a [Option<String>],
    options: &'a [usize],
    base: &'a [f64],
    active: &'a [bool],
    strengths: &'a [f64],
}

impl Parts<'_> {
    fn picture(
        &self,
        title: &str,
        selected: Option<String>,
        summary: String,
        rae: Rae<'_>,
    ) -> Picture {
        let q = self.qbaf;
        let nodes = (0..q.len())
            .map(|i| Node {
                id: q.id(i).to_string(),
                label: self.labels.get(i).cloned().flatten(),
                base_score: self.base[i],
                strength: self.active[i].then(|| self.strengths[i]),
                active: self.active[i],
                option: self.options.contains(&i),
            })
            .collect();
        let (contributions, by_pair) = match (rae, &selected) {
            (Err(why), _) => (Contributions::Missing(why), HashMap::new()),
            (Ok(_), None) => (
                Contributions::Missing("no option is selected (a tie)".into()),
                HashMap::new(),
            ),
            (Ok(e), Some(sel)) => {
                let method = match e.method {
                    Method::Exact => "exact Shapley values".to_string(),
                    Method::Sampled => format!("sampled, {} permutations", e.samples),
                };
                let by_pair: HashMap<(&str, &str), f64> = e
                    .relations
                    .iter()
                    .filter_map(|r| {
                        Some(((r.from.as_str(), r.to.as_str()), *r.contributions.get(sel)?))
                    })
                    .collect();
                (
                    Contributions::Shown {
                        topic: sel.clone(),
                        method,
                    },
                    by_pair,
                )
            }
        };
        let edges = q
            .relations()
            .iter()
            .map(|r| {
                let (from, to) = (q.id(r.from).as_str(), q.id(r.to).as_str());
                Edge {
                    kind: r.kind,
                    from: from.to_string(),
                    to: to.to_string(),
                    contribution: by_pair.get(&(from, to)).copied(),
                }
            })
            .collect();
        Picture {
            title: title.to_string(),
            nodes,
            edges,
            selected,
            summary,
            contributions,
            note: None,
        }
    }
}

/// The picture of a `POST /v1/evaluate` request: with options, its MUP-QBAF decision and (when
/// `rae` is `Ok`) the explanation of its options; without, its strengths alone. `rae` is the
/// reason to skip the explanation, when there is one.
pub fn evaluate_picture(
    parsed: &Parsed,
    title: &str,
    rae: Result<(), String>,
) -> Result<Picture, Rejection> {
    let labels: Vec<Option<String>> = parsed.info.iter().map(|i| i.label.clone()).collect();
    match &parsed.mup {
        Some((framework, state)) => {
            let evaluation = framework.evaluate(state);
            let skip = rae.and_then(|()| {
                too_many_relations(framework.qbaf().relations().len()).map_or(Ok(()), Err)
            });
            let explanation = skip.map(|()| {
                let opts = ExplainOptions {
                    counterfactuals: false,
                    ..parsed.explain.clone()
                };
                explain_decision(framework, state, &evaluation, framework.options(), &opts)
            });
            Ok(framework_picture(
                title,
                framework,
                state,
                &evaluation,
                &evaluation.decision,
                explanation.as_ref().map_err(Clone::clone),
            ))
        }
        None => {
            let q = &parsed.qbaf;
            let solution = crate::qbaf::Topology::new(q).solve(
                parsed.semantics,
                q.base_scores(),
                None,
                &parsed.solver,
            );
            let active = vec![true; q.len()];
            let parts = Parts {
                qbaf: q,
                labels: &labels,
                options: &[],
                base: q.base_scores(),
                active: &active,
                strengths: &solution.strengths,
            };
            let summary = if solution.converged {
                String::new()
            } else {
                format!(
                    "The cyclic solver stopped after {} steps without converging; strengths are its last state",
                    solution.iterations
                )
            };
            Ok(parts.picture(
                title,
                None,
                summary,
                Err("the request names no options, so there is no decision to explain".into()),
            ))
        }
    }
}
