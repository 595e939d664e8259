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

/// The grammatical mood of a sentence: what happened (a decision made, an event's change) or what
/// would happen (a change only tried, with what-if).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mood {
    Indicative,
    Hypothetical,
}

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

/// A [`decision_summary`] of a state a change set would lead to (what-if), in the conditional:
/// "The robot would choose …", "… would be tied …; the tie policy would pick …" ("What weighed
/// most" reads in either mood).
pub fn hypothetical_summary(summary: &str) -> String {
    outside_quotes(
        summary,
        &[
            ("The robot chose ", "The robot would choose "),
            (" are tied at strength ", " would be tied at strength "),
            ("; the tie policy picks ", "; the tie policy would pick "),
        ],
    )
}

/// A [`short`] form of a state a change set would lead to (what-if), in the conditional: `Do not
/// repeat the test, because I would observe "Lost balance", even though the caregiver would say
/// "Allow retaking tests".`, cut to [`SHORT_WORDS`] words.
pub fn hypothetical_short(short: &str) -> String {
    cut(&outside_quotes(
        short,
        &[
            ("because I observed ", "because I would observe "),
            ("though I observed ", "though I would observe "),
            (" said ", " would say "),
            (" are tied; ", " would be tied; "),
        ],
    ))
}

/// `s` with the first occurrence of each `(from, to)` replaced, outside the quoted labels only (a
/// label is a name and is never rewritten).
fn outside_quotes(s: &str, replacements: &[(&str, &str)]) -> String {
    let mut done = vec![false; replacements.len()];
    s.split('"')
        .enumerate()
        .map(|(i, part)| {
            let mut part = part.to_string();
            if i % 2 == 0 {
                for (k, (from, to)) in replacements.iter().enumerate() {
                    if !done[k] && part.contains(from) {
                        part = part.replacen(from, to, 1);
                        done[k] = true;
                    }
                }
            }
            part
        })
        .collect::<Vec<_>>()
        .join("\"")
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

/// Who raised an argument, for people: the robot's observation (owner `task`), a user ("the
/// caregiver" from `caregiver`), or nobody known.
pub fn raised_by(owner: Option<&str>) -> Option<String> {
    match owner {
        Some("task") => Some("the robot's observation".to_string()),
        Some("option") | None => None,
        Some(user) => Some(format!("the {}", user.replace('_', " "))),
    }
}

/// `the caregiver's "Allow retaking tests"`, `the robot's observation "Lost balance"`.
pub fn owned(owner: Option<&str>, label: &str) -> String {
    match raised_by(owner) {
        Some(who) if who.ends_with("observation") => format!("{who} {}", quoted(label.to_string())),
        Some(who) => format!("{who}'s {}", quoted(label.to_string())),
        None => quoted(label.to_string()),
    }
}

/// The words of the argument attributions: what spoke for the chosen option and what the robot
/// chose it despite, each argument with who raised it. `reasons` are `(owner, label, effect)`
/// with the effect on the margin of the choice (positive: for it), largest first.
pub fn for_and_despite(choice: Option<&str>, reasons: &[(Option<String>, String, f64)]) -> String {
    let pick = |positive: bool| -> Vec<String> {
        reasons
            .iter()
            .filter(|r| r.2.abs() >= NOTABLE && (r.2 > 0.0) == positive)
            .take(MENTION)
            .map(|(o, l, e)| format!("{} ({e:+.2})", owned(o.as_deref(), l)))
            .collect()
    };
    let (pro, con) = (pick(true), pick(false));
    let Some(choice) = choice else {
        return "No option was chosen, so nothing spoke for a choice.".to_string();
    };
    let mut s = if pro.is_empty() {
        format!(
            "Nothing spoke noticeably for {}.",
            quoted(choice.to_string())
        )
    } else {
        format!("For {}: {}.", quoted(choice.to_string()), join(&pro))
    };
    if !con.is_empty() {
        s.push_str(&format!(" Despite {}.", join(&con)));
    }
    s
}

/// At most this many words in [`short`] (for the robot to say aloud).
pub const SHORT_WORDS: usize = 25;

/// A spoken form of a decision, in the robot's voice, one sentence: `Do not repeat the test,
/// because I observed "Lost balance", even though the caregiver said "Allow retaking tests".`
/// Labels are quoted as written (never lower-cased into the sentence: a label is a name, not a
/// phrase to paste), cut to [`SHORT_WORDS`] words.
pub fn short(
    choice: Option<&str>,
    tied: &[String],
    reasons: &[(Option<String>, String, f64)],
) -> String {
    let spoken = |owner: Option<&str>, label: &str| {
        let label = quoted(label.to_string());
        match owner {
            Some("task") => format!("I observed {label}"),
            Some("option") | None => format!("of {label}"),
            Some(user) => format!("the {} said {label}", user.replace('_', " ")),
        }
    };
    let notable = |positive: bool| {
        reasons
            .iter()
            .find(|r| r.2.abs() >= NOTABLE && (r.2 > 0.0) == positive)
            .map(|(o, l, _)| spoken(o.as_deref(), l))
    };
    let full = match choice {
        Some(c) => {
            let mut s = c.trim_end_matches('.').to_string();
            if let Some(p) = notable(true) {
                s.push_str(&format!(", because {p}"));
            }
            if let Some(d) = notable(false) {
                // "even though of X" does not read: an owner-less argument is named alone.
                let d = d.strip_prefix("of ").map_or(d.clone(), str::to_string);
                let both = format!("{s}, even though {d}.");
                // Too long to say whole: the reason alone, rather than a label cut off mid-way.
                if both.split_whitespace().count() <= SHORT_WORDS {
                    return both;
                }
            }
            s.push('.');
            s
        }
        None => format!("{} are tied; please give me more arguments.", join(tied)),
    };
    cut(&full)
}

/// `s` itself when it has at most [`SHORT_WORDS`] words, else its first words and "…".
pub fn cut(s: &str) -> String {
    let words: Vec<&str> = s.split_whitespace().collect();
    if words.len() <= SHORT_WORDS {
        s.to_string()
    } else {
        format!(
            "{}…",
            words[..SHORT_WORDS]
                .join(" ")
                .trim_end_matches([',', '.', ';'])
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owners_are_named() {
        assert_eq!(
            owned(Some("task"), "Lost balance"),
            "the robot's observation \"Lost balance\""
        );
        assert_eq!(
            owned(Some("care_recipient"), "No time"),
            "the care recipient's \"No time\""
        );
        assert_eq!(owned(None, "X"), "\"X\"");
        let r = vec![
            (Some("task".to_string()), "Lost balance".to_string(), 0.3),
            (
                Some("caregiver".to_string()),
                "Allow retaking".to_string(),
                -0.1,
            ),
        ];
        assert_eq!(
            for_and_despite(Some("Do not repeat"), &r),
            "For \"Do not repeat\": the robot's observation \"Lost balance\" (+0.30). Despite the caregiver's \"Allow retaking\" (-0.10)."
        );
        assert_eq!(
            short(Some("Do not repeat"), &[], &r),
            "Do not repeat, because I observed \"Lost balance\", even though the caregiver said \"Allow retaking\"."
        );
    }

    #[test]
    fn the_short_form_has_at_most_25_words() {
        let long = "word ".repeat(40);
        let r = vec![(Some("task".to_string()), long.clone(), 0.3)];
        let s = short(Some(&long), &[], &r);
        assert!(s.split_whitespace().count() <= SHORT_WORDS, "{s}");
        let s = short(None, &["\"a\"".to_string(), "\"b\"".to_string()], &[]);
        assert_eq!(
            s,
            "\"a\" and \"b\" are tied; please give me more arguments."
        );
    }

    #[test]
    fn a_tried_change_summarises_in_the_conditional() {
        let chose = "The robot chose \"Do not repeat\" (strength 0.505 against 0.495 for \"Repeat\"). What weighed most: \"Lost balance\", which speaks for \"Do not repeat\" (+0.30 towards this choice).";
        assert_eq!(
            hypothetical_summary(chose),
            "The robot would choose \"Do not repeat\" (strength 0.505 against 0.495 for \"Repeat\"). What weighed most: \"Lost balance\", which speaks for \"Do not repeat\" (+0.30 towards this choice)."
        );
        let tie = "\"a\" and \"b\" are tied at strength 0.50; the tie policy picks \"a\", but the robot should ask the users for more arguments to settle it.";
        assert_eq!(
            hypothetical_summary(tie),
            "\"a\" and \"b\" would be tied at strength 0.50; the tie policy would pick \"a\", but the robot should ask the users for more arguments to settle it."
        );
    }

    #[test]
    fn a_tried_change_speaks_in_the_conditional_and_leaves_labels_alone() {
        let said = "Do not repeat, because I observed \"Lost balance\", even though the caregiver said \"Nurse said repeat\".";
        assert_eq!(
            hypothetical_short(said),
            "Do not repeat, because I would observe \"Lost balance\", even though the caregiver would say \"Nurse said repeat\"."
        );
        assert_eq!(
            hypothetical_short("\"a\" and \"b\" are tied; please give me more arguments."),
            "\"a\" and \"b\" would be tied; please give me more arguments."
        );
        // A label that reads like the template is a name, not a sentence.
        assert_eq!(
            hypothetical_summary(
                "The robot chose \"The robot chose \" (strength 0.60 against 0.40 for \"b\")."
            ),
            "The robot would choose \"The robot chose \" (strength 0.60 against 0.40 for \"b\")."
        );
    }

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
