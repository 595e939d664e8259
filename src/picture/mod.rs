//! Pictures of an evaluated framework (issue 12): a layered drawing with the options at the bottom
//! and their attackers and supporters above them, as the paper draws its frameworks, as SVG
//! ([`svg`]) and as Graphviz DOT ([`dot`]).
//!
//! The input is a plain description of the framework as evaluated ([`Picture`]), built by the
//! service layer from what it already computes; this module only lays it out ([`layout`]) and
//! writes text. The same picture always gives the same bytes: nodes and edges are drawn in input
//! order, numbers are printed with fixed decimals.

pub mod dot;
pub mod layout;
pub mod svg;

use crate::qbaf::RelationKind;

/// An argument as evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub id: String,
    pub label: Option<String>,
    /// τ.
    pub base_score: f64,
    /// σ; `None` when the argument is inactive.
    pub strength: Option<f64>,
    pub active: bool,
    pub option: bool,
}

/// A relation, with its RAE contribution towards the selected option when one was computed.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
    /// Shapley value of the relation for σ(selected): positive = towards the selected option.
    pub contribution: Option<f64>,
}

/// Whether the edges are coloured by their contributions.
#[derive(Clone, Debug, PartialEq)]
pub enum Contributions {
    /// Contributions to σ(`topic`), computed by `method` (e.g. "exact Shapley values").
    Shown { topic: String, method: String },
    /// Not drawn, and why (said in the picture's description).
    Missing(String),
}

/// A framework as evaluated: what a picture shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// The picture's title (e.g. the framework's name).
    pub title: String,
    /// Every argument, options included, in framework order.
    pub nodes: Vec<Node>,
    /// Every relation, in framework order.
    pub edges: Vec<Edge>,
    /// The selected option's id (none on a reported tie or without options).
    pub selected: Option<String>,
    /// The decision in words, for the text alternative.
    pub summary: String,
    pub contributions: Contributions,
    /// What the picture leaves out, in words (e.g. "18 inactive reasons are not drawn"), set by
    /// [`Picture::focused`]; shown under the legend and in the text alternative.
    pub note: Option<String>,
}

/// Drawn nodes of a focused picture at most: beyond it only the most influential relations are
/// drawn (a tablet shows about this many boxes legibly when scrolled).
pub const FOCUS_NODES: usize = 60;

impl Picture {
    /// The picture a reader needs: the options and the active arguments with a path to one
    /// through active arguments, with the relations between them; the rest is summarised in
    /// [`Picture::note`]. When that is still more than `max_nodes` nodes, only the relations
    /// with the largest contributions (|Shapley value|; relations into an option first when
    /// there are none) are kept, with the nodes they join, until `max_nodes` are drawn.
    pub fn focused(&self, max_nodes: usize) -> Picture {
        let n = self.nodes.len();
        let ends = self.edge_ends();
        // Active arguments reaching an option through active arguments, backwards from them.
        let mut parents: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(f, t) in ends.iter().flatten() {
            parents[t].push(f);
        }
        let mut keep = vec![false; n];
        // Without options (a plain QBAF) the sinks play their part, as in the layout.
        let mut stack: Vec<usize> = (0..n).filter(|&v| self.nodes[v].option).collect();
        if stack.is_empty() {
            let mut has_out = vec![false; n];
            for &(f, _) in ends.iter().flatten() {
                has_out[f] = true;
            }
            stack = (0..n)
                .filter(|&v| !has_out[v] && self.nodes[v].active)
                .collect();
        }
        for &v in &stack {
            keep[v] = true;
        }
        while let Some(v) = stack.pop() {
            for &u in &parents[v] {
                if !keep[u] && self.nodes[u].active {
                    keep[u] = true;
                    stack.push(u);
                }
            }
        }
        let inactive = (0..n)
            .filter(|&v| !keep[v] && !self.nodes[v].active)
            .count();
        let unreaching = (0..n).filter(|&v| !keep[v] && self.nodes[v].active).count();
        let mut edges: Vec<usize> = (0..self.edges.len())
            .filter(|&e| ends[e].is_some_and(|(f, t)| keep[f] && keep[t]))
            .collect();
        let kept_relations = edges.len();
        let mut limited = None;
        if keep.iter().filter(|&&k| k).count() > max_nodes {
            let into_option = |e: usize| ends[e].is_some_and(|(_, t)| self.nodes[t].option);
            let weight = |e: usize| self.edges[e].contribution.map_or(0.0, f64::abs);
            edges.sort_by(|&a, &b| {
                weight(b)
                    .total_cmp(&weight(a))
                    .then(into_option(b).cmp(&into_option(a)))
                    .then(a.cmp(&b))
            });
            let mut drawn: Vec<bool> = (0..n).map(|v| self.nodes[v].option && keep[v]).collect();
            let mut count = drawn.iter().filter(|&&d| d).count();
            let mut chosen = Vec::new();
            for e in edges {
                let Some((f, t)) = ends[e] else { continue };
                let new = usize::from(!drawn[f]) + usize::from(!drawn[t] && t != f);
                if count + new > max_nodes {
                    continue;
                }
                drawn[f] = true;
                drawn[t] = true;
                count += new;
                chosen.push(e);
            }
            chosen.sort_unstable();
            limited = Some(chosen.len());
            keep = drawn;
            edges = chosen;
        }
        let mut words = Vec::new();
        if inactive > 0 {
            words.push(format!(
                "{inactive} inactive {} not drawn",
                if inactive == 1 {
                    "reason is"
                } else {
                    "reasons are"
                }
            ));
        }
        if unreaching > 0 {
            words.push(format!(
                "{unreaching} active {} no path to an option",
                if unreaching == 1 {
                    "argument with"
                } else {
                    "arguments with"
                }
            ));
        }
        if let Some(k) = limited {
            words.push(format!(
                "only the {k} most influential of {kept_relations} relations are drawn"
            ));
        }
        let note = (!words.is_empty()).then(|| {
            let mut t = words.join("; ");
            if let Some(first) = t.get(..1) {
                t = first.to_uppercase() + &t[1..];
            }
            t + "."
        });
        Picture {
            title: self.title.clone(),
            nodes: (0..n)
                .filter(|&v| keep[v])
                .map(|v| self.nodes[v].clone())
                .collect(),
            edges: edges.iter().map(|&e| self.edges[e].clone()).collect(),
            selected: self.selected.clone(),
            summary: self.summary.clone(),
            contributions: self.contributions.clone(),
            note,
        }
    }

    /// A node's name for people: its label when it has one, else its id.
    pub fn name_of<'a>(&'a self, id: &'a str) -> &'a str {
        self.nodes
            .iter()
            .find(|n| n.id == id)
            .and_then(|n| n.label.as_deref())
            .unwrap_or(id)
    }

    /// Index of each edge's ends (`None` for an edge naming an unknown argument).
    pub fn edge_ends(&self) -> Vec<Option<(usize, usize)>> {
        let index: std::collections::HashMap<&str, usize> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.id.as_str(), i))
            .collect();
        self.edges
            .iter()
            .map(|e| Some((*index.get(e.from.as_str())?, *index.get(e.to.as_str())?)))
            .collect()
    }

    /// Lays the picture out: options in the bottom layer (every node that has no relation out
    /// of it when there are none, e.g. a QBAF without options), ties broken by id.
    pub fn layout(&self, params: &layout::Params) -> (layout::Layout, Vec<Option<usize>>) {
        let ends = self.edge_ends();
        let edges: Vec<(usize, usize)> = ends.iter().flatten().copied().collect();
        let mut edge_of = Vec::with_capacity(ends.len());
        let mut k = 0;
        for e in &ends {
            edge_of.push(e.map(|_| {
                k += 1;
                k - 1
            }));
        }
        let mut targets: Vec<bool> = self.nodes.iter().map(|n| n.option).collect();
        if !targets.iter().any(|&t| t) {
            let mut has_out = vec![false; self.nodes.len()];
            for &(f, _) in &edges {
                has_out[f] = true;
            }
            targets = has_out.iter().map(|&o| !o).collect();
        }
        let mut by_id: Vec<usize> = (0..self.nodes.len()).collect();
        by_id.sort_by(|&a, &b| self.nodes[a].id.cmp(&self.nodes[b].id));
        let mut keys = vec![0; self.nodes.len()];
        for (rank, &v) in by_id.iter().enumerate() {
            keys[v] = rank;
        }
        let g = layout::Graph {
            n: self.nodes.len(),
            edges: &edges,
            targets: &targets,
            keys: &keys,
        };
        (layout::layout(&g, params), edge_of)
    }

    /// The text alternative: the decision, the sizes, and what the edge colours mean.
    pub fn description(&self) -> String {
        let active = self.nodes.iter().filter(|n| n.active).count();
        let ends = self.edge_ends();
        let active_edges = ends
            .iter()
            .flatten()
            .filter(|&&(f, t)| self.nodes[f].active && self.nodes[t].active)
            .count();
        let mut s = self.summary.trim().to_string();
        if !s.is_empty() && !s.ends_with('.') {
            s.push('.');
        }
        if !s.is_empty() {
            s.push(' ');
        }
        s.push_str(&format!(
            "{active} of {} arguments are active, with {active_edges} of {} relations between them.",
            self.nodes.len(),
            self.edges.len()
        ));
        if let Some(note) = &self.note {
            s.push(' ');
            s.push_str(note);
        }
        match &self.contributions {
            Contributions::Shown { topic, method } => s.push_str(&format!(
                " Edge colour and width show each relation's contribution to the strength of \
                 {topic} ({method}): blue towards it, red against it."
            )),
            Contributions::Missing(why) => {
                s.push_str(&format!(" Edges are not coloured by contribution: {why}."))
            }
        }
        s
    }
}

/// `x` with `decimals` decimals, never `-0`.
pub fn num(x: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, x);
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Text without the characters XML 1.0 cannot hold (controls other than tab, newline and
/// carriage return, which become spaces).
pub fn clean(text: &str) -> String {
    text.chars()
        .filter_map(|c| match c {
            '\t' | '\n' | '\r' => Some(' '),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => None,
            c => Some(c),
        })
        .collect()
}

/// Words of `text` in at most `lines` lines of at most `width` characters; a word longer than a
/// line is cut, and a text that does not fit ends with an ellipsis.
pub fn wrap(text: &str, width: usize, lines: usize) -> Vec<String> {
    let width = width.max(2);
    let mut out: Vec<String> = Vec::new();
    let mut current = String::new();
    let mut truncated = false;
    let words = text.split_whitespace();
    'words: for word in words {
        let mut word: Vec<char> = word.chars().collect();
        loop {
            let len = current.chars().count();
            let need = if len == 0 {
                word.len()
            } else {
                len + 1 + word.len()
            };
            if need <= width {
                if len > 0 {
                    current.push(' ');
                }
                current.extend(word.iter());
                break;
            }
            if len == 0 {
                // A word longer than a line: cut it.
                current.extend(word.drain(..width));
            }
            out.push(std::mem::take(&mut current));
            if out.len() == lines {
                truncated = true;
                break 'words;
            }
        }
    }
    if !truncated && !current.is_empty() {
        if out.len() < lines {
            out.push(current);
        } else {
            truncated = true;
        }
    }
    if truncated && let Some(last) = out.last_mut() {
        let mut chars: Vec<char> = last.chars().collect();
        chars.truncate(width - 1);
        while chars.last() == Some(&' ') {
            chars.pop();
        }
        *last = chars.into_iter().collect::<String>() + "…";
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_fixed_and_never_negative_zero() {
        assert_eq!(num(0.5, 3), "0.500");
        assert_eq!(num(-0.0001, 3), "0.000");
        assert_eq!(num(-0.25, 2), "-0.25");
        assert_eq!(num(1.0 / 3.0, 1), "0.3");
    }

    #[test]
    fn wrapping_cuts_and_marks_truncation() {
        assert_eq!(wrap("Repeat the test", 26, 3), vec!["Repeat the test"]);
        assert_eq!(
            wrap(
                "The robot sometimes fails to measure tests accurately",
                20,
                3
            ),
            vec![
                "The robot sometimes",
                "fails to measure",
                "tests accurately"
            ]
        );
        let long = wrap(&"word ".repeat(40), 12, 2);
        assert_eq!(long.len(), 2);
        assert!(long[1].ends_with('…'));
        assert!(long.iter().all(|l| l.chars().count() <= 12));
        let unbroken = wrap(&"x".repeat(30), 10, 3);
        assert_eq!(
            unbroken,
            vec!["x".repeat(10), "x".repeat(10), "x".repeat(10)]
        );
        let cut = wrap(&"x".repeat(31), 10, 3);
        assert_eq!(cut[2], format!("{}…", "x".repeat(9)));
        assert!(wrap("", 10, 3).is_empty());
    }

    #[test]
    fn control_characters_are_dropped() {
        assert_eq!(clean("a\u{1}b\nc"), "ab c");
    }
}
