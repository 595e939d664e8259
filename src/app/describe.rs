//! One line in words per event of a session's log, for people reading the audit trail: argument
//! labels and user names instead of ids ("observed: Lost balance in the SPPB standing-balance
//! test"; "Caregiver now prefers Repeat the test"). Computed when an event is served, from the
//! event and its framework alone, so nothing about it is stored.

use std::collections::{BTreeMap, HashMap};

use super::session::{ArgumentDef, Change, Event, FrameworkDef};
use crate::explain::text::join;
use crate::mup::Sign;
use crate::qbaf::RelationKind;

/// The words for ids: argument labels (falling back to the id), argument owners and user labels.
#[derive(Clone, Debug, Default)]
pub struct Names {
    arguments: HashMap<String, (Option<String>, Option<String>)>,
    users: HashMap<String, String>,
    /// User ids in the framework's order (how people were introduced).
    user_order: Vec<String>,
    /// τ each argument starts with (the template's, or the one it was added with).
    initial: BTreeMap<String, f64>,
}

impl Names {
    /// The names of a framework and of the arguments sessions added to it.
    pub fn new(def: &FrameworkDef, added: &[ArgumentDef]) -> Self {
        let mut names = Names {
            users: def
                .users
                .iter()
                .filter_map(|u| Some((u.id.clone(), u.label.clone()?)))
                .collect(),
            user_order: def.users.iter().map(|u| u.id.clone()).collect(),
            ..Names::default()
        };
        for a in def.options.iter().chain(&def.arguments).chain(added) {
            names.learn(a);
        }
        names
    }

    /// Also the words of another revision's arguments the names do not have (those a migration
    /// deactivated are named by the revision that had them).
    pub fn also(&mut self, def: &FrameworkDef) {
        for a in def.options.iter().chain(&def.arguments) {
            if !self.arguments.contains_key(&a.id) {
                self.arguments
                    .insert(a.id.clone(), (a.label.clone(), a.owner.clone()));
            }
        }
    }

    fn learn(&mut self, a: &ArgumentDef) {
        self.arguments
            .insert(a.id.clone(), (a.label.clone(), a.owner.clone()));
        self.initial
            .insert(a.id.clone(), a.base_score.unwrap_or(0.5));
    }

    /// The argument's label, or its id.
    pub fn argument(&self, id: &str) -> String {
        match self.arguments.get(id) {
            Some((Some(label), _)) => label.clone(),
            _ => id.to_string(),
        }
    }

    /// The user's label, or their id as words ("Care recipient" for `care_recipient`): a person
    /// reads the line, not a program.
    pub fn user(&self, id: &str) -> String {
        self.users.get(id).cloned().unwrap_or_else(|| {
            let words = id.replace('_', " ");
            let mut chars = words.chars();
            match chars.next() {
                Some(c) => c.to_uppercase().chain(chars).collect(),
                None => words,
            }
        })
    }

    /// The words for an argument being put forward: task arguments are observed, a user's
    /// arguments are raised by that user.
    fn raised(&self, ids: &[String], how: &str) -> Vec<String> {
        // One clause per owner, in the order owners first appear.
        let mut groups: Vec<(Option<String>, Vec<String>)> = Vec::new();
        for id in ids {
            let owner = match self.arguments.get(id).and_then(|(_, o)| o.as_deref()) {
                Some(user) if self.user_order.iter().any(|u| u == user) => Some(user.to_string()),
                _ => None,
            };
            match groups.iter_mut().find(|g| g.0 == owner) {
                Some(g) => g.1.push(self.argument(id)),
                None => groups.push((owner, vec![self.argument(id)])),
            }
        }
        groups
            .into_iter()
            .map(|(owner, labels)| match (owner, how) {
                (None, "on") => format!("observed: {}", join(&labels)),
                (None, _) => format!("no longer observed: {}", join(&labels)),
                (Some(u), "on") => format!("{} argues: {}", self.user(&u), join(&labels)),
                (Some(u), _) => format!("{} withdraws: {}", self.user(&u), join(&labels)),
            })
            .collect()
    }
}

/// τ of every argument as the log goes on: the base scores before an event, so that a change
/// reads "0.5 → 0.8". Fold the events in version order with [`Scores::apply`].
#[derive(Clone, Debug, Default)]
pub struct Scores(BTreeMap<String, f64>);

impl Scores {
    /// The scores before the first event (the framework's).
    pub fn new(names: &Names) -> Self {
        Scores(names.initial.clone())
    }

    /// The scores after `change`.
    pub fn apply(&mut self, change: &Change) {
        for a in change.add_arguments.iter().flatten() {
            self.0.insert(a.id.clone(), a.base_score.unwrap_or(0.5));
        }
        for (id, &s) in change.base_scores.iter().flatten() {
            self.0.insert(id.clone(), s);
        }
    }

    pub fn get(&self, id: &str) -> Option<f64> {
        self.0.get(id).copied()
    }
}

/// A number as people write it: at most four decimals, no trailing zeros (0.5, 0.8125).
fn number(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The clauses saying what `change` does; `before` holds τ before it.
fn clauses(change: &Change, names: &Names, before: &Scores) -> Vec<String> {
    let mut out = Vec::new();
    // Issue 24: "framework revised r1 → r2; no longer in the framework: …".
    if let Some(switch) = &change.revision {
        match switch.from {
            Some(from) => out.push(format!("framework revised r{from} → r{}", switch.to)),
            None => out.push(format!("on framework revision r{}", switch.to)),
        }
        if !switch.deactivated.is_empty() {
            let labels: Vec<String> = switch
                .deactivated
                .iter()
                .map(|id| names.argument(id))
                .collect();
            out.push(format!(
                "no longer in the framework, so deactivated: {}",
                join(&labels)
            ));
        }
    }
    if let Some(args) = change.add_arguments.as_ref().filter(|a| !a.is_empty()) {
        let labels: Vec<String> = args.iter().map(|a| names.argument(&a.id)).collect();
        out.push(format!(
            "added argument{} {}",
            if args.len() == 1 { "" } else { "s" },
            join(&labels)
        ));
    }
    if let Some(rels) = change.add_relations.as_ref().filter(|r| !r.is_empty()) {
        let each: Vec<String> = rels
            .iter()
            .map(|r| {
                let verb = match r.kind {
                    RelationKind::Attack => "attacks",
                    RelationKind::Support => "supports",
                };
                format!(
                    "{} {verb} {}",
                    names.argument(&r.from),
                    names.argument(&r.to)
                )
            })
            .collect();
        out.push(format!("added: {}", join(&each)));
    }
    if let Some(ids) = change.deactivate.as_ref().filter(|d| !d.is_empty()) {
        out.extend(names.raised(ids, "off"));
    }
    if let Some(ids) = change.activate.as_ref().filter(|a| !a.is_empty()) {
        out.extend(names.raised(ids, "on"));
    }
    for (id, &to) in change.base_scores.iter().flatten() {
        let label = names.argument(id);
        match before.get(id) {
            Some(from) if from == to => {
                out.push(format!("{label}: base score stays {}", number(to)))
            }
            Some(from) => out.push(format!(
                "{label}: base score {} → {}",
                number(from),
                number(to)
            )),
            None => out.push(format!("{label}: base score {}", number(to))),
        }
    }
    // Users in the framework's order; unknown ones after them.
    let mut rows: Vec<_> = change.preferences.iter().flatten().collect();
    rows.sort_by_key(|(user, _)| {
        names
            .user_order
            .iter()
            .position(|u| u == *user)
            .unwrap_or(usize::MAX)
    });
    for (user, row) in rows {
        out.push(preference(names, user, row));
    }
    if let Some(s) = change.semantics {
        out.push(format!(
            "arguments now weighed with the {} semantics",
            semantics_name(s)
        ));
    }
    if let Some(p) = &change.tie_policy {
        out.push(match p {
            crate::mup::TiePolicy::Report => "ties are now reported".to_string(),
            crate::mup::TiePolicy::First => "ties now go to the first option".to_string(),
            crate::mup::TiePolicy::Prefer(o) => {
                format!("ties now go to {}", names.argument(o))
            }
        });
    }
    // "labelled room 3B, robot tiago-2; label subject removed"
    let labels = change.labels.iter().flatten();
    let set: Vec<String> = labels
        .clone()
        .filter_map(|(k, v)| v.as_ref().map(|v| format!("{k} {}", label_value(v))))
        .collect();
    let removed: Vec<String> = labels
        .filter(|(_, v)| v.is_none())
        .map(|(k, _)| k.clone())
        .collect();
    if !set.is_empty() {
        out.push(format!("labelled {}", set.join(", ")));
    }
    if !removed.is_empty() {
        out.push(format!(
            "label{} {} removed",
            if removed.len() == 1 { "" } else { "s" },
            join(&removed)
        ));
    }
    // Issue 25: "not known: Lost balance …, …"; an order as the user gave it.
    match change.unknown.as_deref() {
        Some([]) => out.push("every observation known".to_string()),
        Some(ids) => {
            let labels: Vec<String> = ids.iter().map(|id| names.argument(id)).collect();
            out.push(format!("not known: {}", join(&labels)));
        }
        None => {}
    }
    for (user, order) in change.orders.iter().flatten() {
        let by = change
            .extraction
            .as_deref()
            .map_or(String::new(), |f| format!(" (scored by {f})"));
        out.push(format!("{} orders {order}{by}", names.user(user)));
    }
    out
}

/// A semantics as the literature names it (not its wire id).
fn semantics_name(s: crate::qbaf::SemanticsKind) -> &'static str {
    use crate::qbaf::SemanticsKind::*;
    match s {
        QuadraticEnergy => "quadratic energy",
        DfQuad => "DF-QuAD",
        EulerBased => "Euler-based",
        MlpBased => "MLP-based",
        SquaredDfQuad => "squared DF-QuAD",
        EulerBasedTop => "Euler-based top",
    }
}

/// A label value as it reads in a description: quoted (JSON-escaped) when it holds a space, a
/// comma, a semicolon or a quote, so that it cannot read as more than one clause.
fn label_value(v: &str) -> String {
    if v.contains(|c: char| c.is_whitespace() || matches!(c, ',' | ';' | '"')) {
        serde_json::to_string(v).unwrap_or_else(|_| v.to_string())
    } else {
        v.to_string()
    }
}

/// "Caregiver now prefers Repeat the test", "... and is against Do not repeat the test",
/// "Care recipient is now indifferent".
fn preference(names: &Names, user: &str, row: &BTreeMap<String, Sign>) -> String {
    let of = |sign: Sign| -> Vec<String> {
        row.iter()
            .filter(|(_, s)| **s == sign)
            .map(|(o, _)| names.argument(o))
            .collect()
    };
    let (pro, con) = (of(Sign::Plus), of(Sign::Minus));
    let who = names.user(user);
    match (pro.is_empty(), con.is_empty()) {
        (true, true) => format!("{who} is now indifferent"),
        (false, true) => format!("{who} now prefers {}", join(&pro)),
        (true, false) => format!("{who} is now against {}", join(&con)),
        (false, false) => format!(
            "{who} now prefers {} and is against {}",
            join(&pro),
            join(&con)
        ),
    }
}

/// The event's line: what it did, clauses joined with "; ". `before` holds τ before the event.
pub fn describe(event: &Event, names: &Names, before: &Scores) -> String {
    let parts = clauses(&event.change, names, before);
    if event.version == 1 {
        if parts.is_empty() {
            "session created".to_string()
        } else {
            format!("session created; {}", parts.join("; "))
        }
    } else if parts.is_empty() {
        "no change".to_string()
    } else {
        parts.join("; ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::session::{RelationDef, SessionDecision, UserDef};
    use crate::mup::{Case, Decision, DecisionStatus, TiePolicy};
    use crate::qbaf::SemanticsKind;

    fn arg(id: &str, label: Option<&str>, owner: &str, score: f64) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(score),
            label: label.map(str::to_string),
            owner: Some(owner.into()),
            ..ArgumentDef::default()
        }
    }

    fn names() -> Names {
        let def = FrameworkDef {
            id: "f".into(),
            name: "f".into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![
                arg("r", Some("Repeat the test"), "option", 0.5),
                arg("not_r", Some("Do not repeat the test"), "option", 0.5),
            ],
            users: vec![
                UserDef {
                    id: "caregiver".into(),
                    label: Some("Caregiver".into()),
                },
                UserDef {
                    id: "care_recipient".into(),
                    label: None,
                },
            ],
            arguments: vec![
                arg("T1", Some("Risk of falling"), "task", 0.5),
                arg(
                    "T3",
                    Some("Lost balance in the SPPB standing-balance test"),
                    "task",
                    0.5,
                ),
                arg("T6", None, "task", 0.25),
                arg("CG1", Some("Packed schedule"), "caregiver", 0.9),
            ],
            relations: Vec::new(),
        };
        Names::new(&def, &[arg("X1", Some("Dizzy today"), "task", 0.4)])
    }

    fn event(version: i64, change: Change) -> Event {
        Event {
            version,
            time: "t".into(),
            actor: None,
            on_behalf_of: None,
            change,
            decision: SessionDecision {
                decision_id: "d".into(),
                decision: Decision {
                    status: DecisionStatus::Resolved,
                    selected: Some("r".into()),
                    tied: Vec::new(),
                    case: Case::Unclassified,
                    cases: Vec::new(),
                    warnings: Vec::new(),
                    candidates: vec!["r".into()],
                    strengths: BTreeMap::new(),
                    tie_policy: TiePolicy::Report,
                },
            },
        }
    }

    fn line(version: i64, change: Change) -> String {
        let n = names();
        describe(&event(version, change), &n, &Scores::new(&n))
    }

    fn ids(list: &[&str]) -> Option<Vec<String>> {
        Some(list.iter().map(|s| s.to_string()).collect())
    }

    #[test]
    fn activations_are_observations_or_a_users_arguments() {
        let c = Change {
            activate: ids(&["T3", "T6", "CG1"]),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "observed: Lost balance in the SPPB standing-balance test and T6; \
             Caregiver argues: Packed schedule"
        );
    }

    #[test]
    fn deactivations_say_no_longer() {
        let c = Change {
            deactivate: ids(&["T1", "CG1"]),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "no longer observed: Risk of falling; Caregiver withdraws: Packed schedule"
        );
    }

    #[test]
    fn base_scores_show_the_score_before_from_the_log() {
        let n = names();
        let mut scores = Scores::new(&n);
        let first = Change {
            base_scores: Some(BTreeMap::from([("T1".to_string(), 0.8)])),
            ..Change::default()
        };
        assert_eq!(
            describe(&event(2, first.clone()), &n, &scores),
            "Risk of falling: base score 0.5 → 0.8"
        );
        scores.apply(&first);
        let second = Change {
            base_scores: Some(BTreeMap::from([
                ("T1".to_string(), 0.8),
                ("X1".to_string(), 0.0625),
            ])),
            ..Change::default()
        };
        assert_eq!(
            describe(&event(3, second), &n, &scores),
            "Risk of falling: base score stays 0.8; Dizzy today: base score 0.4 → 0.0625"
        );
        // An argument the names do not know (never in the framework) still gets a line.
        let unknown = Change {
            base_scores: Some(BTreeMap::from([("Z".to_string(), 1.0)])),
            ..Change::default()
        };
        assert_eq!(describe(&event(4, unknown), &n, &scores), "Z: base score 1");
    }

    #[test]
    fn preferences_name_the_user_and_the_options() {
        let row = |r: Sign, not_r: Sign| {
            BTreeMap::from([("r".to_string(), r), ("not_r".to_string(), not_r)])
        };
        let c = Change {
            preferences: Some(BTreeMap::from([
                ("caregiver".to_string(), row(Sign::Plus, Sign::Zero)),
                ("care_recipient".to_string(), row(Sign::Minus, Sign::Plus)),
            ])),
            ..Change::default()
        };
        // Users in the framework's order; a user without a label is named by their id in words.
        assert_eq!(
            line(2, c),
            "Caregiver now prefers Repeat the test; \
             Care recipient now prefers Do not repeat the test and is against Repeat the test"
        );
        let c = Change {
            preferences: Some(BTreeMap::from([
                ("caregiver".to_string(), row(Sign::Zero, Sign::Zero)),
                ("care_recipient".to_string(), row(Sign::Minus, Sign::Zero)),
            ])),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "Caregiver is now indifferent; Care recipient is now against Repeat the test"
        );
    }

    #[test]
    fn additions_name_arguments_and_relations_by_label() {
        let c = Change {
            add_arguments: Some(vec![arg("X1", Some("Dizzy today"), "task", 0.4)]),
            add_relations: Some(vec![
                RelationDef {
                    kind: RelationKind::Attack,
                    from: "X1".into(),
                    to: "r".into(),
                },
                RelationDef {
                    kind: RelationKind::Support,
                    from: "X1".into(),
                    to: "not_r".into(),
                },
            ]),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "added argument Dizzy today; added: Dizzy today attacks Repeat the test and \
             Dizzy today supports Do not repeat the test"
        );
    }

    #[test]
    fn semantics_and_tie_policies_in_words() {
        let c = Change {
            semantics: Some(SemanticsKind::DfQuad),
            tie_policy: Some(TiePolicy::Prefer("not_r".into())),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "arguments now weighed with the DF-QuAD semantics; ties now go to Do not repeat the test"
        );
        let first = Change {
            tie_policy: Some(TiePolicy::First),
            ..Change::default()
        };
        assert_eq!(line(2, first), "ties now go to the first option");
        let report = Change {
            tie_policy: Some(TiePolicy::Report),
            ..Change::default()
        };
        assert_eq!(line(2, report), "ties are now reported");
    }

    #[test]
    fn label_changes_say_what_was_set_and_removed() {
        let c = Change {
            labels: Some(BTreeMap::from([
                ("room".to_string(), Some("4A".to_string())),
                ("robot".to_string(), Some("tiago-2".to_string())),
                ("bed".to_string(), None),
            ])),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "labelled robot tiago-2, room 4A; label bed removed"
        );
        let created = Change {
            labels: Some(BTreeMap::from([(
                "room".to_string(),
                Some("3B".to_string()),
            )])),
            ..Change::default()
        };
        assert_eq!(line(1, created), "session created; labelled room 3B");
        let tricky = Change {
            labels: Some(BTreeMap::from([(
                "note".to_string(),
                Some("he said \"hi\"; ok".to_string()),
            )])),
            ..Change::default()
        };
        assert_eq!(line(2, tricky), r#"labelled note "he said \"hi\"; ok""#);
    }

    #[test]
    fn creation_and_empty_changes() {
        assert_eq!(line(1, Change::default()), "session created");
        let c = Change {
            activate: ids(&["T1"]),
            ..Change::default()
        };
        assert_eq!(line(1, c), "session created; observed: Risk of falling");
        assert_eq!(line(2, Change::default()), "no change");
    }

    #[test]
    fn several_changes_in_one_event_are_joined_in_a_fixed_order() {
        let c = Change {
            activate: ids(&["T1"]),
            deactivate: ids(&["T3"]),
            base_scores: Some(BTreeMap::from([("CG1".to_string(), 0.5)])),
            semantics: Some(SemanticsKind::EulerBased),
            ..Change::default()
        };
        assert_eq!(
            line(2, c),
            "no longer observed: Lost balance in the SPPB standing-balance test; \
             observed: Risk of falling; Packed schedule: base score 0.9 → 0.5; \
             arguments now weighed with the Euler-based semantics"
        );
    }

    #[test]
    fn numbers_read_like_people_write_them() {
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(1.0), "1");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(0.123456), "0.1235");
    }
}
