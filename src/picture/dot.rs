//! The picture as a Graphviz DOT digraph, with the SVG's attributes as far as DOT has them:
//! labels with id, label, τ and σ; tooltips; attacks solid, supports dashed; inactive arguments
//! grey; the selected option highlighted; edge colour and pen width by contribution. The options
//! share the bottom rank (`rank=sink`), so `dot -Tsvg` draws them as the paper does.

use std::fmt::Write;

use super::{Contributions, Picture, clean, num, wrap};
use crate::qbaf::RelationKind;
use crate::qbaf::interrupt::interrupted;

/// A DOT double-quoted string: `"` and `\` escaped, line breaks as `\n`.
pub fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push_str("\\n");
        }
        push_escaped(&mut out, line);
    }
    out.push('"');
    out
}

fn push_escaped(out: &mut String, text: &str) {
    for c in clean(text).chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => out.push(c),
        }
    }
}

/// The picture as DOT text.
pub fn render(picture: &Picture) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph mupqbaf {{");
    let _ = writeln!(s, "  label={};", quote(&picture.title));
    let _ = writeln!(s, "  labelloc=t;");
    let _ = writeln!(s, "  tooltip={};", quote(&picture.description()));
    let _ = writeln!(s, "  rankdir=TB;");
    let _ = writeln!(
        s,
        "  node [shape=box, style=\"rounded,filled\", fillcolor=\"#ffffff\", color=\"#1a1a1a\", fontname=\"sans-serif\", fontsize=11];"
    );
    let _ = writeln!(s, "  edge [fontname=\"sans-serif\", fontsize=10];");
    let largest = picture
        .edges
        .iter()
        .filter_map(|e| e.contribution)
        .fold(0.0, |m: f64, c| m.max(c.abs()));
    for (i, n) in picture.nodes.iter().enumerate() {
        // Cut short when interrupted: the caller drops the text (qbaf::interrupt).
        if i % 256 == 0 && interrupted() {
            break;
        }
        let mut label = n.id.clone();
        if let Some(l) = n.label.as_ref().filter(|l| **l != n.id) {
            for line in wrap(&clean(l), 28, 3) {
                label.push('\n');
                label.push_str(&line);
            }
        }
        label.push('\n');
        label.push_str(&match n.strength {
            Some(st) => format!("τ {}  σ {}", num(n.base_score, 3), num(st, 3)),
            None => format!("τ {}  inactive", num(n.base_score, 3)),
        });
        let selected = picture.selected.as_deref() == Some(n.id.as_str());
        let style = if !n.active {
            ", style=\"rounded,filled,dashed\", fillcolor=\"#f2f2f2\", color=\"#8a8a8a\", fontcolor=\"#595959\""
        } else if selected {
            ", fillcolor=\"#e6f4ea\", color=\"#146c2e\", penwidth=3"
        } else if n.option {
            ", fillcolor=\"#eef2fb\", penwidth=1.5"
        } else {
            ""
        };
        let tooltip = match (&n.label, n.strength) {
            (Some(l), _) => format!("{}: {l}", n.id),
            (None, _) => n.id.clone(),
        };
        let _ = writeln!(
            s,
            "  {} [label={}, tooltip={}{style}];",
            quote(&n.id),
            quote(&label),
            quote(&tooltip)
        );
    }
    let options: Vec<String> = picture
        .nodes
        .iter()
        .filter(|n| n.option)
        .map(|n| quote(&n.id))
        .collect();
    if !options.is_empty() {
        let _ = writeln!(s, "  {{ rank=sink; {}; }}", options.join("; "));
    }
    let active: std::collections::HashMap<&str, bool> = picture
        .nodes
        .iter()
        .map(|n| (n.id.as_str(), n.active))
        .collect();
    for (i, e) in picture.edges.iter().enumerate() {
        if i % 256 == 0 && interrupted() {
            break;
        }
        let on = active.get(e.from.as_str()).copied().unwrap_or(false)
            && active.get(e.to.as_str()).copied().unwrap_or(false);
        let mut attrs = vec![format!(
            "style={}",
            match e.kind {
                RelationKind::Attack => "solid",
                RelationKind::Support => "dashed",
            }
        )];
        let mut tip = format!(
            "{} {} {}",
            e.from,
            match e.kind {
                RelationKind::Attack => "attacks",
                RelationKind::Support => "supports",
            },
            e.to
        );
        let (colour, width) = match e.contribution {
            _ if !on => ("#8a8a8a", 1.0),
            Some(c) if c != 0.0 && largest > 0.0 => (
                if c > 0.0 { "#1d4ed8" } else { "#b91c1c" },
                1.0 + 3.0 * (c.abs() / largest).min(1.0),
            ),
            _ => ("#4d4d4d", 1.0),
        };
        if let (Some(c), Contributions::Shown { topic, .. }) =
            (e.contribution, &picture.contributions)
        {
            tip.push_str(&format!(": contribution {} to {topic}", num(c, 3)));
        }
        attrs.push(format!("color=\"{colour}\""));
        attrs.push(format!("penwidth={}", num(width, 2)));
        attrs.push(format!("tooltip={}", quote(&tip)));
        let _ = writeln!(
            s,
            "  {} -> {} [{}];",
            quote(&e.from),
            quote(&e.to),
            attrs.join(", ")
        );
    }
    s.push_str("}\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_escapes_quotes_and_backslashes() {
        assert_eq!(quote(r#"a "b" \c"#), r#""a \"b\" \\c""#);
        assert_eq!(quote("a\nb"), r#""a\nb""#);
    }
}
