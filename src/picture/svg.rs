//! The picture as a self-contained SVG document: a header with the title, the decision and the
//! legend above the drawing (never over it), then the edges and the nodes.
//!
//! Accessible: `role="img"` with `<title>` and `<desc>` (the decision in words), a `<title>`
//! tooltip on every node and edge with its full text, colours with at least 4.5:1 contrast for
//! text and 3:1 for lines, generic font families only. Each node and edge also carries its
//! numbers as `data-*` attributes, so programs can read a picture back.

use std::fmt::Write;

use super::layout::{Layout, Params};
use super::{Contributions, Edge, Node, Picture, clean, num, wrap};
use crate::qbaf::RelationKind;
use crate::qbaf::interrupt::interrupted;

/// Characters per label line and label lines per node (the full label is in the tooltip).
const LABEL_CHARS: usize = 28;
const LABEL_LINES: usize = 3;
const MARGIN: f64 = 24.0;
/// Height of the header (title, decision, two legend rows).
const HEADER: f64 = 118.0;
/// Narrowest canvas: the header's legend fits.
const MIN_WIDTH: f64 = 820.0;

const TEXT: &str = "#1a1a1a";
const MUTED: &str = "#595959";
const TOWARDS: &str = "#1d4ed8";
const AGAINST: &str = "#b91c1c";
const NEUTRAL: &str = "#4d4d4d";
const FADED: &str = "#8a8a8a";
const SELECTED_FILL: &str = "#e6f4ea";
const SELECTED_STROKE: &str = "#146c2e";
const OPTION_FILL: &str = "#eef2fb";
const INACTIVE_FILL: &str = "#f2f2f2";

/// XML text or attribute value: `&`, `<`, `>`, `"`, `'` escaped, characters XML cannot hold
/// dropped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in clean(text).chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// How an edge is drawn: its colour class and stroke width.
struct Stroke {
    class: &'static str,
    colour: &'static str,
    width: f64,
}

fn stroke(edge: &Edge, active: bool, largest: f64) -> Stroke {
    if !active {
        return Stroke {
            class: "faded",
            colour: FADED,
            width: 1.2,
        };
    }
    match edge.contribution {
        Some(c) if c != 0.0 && largest > 0.0 => {
            let width = 1.5 + 4.5 * (c.abs() / largest).min(1.0);
            if c > 0.0 {
                Stroke {
                    class: "towards",
                    colour: TOWARDS,
                    width,
                }
            } else {
                Stroke {
                    class: "against",
                    colour: AGAINST,
                    width,
                }
            }
        }
        _ => Stroke {
            class: "neutral",
            colour: NEUTRAL,
            width: 1.5,
        },
    }
}

/// A path through `points` with vertical tangents at every point (smooth bends through the
/// dummies), or a quadratic arc for a flat edge's three-point route.
fn path(points: &[(f64, f64)]) -> String {
    let mut d = String::new();
    let p = |x: f64| num(x, 1);
    let (x0, y0) = points[0];
    let _ = write!(d, "M{} {}", p(x0), p(y0));
    if points.len() == 4 && (points[0].1 - points[3].1).abs() < 1e-9 {
        // A flat edge: up, across, down.
        let (x1, y1) = points[1];
        let (x2, y2) = points[2];
        let (x3, y3) = points[3];
        let _ = write!(
            d,
            " C{} {} {} {} {} {}",
            p(x1),
            p(y1),
            p(x2),
            p(y2),
            p(x3),
            p(y3)
        );
        return d;
    }
    for w in points.windows(2) {
        let ((_, ya), (xb, yb)) = (w[0], w[1]);
        let (xa, _) = w[0];
        let mid = (ya + yb) / 2.0;
        let _ = write!(
            d,
            " C{} {} {} {} {} {}",
            p(xa),
            p(mid),
            p(xb),
            p(mid),
            p(xb),
            p(yb)
        );
    }
    d
}

fn verb(kind: RelationKind) -> &'static str {
    match kind {
        RelationKind::Attack => "attacks",
        RelationKind::Support => "supports",
    }
}

fn node_title(n: &Node) -> String {
    let mut t = n.id.clone();
    if let Some(l) = &n.label {
        t.push_str(": ");
        t.push_str(l);
    }
    t.push_str(&format!(". Base score {}", num(n.base_score, 3)));
    match n.strength {
        Some(s) => t.push_str(&format!(", strength {}", num(s, 3))),
        None => t.push_str(", inactive"),
    }
    if n.option {
        t.push_str(" (option)");
    }
    t.push('.');
    t
}

/// The picture as an SVG document.
pub fn render(picture: &Picture) -> String {
    // No cap, so no error.
    render_capped(picture, usize::MAX).unwrap_or_default()
}

/// The picture would be larger than the caller allows: draw fewer arguments (the focused
/// picture, `Picture::focused`) or refuse (HTTP 413/422 with `max`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the picture is larger than {max} bytes (at least {bytes})")]
pub struct TooLarge {
    /// Bytes written when the writer stopped (a lower bound of the whole).
    pub bytes: usize,
    pub max: usize,
}

/// The default cap on an SVG picture's size: 20 MB, more than a 3,000-argument picture takes.
pub const MAX_SVG_BYTES: usize = 20_000_000;

/// The picture as an SVG document of at most `max_bytes` bytes; the writer stops as soon as it
/// passes the cap, so a refused picture costs no more than the cap.
pub fn render_capped(picture: &Picture, max_bytes: usize) -> Result<String, TooLarge> {
    let params = Params::default();
    let (layout, edge_of) = picture.layout(&params);
    if interrupted() {
        // Cut short: the caller drops the text (qbaf::interrupt).
        return Ok(String::new());
    }
    render_laid_out(picture, &layout, &edge_of, &params, max_bytes)
}

/// Height of the header: two more rows for a note.
fn header_height(picture: &Picture) -> f64 {
    HEADER + if picture.note.is_some() { 20.0 } else { 0.0 }
}

fn render_laid_out(
    picture: &Picture,
    layout: &Layout,
    edge_of: &[Option<usize>],
    params: &Params,
    max_bytes: usize,
) -> Result<String, TooLarge> {
    let too_large = |s: &String| {
        (s.len() > max_bytes).then_some(TooLarge {
            bytes: s.len(),
            max: max_bytes,
        })
    };
    let width = (layout.width + 2.0 * MARGIN).max(MIN_WIDTH);
    let header_h = header_height(picture);
    let height = header_h + layout.height + 2.0 * MARGIN;
    // Centre a drawing narrower than the header.
    let dx = MARGIN + ((width - 2.0 * MARGIN) - layout.width).max(0.0) / 2.0;
    let dy = header_h + MARGIN;
    let ends = picture.edge_ends();
    let largest = picture
        .edges
        .iter()
        .filter_map(|e| e.contribution)
        .fold(0.0, |m: f64, c| m.max(c.abs()));

    let mut s = String::with_capacity(4096 + 1024 * picture.nodes.len());
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" role="img" aria-labelledby="mq-title mq-desc" font-family="sans-serif" font-size="12">"#,
        w = num(width, 0),
        h = num(height, 0)
    );
    s.push('\n');
    let _ = writeln!(
        s,
        r#"<title id="mq-title">{}</title>"#,
        escape(&picture.title)
    );
    let description = picture.description();
    let _ = writeln!(s, r#"<desc id="mq-desc">{}</desc>"#, escape(&description));
    // One arrowhead per colour: SVG 1.1 markers do not take the line's colour.
    s.push_str("<defs>\n");
    for (class, colour) in [
        ("towards", TOWARDS),
        ("against", AGAINST),
        ("neutral", NEUTRAL),
        ("faded", FADED),
    ] {
        let _ = writeln!(
            s,
            r#"<marker id="mq-arrow-{class}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" markerUnits="userSpaceOnUse" orient="auto"><path d="M0 0 L10 5 L0 10 z" fill="{colour}"/></marker>"#
        );
    }
    s.push_str("</defs>\n");
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        num(width, 0),
        num(height, 0)
    );
    header(&mut s, picture, width, largest);

    // The band of arguments that reach no option.
    if let Some(band) = layout.band {
        let y = dy + band;
        let _ = writeln!(
            s,
            r#"<g class="band"><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{MUTED}" stroke-dasharray="2 4"/><text x="{}" y="{}" fill="{MUTED}">above: arguments with no path to an option</text></g>"#,
            num(MARGIN, 1),
            num(y, 1),
            num(width - MARGIN, 1),
            num(y, 1),
            num(MARGIN, 1),
            num(y - 6.0, 1)
        );
    }

    s.push_str("<g class=\"edges\" fill=\"none\">\n");
    for (e, edge) in picture.edges.iter().enumerate() {
        if e % 256 == 0 {
            if let Some(err) = too_large(&s) {
                return Err(err);
            }
            if interrupted() {
                break;
            }
        }
        let (Some(k), Some((f, t))) = (edge_of[e], ends[e]) else {
            continue;
        };
        let active = picture.nodes[f].active && picture.nodes[t].active;
        let st = stroke(edge, active, largest);
        let points: Vec<(f64, f64)> = layout.routes[k]
            .iter()
            .map(|&(x, y)| (x + dx, y + dy))
            .collect();
        let dash = match edge.kind {
            RelationKind::Attack => "",
            RelationKind::Support => r#" stroke-dasharray="7 4""#,
        };
        let mut tip = format!("{} {} {}", edge.from, verb(edge.kind), edge.to);
        let mut data = String::new();
        if !active {
            tip.push_str(" (inactive)");
        }
        if let Some(c) = edge.contribution {
            if let Contributions::Shown { topic, .. } = &picture.contributions {
                tip.push_str(&format!(": contribution {} to {topic}", num(c, 3)));
            }
            let _ = write!(data, r#" data-contribution="{}""#, num(c, 4));
        }
        let _ = writeln!(
            s,
            r#"<g class="edge {kind} {class}" data-from="{from}" data-to="{to}" data-type="{kind}" data-active="{active}"{data}><title>{tip}</title><path d="{d}" stroke="{colour}" stroke-width="{w}"{dash} marker-end="url(#mq-arrow-{class})"/></g>"#,
            kind = edge.kind.as_str(),
            class = st.class,
            from = escape(&edge.from),
            to = escape(&edge.to),
            tip = escape(&tip),
            d = path(&points),
            colour = st.colour,
            w = num(st.width, 2),
        );
    }
    s.push_str("</g>\n<g class=\"nodes\">\n");
    let half_w = params.node_width / 2.0;
    let half_h = params.node_height / 2.0;
    for (v, node) in picture.nodes.iter().enumerate() {
        if v % 256 == 0 {
            if let Some(err) = too_large(&s) {
                return Err(err);
            }
            if interrupted() {
                break;
            }
        }
        let at = layout.nodes[v];
        let (x, y) = (at.x + dx - half_w, at.y + dy - half_h);
        let selected = picture.selected.as_deref() == Some(node.id.as_str());
        let (fill, stroke, stroke_width, text, extra) = if !node.active {
            (
                INACTIVE_FILL,
                FADED,
                1.0,
                MUTED,
                r#" stroke-dasharray="4 3""#,
            )
        } else if selected {
            (SELECTED_FILL, SELECTED_STROKE, 3.0, TEXT, "")
        } else if node.option {
            (OPTION_FILL, TEXT, 1.5, TEXT, "")
        } else {
            ("#ffffff", TEXT, 1.0, TEXT, "")
        };
        let class = match (node.option, selected, node.active) {
            (_, _, false) => "node inactive",
            (true, true, _) => "node option selected",
            (true, false, _) => "node option",
            (false, _, _) => "node argument",
        };
        let strength = node.strength.map(|s| num(s, 3));
        let _ = write!(
            s,
            r#"<g class="{class}" data-id="{id}" data-base-score="{base}" data-active="{active}"{strength}><title>{tip}</title><rect x="{x}" y="{y}" width="{w}" height="{h}" rx="6" fill="{fill}" stroke="{stroke}" stroke-width="{sw}"{extra}/>"#,
            id = escape(&node.id),
            base = num(node.base_score, 3),
            active = node.active,
            strength = strength
                .as_ref()
                .map(|s| format!(r#" data-strength="{s}""#))
                .unwrap_or_default(),
            tip = escape(&node_title(node)),
            x = num(x, 1),
            y = num(y, 1),
            w = num(params.node_width, 1),
            h = num(params.node_height, 1),
            sw = num(stroke_width, 1),
        );
        let tx = x + 8.0;
        let mut ty = y + 18.0;
        let mark = if selected { " ✓ selected" } else { "" };
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" fill="{text}" font-weight="bold" font-size="13">{}{}</text>"#,
            num(tx, 1),
            num(ty, 1),
            escape(&truncate(&node.id, LABEL_CHARS - mark.chars().count())),
            mark
        );
        if let Some(label) = node.label.as_ref().filter(|l| **l != node.id) {
            for line in wrap(&clean(label), LABEL_CHARS, LABEL_LINES) {
                ty += 15.0;
                let _ = write!(
                    s,
                    r#"<text x="{}" y="{}" fill="{text}">{}</text>"#,
                    num(tx, 1),
                    num(ty, 1),
                    escape(&line)
                );
            }
        }
        let scores = match &strength {
            Some(st) => format!("τ {}   σ {st}", num(node.base_score, 3)),
            None => format!("τ {}   inactive", num(node.base_score, 3)),
        };
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" fill="{text}">{}</text></g>"#,
            num(tx, 1),
            num(y + params.node_height - 9.0, 1),
            scores
        );
    }
    s.push_str("</g>\n</svg>\n");
    match too_large(&s) {
        Some(err) => Err(err),
        None => Ok(s),
    }
}

/// At most `n` characters of `text`, the last an ellipsis when cut.
fn truncate(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        return text.to_string();
    }
    let mut t: String = text.chars().take(n.saturating_sub(1)).collect();
    t.push('…');
    t
}

/// Title, decision line and the legend, above the drawing.
fn header(s: &mut String, picture: &Picture, width: f64, largest: f64) {
    let _ = writeln!(
        s,
        r#"<g class="header"><text x="{m}" y="28" font-size="16" font-weight="bold" fill="{TEXT}">{}</text>"#,
        escape(&truncate(&picture.title, 110)),
        m = num(MARGIN, 1)
    );
    let line = match &picture.selected {
        Some(sel) => {
            let label = picture
                .nodes
                .iter()
                .find(|n| &n.id == sel)
                .and_then(|n| n.label.clone());
            match label {
                Some(l) => format!("Selected: {l} ({sel})"),
                None => format!("Selected: {sel}"),
            }
        }
        None => "No option selected".to_string(),
    };
    let _ = writeln!(
        s,
        r#"<text x="{m}" y="48" fill="{TEXT}">{}</text>"#,
        escape(&truncate(&line, 120)),
        m = num(MARGIN, 1)
    );
    let _ = write!(
        s,
        r#"<g class="legend" transform="translate({} 62)">"#,
        num(MARGIN, 1)
    );
    let sample = |s: &mut String, x: f64, y: f64, colour: &str, w: f64, dash: &str, text: &str| {
        let _ = write!(
            s,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{}"{dash}/><text x="{}" y="{}" fill="{TEXT}">{}</text>"#,
            num(x, 1),
            num(y, 1),
            num(x + 34.0, 1),
            num(y, 1),
            num(w, 1),
            num(x + 40.0, 1),
            num(y + 4.0, 1),
            escape(text)
        );
    };
    let dashed = r#" stroke-dasharray="7 4""#;
    sample(s, 0.0, 8.0, NEUTRAL, 1.5, "", "attack");
    sample(s, 110.0, 8.0, NEUTRAL, 1.5, dashed, "support");
    sample(s, 230.0, 8.0, FADED, 1.2, "", "between inactive arguments");
    let boxes = [
        (440.0, SELECTED_FILL, SELECTED_STROKE, "selected option"),
        (580.0, OPTION_FILL, TEXT, "option"),
        (660.0, INACTIVE_FILL, FADED, "inactive"),
    ];
    for (x, fill, stroke, text) in boxes {
        let _ = write!(
            s,
            r#"<rect x="{}" y="1" width="18" height="14" rx="3" fill="{fill}" stroke="{stroke}"/><text x="{}" y="12" fill="{TEXT}">{text}</text>"#,
            num(x, 1),
            num(x + 24.0, 1)
        );
    }
    match &picture.contributions {
        Contributions::Shown { topic, method } => {
            // The option by the name its box shows, cut to fit its legend entry.
            let name = truncate(picture.name_of(topic), 22);
            sample(s, 0.0, 32.0, TOWARDS, 4.0, "", &format!("towards {name}"));
            sample(s, 230.0, 32.0, AGAINST, 4.0, "", &format!("against {name}"));
            let _ = write!(
                s,
                r#"<text x="460" y="36" fill="{TEXT}">{}</text>"#,
                escape(&format!(
                    "width ∝ |RAE contribution| (largest {}; {method})",
                    num(largest, 3)
                ))
            );
        }
        Contributions::Missing(why) => {
            let _ = write!(
                s,
                r#"<text x="0" y="36" fill="{TEXT}">{}</text>"#,
                escape(&truncate(
                    &format!("No contribution colouring: {why}"),
                    ((width - 2.0 * MARGIN) / 6.5) as usize
                ))
            );
        }
    }
    let _ = write!(
        s,
        r#"<text x="0" y="52" fill="{MUTED}">{}</text>"#,
        escape("τ base score, σ final strength; hover a node or edge for its full text")
    );
    if let Some(note) = &picture.note {
        let _ = write!(
            s,
            r#"<text class="note" x="0" y="72" fill="{TEXT}">{}</text>"#,
            escape(&truncate(note, ((width - 2.0 * MARGIN) / 6.5) as usize))
        );
    }
    s.push_str("</g></g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_markup_and_quotes() {
        assert_eq!(
            escape(r#"<a href="x">Tom & 'Jerry'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &apos;Jerry&apos;&lt;/a&gt;"
        );
    }
}
