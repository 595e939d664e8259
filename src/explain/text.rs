//! The explanation's summary: two or three plain sentences for a caregiver, not a logician. They
//! name the chosen option (or the tie and what the robot should do), the strengths, and the two or
//! three arguments whose relations moved the outcome most, using argument labels where known.

use super::Effect;
use crate::mup::{DecisionStatus, Selection};
use crate::qbaf::{Relation, RelationKind};

/// Relations moving the outcome by less than this are not worth a mention (they print as 0.00).
const NOTABLE: f64 = 0.005;
/// How many relations the summary names.
const MENTION: usize = 3;

fn quoted(s: String) -> String {
    format!("\"{s}\"")
}

/// "A", "A and B", "A, B and C".
pub fn join(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The measured effect as words: `+0.30 towards this choice`, `-0.05, against it`, `+0.12 for "r"`.
fn amount(names: &dyn Fn(usize) -> String, e: f64, effect: Effect) -> String {
    match effect {
        Effect::Margin { .. } if e >= 0.0 => format!("{e:+.2} towards this choice"),
        Effect::Margin { .. } => format!("{e:+.2}, against it"),
        Effect::Topic(t) => format!("{e:+.2} for {}", quoted(names(t))),
    }
}

/// The sentence naming what moved the outcome most, if anything did noticeably. Relations are
/// grouped by the argument they come from, since people weigh arguments: `"Packed schedule", which
/// speaks against "Repeat the test" and for "Do not repeat the test" (+0.42 towards this choice)`.
fn reasons(names: &dyn Fn(usize) -> String, ranked: &[(Relation, f64, Effect)]) -> Option<String> {
    let (_, _, effect) = *ranked.first()?;
    // (source, total effect, relations largest first); `ranked` is already sorted by size.
    let mut groups: Vec<(usize, f64, Vec<&Relation>)> = Vec::new();
    for (r, e, _) in ranked {
        match groups.iter_mut().find(|g| g.0 == r.from) {
            Some(g) => {
                g.1 += e;
                g.2.push(r);
            }
            None => groups.push((r.from, *e, vec![r])),
        }
    }
    groups.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let top: Vec<String> = groups
        .iter()
        .filter(|g| g.1.abs() >= NOTABLE)
        .take(MENTION)
        .map(|(from, e, rels)| {
            let targets: Vec<String> = rels
                .iter()
                .map(|r| {
                    let how = match r.kind {
                        RelationKind::Attack => "against",
                        RelationKind::Support => "for",
                    };
                    format!("{how} {}", quoted(names(r.to)))
                })
                .collect();
            format!(
                "{}, which speaks {} ({})",
                quoted(names(*from)),
                join(&targets),
                amount(names, *e, effect)
            )
        })
        .collect();
    Some(if top.is_empty() {
        "No single argument moved it noticeably.".to_string()
    } else {
        format!("What weighed most: {}.", top.join("; "))
    })
}

/// Decimals to print strengths with: 2, or more (up to 4) when the chosen option's strength would
/// otherwise print like another's (0.505 against 0.495 is not "0.50 against 0.50").
fn digits(chosen: f64, others: &[f64]) -> usize {
    (2..=4)
        .find(|&p| {
            let c = format!("{chosen:.p$}");
            others.iter().all(|o| format!("{o:.p$}") != c)
        })
        .unwrap_or(4)
}

/// Summary of a MUPCR decision. `strengths` is by argument index, `options` in option order.
pub fn decision_summary(
    names: &dyn Fn(usize) -> String,
    options: &[usize],
    strengths: &[f64],
    selection: &Selection,
    ranked: &[(Relation, f64, Effect)],
) -> String {
    let label = |k: usize| quoted(names(options[k]));
    let first = match (selection.status, selection.selected) {
        (DecisionStatus::Resolved, Some(k)) => {
            let chosen = strengths[options[k]];
            let rest: Vec<f64> = (0..options.len())
                .filter(|&j| j != k)
                .map(|j| strengths[options[j]])
                .collect();
            let p = digits(chosen, &rest);
            let others: Vec<String> = (0..options.len())
                .filter(|&j| j != k)
                .map(|j| format!("{:.p$} for {}", strengths[options[j]], label(j)))
                .collect();
            if others.is_empty() {
                format!("The robot chose {} (strength {chosen:.p$}).", label(k))
            } else {
                format!(
                    "The robot chose {} (strength {chosen:.p$} against {}).",
                    label(k),
                    join(&others)
                )
            }
        }
        _ => {
            let tied: Vec<String> = selection.tied.iter().map(|&k| label(k)).collect();
            let at = selection
                .tied
                .first()
                .map_or(0.0, |&k| strengths[options[k]]);
            match selection.selected {
                Some(k) => format!(
                    "{} are tied at strength {at:.2}; the tie policy picks {}, but the robot \
                     should ask the users for more arguments to settle it.",
                    join(&tied),
                    label(k)
                ),
                None => format!(
                    "{} are tied at strength {at:.2}, so the robot should ask the users for more \
                     arguments before deciding.",
                    join(&tied)
                ),
            }
        }
    };
    match reasons(names, ranked) {
        Some(r) => format!("{first} {r}"),
        None => first,
    }
}

/// Summary of the strengths of a general QBAF's topics.
pub fn qbaf_summary(
    names: &dyn Fn(usize) -> String,
    topics: &[usize],
    strengths: &[f64],
    base: &[f64],
    ranked: &[(Relation, f64, Effect)],
) -> String {
    let Some(&t) = topics.first() else {
        return "Nothing was asked to be explained.".to_string();
    };
    let mut s = format!(
        "{} ends with strength {:.2}, starting from its base score {:.2}.",
        quoted(names(t)),
        strengths[t],
        base[t]
    );
    if let Some(r) = reasons(names, ranked) {
        s.push(' ');
        s.push_str(&r);
    }
    if topics.len() > 1 {
        let rest: Vec<String> = topics[1..]
            .iter()
            .map(|&o| format!("{} {:.2}", quoted(names(o)), strengths[o]))
            .collect();
        s.push_str(&format!(" The other strengths: {}.", join(&rest)));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_read_naturally() {
        let v = |xs: &[&str]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(join(&v(&[])), "");
        assert_eq!(join(&v(&["a"])), "a");
        assert_eq!(join(&v(&["a", "b"])), "a and b");
        assert_eq!(join(&v(&["a", "b", "c"])), "a, b and c");
    }

    #[test]
    fn close_strengths_get_more_decimals() {
        assert_eq!(digits(0.77, &[0.23]), 2);
        assert_eq!(digits(0.50495, &[0.49505]), 3);
        assert_eq!(digits(0.50001, &[0.49999]), 4);
    }

    #[test]
    fn tiny_effects_are_not_mentioned() {
        let names = |a: usize| format!("A{a}");
        let r = Relation {
            kind: RelationKind::Support,
            from: 0,
            to: 1,
        };
        let s = reasons(&names, &[(r, 0.001, Effect::Topic(1))]).unwrap();
        assert!(s.starts_with("No single argument"), "{s}");
        let s = reasons(&names, &[(r, 0.25, Effect::Topic(1))]).unwrap();
        assert_eq!(
            s,
            "What weighed most: \"A0\", which speaks for \"A1\" (+0.25 for \"A1\")."
        );
        // Two relations of one argument read as one reason with the summed effect.
        let m = Effect::Margin {
            chosen: 1,
            runner_up: 2,
        };
        let att = Relation {
            kind: RelationKind::Attack,
            from: 0,
            to: 2,
        };
        let s = reasons(&names, &[(r, 0.2, m), (att, 0.1, m)]).unwrap();
        assert_eq!(
            s,
            "What weighed most: \"A0\", which speaks for \"A1\" and against \"A2\" (+0.30 towards this choice)."
        );
    }
}
