//! A layered (Sugiyama-style) layout of a directed graph whose sinks of interest (the options) sit
//! in the bottom layer, as in the paper's figures.
//!
//! 1. **Cycles**: a depth-first search from every node in key order marks the edges that close a
//!    cycle (feedback arcs); layering ignores them, drawing does not.
//! 2. **Layers**: targets are layer 0; every node that reaches a target gets its longest path to
//!    one. Nodes that reach none form a band on top, layered by their longest path to a sink.
//! 3. **Dummies**: an edge spanning several layers gets a dummy vertex in each layer it crosses.
//! 4. **Order**: barycentre sweeps (down, up, ...) a fixed number of times, ties broken by key;
//!    the order with the fewest crossings seen is kept (the initial order included).
//! 5. **Coordinates**: each layer in order, every vertex pulled towards its neighbours' mean and
//!    then placed by isotonic regression under minimum separations, so nodes never overlap.
//!
//! Everything is a function of the input (no hashing, no randomness): the same graph gives the
//! same coordinates.

use std::cmp::Ordering;

use crate::qbaf::interrupt::interrupted;

/// Sizes and effort of a layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub node_width: f64,
    pub node_height: f64,
    /// Width reserved for an edge passing through a layer.
    pub dummy_width: f64,
    /// Horizontal gap between two nodes of a layer (between two passing edges: a third of it).
    pub gap: f64,
    /// Vertical gap between layers.
    pub layer_gap: f64,
    /// Extra vertical gap above the band of nodes that reach no target.
    pub band_gap: f64,
    /// Barycentre sweeps (each one pass down or up).
    pub sweeps: usize,
    /// Coordinate passes (each one pass down or up).
    pub passes: usize,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            node_width: 200.0,
            node_height: 92.0,
            dummy_width: 8.0,
            gap: 28.0,
            layer_gap: 64.0,
            band_gap: 40.0,
            sweeps: 24,
            passes: 8,
        }
    }
}

/// A node's place: its layer (0 = bottom) and the centre of its box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub layer: usize,
    pub x: f64,
    pub y: f64,
}

/// The result: node places, each edge's route (from the source's border through the dummies to
/// the target's border, in input edge order), the extent and where the top band starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub nodes: Vec<Placed>,
    pub routes: Vec<Vec<(f64, f64)>>,
    pub width: f64,
    pub height: f64,
    /// The y of the line between the nodes that reach a target and those that do not (when any
    /// do not).
    pub band: Option<f64>,
    /// Edge crossings between adjacent layers of the final order (flat edges not counted).
    pub crossings: usize,
    /// Crossings of the initial order (input order, dummies after), for comparison.
    pub initial_crossings: usize,
}

/// A graph to lay out: `n` nodes, edges `(from, to)` by index, which nodes are targets (bottom
/// layer) and each node's tie-break key (e.g. its rank by id; distinct).
pub struct Graph<'a> {
    pub n: usize,
    pub edges: &'a [(usize, usize)],
    pub targets: &'a [bool],
    pub keys: &'a [usize],
}

/// Edges that close a cycle, by a depth-first search from every node in key order, following
/// out-edges in the key order of their targets.
pub fn feedback_arcs(g: &Graph<'_>) -> Vec<bool> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); g.n];
    for (e, &(f, _)) in g.edges.iter().enumerate() {
        out[f].push(e);
    }
    for list in &mut out {
        list.sort_by_key(|&e| (g.keys[g.edges[e].1], e));
    }
    let mut roots: Vec<usize> = (0..g.n).collect();
    roots.sort_by_key(|&v| g.keys[v]);
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; g.n];
    let mut feedback = vec![false; g.edges.len()];
    for root in roots {
        if state[root] != 0 || interrupted() {
            continue;
        }
        state[root] = 1;
        let mut stack = vec![(root, 0usize)];
        let mut steps = 0usize;
        while let Some(&mut (v, ref mut next)) = stack.last_mut() {
            // One search can cover the whole graph: look at the interrupt on the way too.
            steps += 1;
            if steps % 4096 == 0 && interrupted() {
                break;
            }
            if let Some(&e) = out[v].get(*next) {
                *next += 1;
                let t = g.edges[e].1;
                match state[t] {
                    0 => {
                        state[t] = 1;
                        stack.push((t, 0));
                    }
                    1 => feedback[e] = true,
                    _ => {}
                }
            } else {
                state[v] = 2;
                stack.pop();
            }
        }
    }
    feedback
}

/// Layers (0 = bottom) and whether each node reaches a target, over the edges without feedback
/// arcs.
pub fn layers(g: &Graph<'_>, feedback: &[bool]) -> (Vec<usize>, Vec<bool>) {
    let n = g.n;
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut indegree = vec![0usize; n];
    for (e, &(f, t)) in g.edges.iter().enumerate() {
        if !feedback[e] && f != t {
            out[f].push(t);
            indegree[t] += 1;
        }
    }
    // A topological order (Kahn, smallest key first); without feedback arcs the graph is acyclic.
    let mut ready: std::collections::BTreeSet<(usize, usize)> = (0..n)
        .filter(|&v| indegree[v] == 0)
        .map(|v| (g.keys[v], v))
        .collect();
    let mut order = Vec::with_capacity(n);
    while let Some((k, v)) = ready.iter().next().copied() {
        if order.len() % 1024 == 0 && interrupted() {
            break;
        }
        ready.remove(&(k, v));
        order.push(v);
        for &t in &out[v] {
            indegree[t] -= 1;
            if indegree[t] == 0 {
                ready.insert((g.keys[t], t));
            }
        }
    }
    // Reverse topological order: successors first.
    let mut reaches = g.targets.to_vec();
    let mut layer = vec![0usize; n];
    for &v in order.iter().rev() {
        if g.targets[v] {
            continue;
        }
        for &t in &out[v] {
            if reaches[t] {
                reaches[v] = true;
                layer[v] = layer[v].max(layer[t] + 1);
            }
        }
    }
    let top = (0..n).filter(|&v| reaches[v]).map(|v| layer[v]).max();
    let base = top.map_or(0, |t| t + 1);
    let mut band = vec![0usize; n];
    for &v in order.iter().rev() {
        if reaches[v] {
            continue;
        }
        for &t in &out[v] {
            if !reaches[t] {
                band[v] = band[v].max(band[t] + 1);
            }
        }
        layer[v] = base + band[v];
    }
    (layer, reaches)
}

/// A vertex of the layered graph: a node, or a dummy where an edge crosses a layer.
#[derive(Clone, Copy, Debug)]
enum Vertex {
    Node,
    Dummy,
}

/// The layered graph: vertices per layer, and for each vertex its neighbours one layer up and
/// one layer down.
struct Layered {
    vertices: Vec<Vertex>,
    layer_of: Vec<usize>,
    up: Vec<Vec<usize>>,
    down: Vec<Vec<usize>>,
    /// Per edge: its vertex chain from source to target (source and target included).
    chains: Vec<Vec<usize>>,
    /// Tie-break key per vertex: nodes by their key, dummies after, by edge and step.
    key: Vec<(usize, usize, usize)>,
}

/// Dummies per node or edge of the input at most: long edges beyond this budget (the longest
/// first) are drawn straight, without dummies, so the layout and the picture's size stay linear
/// in the input (a chain whose every argument also reaches the option would otherwise need
/// n²/2 dummies).
pub const DUMMIES_PER_ITEM: usize = 4;

/// `None` when interrupted.
fn build(g: &Graph<'_>, layer: &[usize]) -> Option<Layered> {
    let mut vertices: Vec<Vertex> = vec![Vertex::Node; g.n];
    let mut layer_of = layer.to_vec();
    let mut key: Vec<(usize, usize, usize)> = (0..g.n).map(|v| (0, g.keys[v], 0)).collect();
    let mut chains = Vec::with_capacity(g.edges.len());
    // The shortest long edges get their dummies first, while the budget lasts.
    let span = |e: usize| {
        let (f, t) = g.edges[e];
        layer[f].abs_diff(layer[t])
    };
    let mut by_span: Vec<usize> = (0..g.edges.len()).filter(|&e| span(e) > 1).collect();
    by_span.sort_by_key(|&e| (span(e), e));
    let mut budget = DUMMIES_PER_ITEM * (g.n + g.edges.len());
    let mut routed = vec![false; g.edges.len()];
    for e in by_span {
        let need = span(e) - 1;
        if need > budget {
            break;
        }
        budget -= need;
        routed[e] = true;
    }
    for (e, &(f, t)) in g.edges.iter().enumerate() {
        // Interrupted: stop here (the caller drops the result).
        if e % 1024 == 0 && interrupted() {
            return None;
        }
        let (lf, lt) = (layer[f], layer[t]);
        let mut chain = vec![f];
        if routed[e] {
            let steps: Vec<usize> = if lf > lt {
                (lt + 1..lf).rev().collect()
            } else {
                (lf + 1..lt).collect()
            };
            for (k, l) in steps.into_iter().enumerate() {
                chain.push(vertices.len());
                vertices.push(Vertex::Dummy);
                layer_of.push(l);
                key.push((1, e, k));
            }
        }
        chain.push(t);
        chains.push(chain);
    }
    let mut up = vec![Vec::new(); vertices.len()];
    let mut down = vec![Vec::new(); vertices.len()];
    for (e, chain) in chains.iter().enumerate() {
        if e % 1024 == 0 && interrupted() {
            return None;
        }
        for w in chain.windows(2) {
            let (a, b) = (w[0], w[1]);
            // A straight long edge joins no adjacent layers: it takes no part in the ordering.
            if layer_of[a].abs_diff(layer_of[b]) > 1 {
                continue;
            }
            match layer_of[a].cmp(&layer_of[b]) {
                Ordering::Greater => {
                    down[a].push(b);
                    up[b].push(a);
                }
                Ordering::Less => {
                    up[a].push(b);
                    down[b].push(a);
                }
                Ordering::Equal => {}
            }
        }
    }
    Some(Layered {
        vertices,
        layer_of,
        up,
        down,
        chains,
        key,
    })
}

/// Crossings between layer `l` and `l + 1` for the positions `pos`: the inversions of the lower
/// ends when the segments are sorted by their upper ends (Barth, Jünger and Mutzel's bilayer
/// count, here with a Fenwick tree: O(E log V)).
fn bilayer_crossings(lg: &Layered, order: &[Vec<usize>], pos: &[usize], l: usize) -> usize {
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for &u in &order[l + 1] {
        for &d in &lg.down[u] {
            segments.push((pos[u], pos[d]));
        }
    }
    segments.sort_unstable();
    let size = order[l].len();
    let mut tree = vec![0usize; size + 1];
    let mut crossings = 0;
    for (seen, &(_, lower)) in segments.iter().enumerate() {
        // Segments seen so far whose lower end is at or left of this one.
        let mut i = lower + 1;
        let mut at_or_left = 0;
        while i > 0 {
            at_or_left += tree[i];
            i &= i - 1;
        }
        crossings += seen - at_or_left;
        let mut i = lower + 1;
        while i <= size {
            tree[i] += 1;
            i += i & i.wrapping_neg();
        }
    }
    crossings
}

fn total_crossings(lg: &Layered, order: &[Vec<usize>], pos: &[usize]) -> usize {
    (0..order.len().saturating_sub(1))
        .take_while(|_| !interrupted())
        .map(|l| bilayer_crossings(lg, order, pos, l))
        .sum()
}

fn positions(order: &[Vec<usize>], count: usize) -> Vec<usize> {
    let mut pos = vec![0; count];
    for layer in order {
        for (i, &v) in layer.iter().enumerate() {
            pos[v] = i;
        }
    }
    pos
}

/// Reorders layer `l` by the barycentres of each vertex's neighbours in the fixed layer (`up` or
/// `down`); a vertex without any keeps its position as its value; ties go by key.
fn reorder(lg: &Layered, order: &mut [Vec<usize>], pos: &mut [usize], l: usize, from_up: bool) {
    let mut scored: Vec<(f64, (usize, usize, usize), usize)> = order[l]
        .iter()
        .map(|&v| {
            let nb = if from_up { &lg.up[v] } else { &lg.down[v] };
            let value = if nb.is_empty() {
                pos[v] as f64
            } else {
                nb.iter().map(|&u| pos[u] as f64).sum::<f64>() / nb.len() as f64
            };
            (value, lg.key[v], v)
        })
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order[l] = scored.into_iter().map(|(_, _, v)| v).collect();
    for (i, &v) in order[l].iter().enumerate() {
        pos[v] = i;
    }
}

/// Isotonic regression with minimum gaps (pool adjacent violators): positions `x` closest to
/// `desired` (least squares, weighted) with `x[i + 1] - x[i] >= sep[i]`.
fn place(desired: &[f64], weight: &[f64], sep: &[f64]) -> Vec<f64> {
    let n = desired.len();
    let mut offset = vec![0.0; n];
    for i in 1..n {
        offset[i] = offset[i - 1] + sep[i - 1];
    }
    // Blocks of (weighted sum, weight, count) over z = x - offset, kept non-decreasing.
    let mut blocks: Vec<(f64, f64, usize)> = Vec::with_capacity(n);
    for i in 0..n {
        blocks.push(((desired[i] - offset[i]) * weight[i], weight[i], 1));
        while blocks.len() > 1 {
            let (s1, w1, c1) = blocks[blocks.len() - 1];
            let (s0, w0, c0) = blocks[blocks.len() - 2];
            if s0 / w0 > s1 / w1 {
                blocks.pop();
                let last = blocks.len() - 1;
                blocks[last] = (s0 + s1, w0 + w1, c0 + c1);
            } else {
                break;
            }
        }
    }
    let mut x = Vec::with_capacity(n);
    for (s, w, c) in blocks {
        let z = s / w;
        for _ in 0..c {
            x.push(z + offset[x.len()]);
        }
    }
    x
}

/// Lays out `g`.
pub fn layout(g: &Graph<'_>, p: &Params) -> Layout {
    let feedback = feedback_arcs(g);
    if interrupted() {
        return cut_short(g);
    }
    let (layer, reaches) = layers(g, &feedback);
    if interrupted() {
        return cut_short(g);
    }
    let Some(lg) = build(g, &layer) else {
        return cut_short(g);
    };
    let count = lg.vertices.len();
    let top = lg.layer_of.iter().copied().max().unwrap_or(0);

    // Initial order: nodes in input order, then dummies in creation order.
    let mut order: Vec<Vec<usize>> = vec![Vec::new(); top + 1];
    for v in 0..count {
        order[lg.layer_of[v]].push(v);
    }
    let mut pos = positions(&order, count);
    let initial_crossings = total_crossings(&lg, &order, &pos);
    let mut best = (initial_crossings, order.clone());
    for sweep in 0..p.sweeps {
        if best.0 == 0 || interrupted() {
            break;
        }
        if sweep % 2 == 0 {
            for l in (0..top).rev() {
                if interrupted() {
                    break;
                }
                reorder(&lg, &mut order, &mut pos, l, true);
            }
        } else {
            for l in 1..=top {
                if interrupted() {
                    break;
                }
                reorder(&lg, &mut order, &mut pos, l, false);
            }
        }
        let c = total_crossings(&lg, &order, &pos);
        if c < best.0 {
            best = (c, order.clone());
        }
    }
    let (crossings, order) = best;
    // Interrupted: every pass below is linear but not free; the caller drops the result.
    if interrupted() {
        return cut_short(g);
    }

    // Coordinates.
    let width = |v: usize| match lg.vertices[v] {
        Vertex::Node => p.node_width,
        Vertex::Dummy => p.dummy_width,
    };
    let separation = |a: usize, b: usize| {
        let gap = match (lg.vertices[a], lg.vertices[b]) {
            (Vertex::Dummy, Vertex::Dummy) => p.gap / 3.0,
            _ => p.gap,
        };
        (width(a) + width(b)) / 2.0 + gap
    };
    let mut x = vec![0.0; count];
    for layer in &order {
        let mut at = 0.0;
        for (i, &v) in layer.iter().enumerate() {
            if i > 0 {
                at += separation(layer[i - 1], v);
            }
            x[v] = at;
        }
    }
    // Centre the initial layers on each other so the first pulls are balanced.
    let widest = order
        .iter()
        .map(|l| l.last().map_or(0.0, |&v| x[v]))
        .fold(0.0, f64::max);
    for layer in &order {
        let shift = (widest - layer.last().map_or(0.0, |&v| x[v])) / 2.0;
        for &v in layer {
            x[v] += shift;
        }
    }
    for pass in 0..p.passes {
        if interrupted() {
            break;
        }
        let layers: Vec<usize> = if pass % 2 == 0 {
            (0..top).rev().collect()
        } else {
            (1..=top).collect()
        };
        for l in layers {
            if interrupted() {
                break;
            }
            let vs = &order[l];
            let mut desired = Vec::with_capacity(vs.len());
            let mut weight = Vec::with_capacity(vs.len());
            for &v in vs {
                let nb: Vec<usize> = lg.up[v].iter().chain(&lg.down[v]).copied().collect();
                // Passing edges pull harder, so long edges run straight.
                let w = match lg.vertices[v] {
                    Vertex::Dummy => 4.0,
                    Vertex::Node => 1.0,
                };
                if nb.is_empty() {
                    desired.push(x[v]);
                    weight.push(0.25);
                } else {
                    desired.push(nb.iter().map(|&u| x[u]).sum::<f64>() / nb.len() as f64);
                    weight.push(w);
                }
            }
            let sep: Vec<f64> = vs.windows(2).map(|w| separation(w[0], w[1])).collect();
            for (&v, xv) in vs.iter().zip(place(&desired, &weight, &sep)) {
                x[v] = xv;
            }
        }
    }
    if interrupted() {
        return cut_short(g);
    }
    let left = (0..count)
        .map(|v| x[v] - width(v) / 2.0)
        .fold(f64::INFINITY, f64::min);
    let left = if left.is_finite() { left } else { 0.0 };
    for xv in &mut x {
        *xv -= left;
    }
    let right = (0..count)
        .map(|v| x[v] + width(v) / 2.0)
        .fold(0.0, f64::max);

    // Rows: layer `top` first; the band (nodes reaching no target) gets extra room above the rest.
    let band_start = (0..g.n).filter(|&v| !reaches[v]).map(|v| layer[v]).min();
    let row = p.node_height + p.layer_gap;
    let centre_y = |l: usize| {
        let mut y = (top - l) as f64 * row + p.node_height / 2.0;
        if band_start.is_some_and(|b| l < b) {
            y += p.band_gap;
        }
        y
    };
    let nodes: Vec<Placed> = (0..g.n)
        .map(|v| Placed {
            layer: layer[v],
            x: x[v],
            y: centre_y(layer[v]),
        })
        .collect();
    let band = band_start
        .filter(|&b| b > 0)
        .map(|b| centre_y(b) + p.node_height / 2.0 + (p.layer_gap + p.band_gap) / 2.0);
    let height =
        (top + 1) as f64 * row - p.layer_gap + if band.is_some() { p.band_gap } else { 0.0 };

    let row_y: Vec<f64> = (0..=top).map(centre_y).collect();
    let routes = routes(g, &lg, &x, &nodes, &row_y, p);
    Layout {
        nodes,
        routes,
        width: right,
        height,
        band,
        crossings,
        initial_crossings,
    }
}

/// What an interrupted layout returns: every node at the origin, two-point routes (well-formed
/// and cheap; the caller drops it, see `qbaf::interrupt`).
fn cut_short(g: &Graph<'_>) -> Layout {
    Layout {
        nodes: vec![
            Placed {
                layer: 0,
                x: 0.0,
                y: 0.0
            };
            g.n
        ],
        routes: vec![vec![(0.0, 0.0); 2]; g.edges.len()],
        width: 0.0,
        height: 0.0,
        band: None,
        crossings: 0,
        initial_crossings: 0,
    }
}

/// Each edge's points: it leaves its source's bottom (top, when it runs upwards) and enters its
/// target's top (bottom), at ports spread along the border in the order of the other ends, so
/// edges sharing a node do not share a point. Flat edges (same layer) arc over the row.
fn routes(
    g: &Graph<'_>,
    lg: &Layered,
    x: &[f64],
    nodes: &[Placed],
    row_y: &[f64],
    p: &Params,
) -> Vec<Vec<(f64, f64)>> {
    let half = p.node_height / 2.0;
    // (node, side: 0 = top, 1 = bottom) -> edges attached there with the x they head to.
    let mut ports: Vec<[Vec<(f64, usize, usize)>; 2]> = vec![[Vec::new(), Vec::new()]; g.n];
    for (e, &(f, t)) in g.edges.iter().enumerate() {
        let chain = &lg.chains[e];
        let next = x[chain[1]];
        let prev = x[chain[chain.len() - 2]];
        let (lf, lt) = (nodes[f].layer, nodes[t].layer);
        // Downwards: source bottom, target top; upwards the reverse; flat: both top.
        let (sf, st) = match lf.cmp(&lt) {
            Ordering::Greater => (1, 0),
            Ordering::Less => (0, 1),
            Ordering::Equal => (0, 0),
        };
        ports[f][sf].push((next, e, 0));
        ports[t][st].push((prev, e, 1));
    }
    let mut at: Vec<[(f64, f64); 2]> = vec![[(0.0, 0.0); 2]; g.edges.len()];
    for (v, sides) in ports.iter_mut().enumerate() {
        if v % 256 == 0 && interrupted() {
            break;
        }
        for (side, list) in sides.iter_mut().enumerate() {
            list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let m = list.len() as f64;
            let span = p.node_width * 0.7;
            for (k, &(_, e, end)) in list.iter().enumerate() {
                let px = nodes[v].x - span / 2.0 + span * (k as f64 + 1.0) / (m + 1.0);
                let py = if side == 0 {
                    nodes[v].y - half
                } else {
                    nodes[v].y + half
                };
                at[e][end] = (px, py);
            }
        }
    }
    let row = p.node_height + p.layer_gap;
    if interrupted() {
        // Cut short: two-point routes keep the result well-formed; the caller drops it.
        return vec![vec![(0.0, 0.0); 2]; g.edges.len()];
    }
    g.edges
        .iter()
        .enumerate()
        .map(|(e, &(f, t))| {
            let chain = &lg.chains[e];
            let mut pts = vec![at[e][0]];
            if nodes[f].layer == nodes[t].layer {
                let lift = (p.layer_gap / 2.0).min(row / 3.0);
                let (a, b) = (at[e][0], at[e][1]);
                pts.push((a.0, a.1 - lift));
                pts.push((b.0, b.1 - lift));
            } else {
                for &d in &chain[1..chain.len() - 1] {
                    pts.push((x[d], row_y[lg.layer_of[d]]));
                }
            }
            pts.push(at[e][1]);
            pts
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn graph<'a>(
        n: usize,
        edges: &'a [(usize, usize)],
        targets: &'a [bool],
        keys: &'a [usize],
    ) -> Graph<'a> {
        Graph {
            n,
            edges,
            targets,
            keys,
        }
    }

    fn no_overlaps(l: &Layout, p: &Params) {
        for (i, a) in l.nodes.iter().enumerate() {
            for b in &l.nodes[i + 1..] {
                let apart_x = (a.x - b.x).abs() >= p.node_width;
                let apart_y = (a.y - b.y).abs() >= p.node_height;
                assert!(apart_x || apart_y, "{a:?} overlaps {b:?}");
            }
        }
    }

    #[test]
    fn options_at_the_bottom_and_layers_by_longest_path() {
        // 0, 1 options; 2 -> 0; 3 -> 2; 3 -> 1 (longest path 2); 4 reaches nothing.
        let edges = [(2, 0), (3, 2), (3, 1), (4, 5)];
        let targets = [true, true, false, false, false, false];
        let keys = [0, 1, 2, 3, 4, 5];
        let g = graph(6, &edges, &targets, &keys);
        let fb = feedback_arcs(&g);
        assert!(fb.iter().all(|f| !f));
        let (layer, reaches) = layers(&g, &fb);
        assert_eq!(layer[..4], [0, 0, 1, 2]);
        assert_eq!(reaches, [true, true, true, true, false, false]);
        // The band sits above the rest: 5 is its sink, 4 above it.
        assert_eq!(layer[5], 3);
        assert_eq!(layer[4], 4);
        let l = layout(&g, &Params::default());
        assert!(l.band.is_some());
        assert!(l.nodes[0].y > l.nodes[2].y && l.nodes[2].y > l.nodes[3].y);
        assert_eq!(l.nodes[0].y, l.nodes[1].y);
        no_overlaps(&l, &Params::default());
    }

    #[test]
    fn cycles_are_broken_by_key_order() {
        // 1 -> 2 -> 3 -> 1, 3 -> 0 (option). DFS from 1 (smallest non-option key after 0) closes
        // the cycle at 3 -> 1.
        let edges = [(1, 2), (2, 3), (3, 1), (3, 0)];
        let g = graph(4, &edges, &[true, false, false, false], &[0, 1, 2, 3]);
        assert_eq!(feedback_arcs(&g), [false, false, true, false]);
        let (layer, _) = layers(&g, &feedback_arcs(&g));
        assert_eq!(layer, [0, 3, 2, 1]);
        let l = layout(&g, &Params::default());
        // The feedback arc runs upwards from 3 (layer 1) to 1 (layer 3) through one dummy.
        assert_eq!(l.routes[2].len(), 3);
        assert!(l.routes[2][0].1 > l.routes[2][2].1);
    }

    #[test]
    fn a_crossing_that_can_be_undone_is() {
        // Options 0, 1; 2 -> 1, 3 -> 0: input order crosses once, the sweeps uncross it.
        let edges = [(2, 1), (3, 0)];
        let g = graph(4, &edges, &[true, true, false, false], &[0, 1, 2, 3]);
        let l = layout(&g, &Params::default());
        assert_eq!(l.initial_crossings, 1);
        assert_eq!(l.crossings, 0);
        // Either layer may have moved; the two edges now run side by side.
        let n = &l.nodes;
        assert_eq!(n[3].x < n[2].x, n[0].x < n[1].x);
    }

    #[test]
    fn k33_keeps_its_unavoidable_crossings() {
        // K(3,3) between two layers crosses C(3,2)·C(3,2) = 9 times in any order.
        let mut edges = Vec::new();
        for a in 3..6 {
            for o in 0..3 {
                edges.push((a, o));
            }
        }
        let targets = [true, true, true, false, false, false];
        let g = graph(6, &edges, &targets, &[0, 1, 2, 3, 4, 5]);
        let l = layout(&g, &Params::default());
        assert_eq!(l.crossings, 9);
        assert_eq!(l.initial_crossings, 9);
    }

    #[test]
    fn bilayer_count_matches_brute_force() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for _ in 0..50 {
            let n = rng.random_range(4..20);
            let (edges, targets, keys) = random_graph(&mut rng, n);
            let g = graph(n, &edges, &targets, &keys);
            let l = layout(&g, &Params::default());
            // Brute force over the laid-out segments of adjacent layers.
            let fb = feedback_arcs(&g);
            let (layer, _) = layers(&g, &fb);
            let lg = build(&g, &layer).expect("not interrupted");
            let count = lg.vertices.len();
            let top = lg.layer_of.iter().copied().max().unwrap_or(0);
            let mut order: Vec<Vec<usize>> = vec![Vec::new(); top + 1];
            for v in 0..count {
                order[lg.layer_of[v]].push(v);
            }
            let pos = positions(&order, count);
            let mut brute = 0;
            for lo in 0..top {
                let mut segs = Vec::new();
                for &u in &order[lo + 1] {
                    for &d in &lg.down[u] {
                        segs.push((pos[u], pos[d]));
                    }
                }
                for i in 0..segs.len() {
                    for j in i + 1..segs.len() {
                        let (a, b) = (segs[i], segs[j]);
                        if (a.0 < b.0 && a.1 > b.1) || (a.0 > b.0 && a.1 < b.1) {
                            brute += 1;
                        }
                    }
                }
            }
            assert_eq!(brute, l.initial_crossings);
        }
    }

    fn random_graph(rng: &mut impl Rng, n: usize) -> (Vec<(usize, usize)>, Vec<bool>, Vec<usize>) {
        let options = 2.min(n);
        let targets: Vec<bool> = (0..n).map(|i| i < options).collect();
        let mut edges = Vec::new();
        for a in options..n {
            let k = rng.random_range(1..4);
            for _ in 0..k {
                let t = rng.random_range(0..n);
                if t != a && !edges.contains(&(a, t)) {
                    edges.push((a, t));
                }
            }
        }
        let keys: Vec<usize> = (0..n).collect();
        (edges, targets, keys)
    }

    #[test]
    fn random_graphs_are_no_worse_than_input_order_never_overlap_and_repeat() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(42);
        let p = Params::default();
        for _ in 0..200 {
            let n = rng.random_range(2..60);
            let (edges, targets, keys) = random_graph(&mut rng, n);
            let g = graph(n, &edges, &targets, &keys);
            let l = layout(&g, &p);
            assert!(l.crossings <= l.initial_crossings);
            no_overlaps(&l, &p);
            for (e, &(f, t)) in edges.iter().enumerate() {
                let r = &l.routes[e];
                assert!(r.len() >= 2);
                // Routes start and end on their nodes' borders.
                assert!((r[0].0 - l.nodes[f].x).abs() <= p.node_width / 2.0);
                assert!((r[r.len() - 1].0 - l.nodes[t].x).abs() <= p.node_width / 2.0);
            }
            for (v, placed) in l.nodes.iter().enumerate() {
                if targets[v] {
                    assert_eq!(placed.layer, 0);
                }
                assert!(placed.x - p.node_width / 2.0 >= -1e-9);
                assert!(placed.x + p.node_width / 2.0 <= l.width + 1e-9);
            }
            assert_eq!(layout(&g, &p), l, "the same graph lays out the same");
        }
    }

    #[test]
    fn isotonic_placement_keeps_separations() {
        let x = place(&[5.0, 5.0, 5.0, 0.0], &[1.0; 4], &[2.0, 2.0, 2.0]);
        for w in x.windows(2) {
            assert!(w[1] - w[0] >= 2.0 - 1e-12);
        }
        // Unconstrained points stay where they want to be.
        assert_eq!(place(&[0.0, 10.0], &[1.0; 2], &[2.0]), vec![0.0, 10.0]);
    }
}
