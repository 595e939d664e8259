//! What changed from one framework revision to the next (issue 24): the summary a revision list
//! shows beside who made it and why, computed from the two stored definitions.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::session::{ArgumentDef, FrameworkDef, RelationDef};

/// Ids added, removed and changed in one list of a framework.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct IdChanges {
    pub added: Vec<String>,
    pub removed: Vec<String>,
    /// Present in both, with a different definition.
    pub changed: Vec<String>,
}

impl IdChanges {
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty() && self.changed.is_empty()
    }
}

/// A relation by its type and ends, as `"attack a -> b"`.
fn relation_key(r: &RelationDef) -> String {
    let kind = match r.kind {
        crate::qbaf::RelationKind::Attack => "attack",
        crate::qbaf::RelationKind::Support => "support",
    };
    format!("{kind} {} -> {}", r.from, r.to)
}

/// Everything that differs between two revisions of a framework.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameworkDiff {
    pub options: IdChanges,
    pub users: IdChanges,
    /// Non-option arguments (a base score change alone is in `base_scores` too).
    pub arguments: IdChanges,
    /// Relations added and removed (a relation is its type and ends, so none "changes").
    pub relations: IdChanges,
    /// Arguments and options present in both whose base score differs: id → (before, after).
    pub base_scores: BTreeMap<String, (f64, f64)>,
    /// Name, description, default semantics or tie policy.
    pub settings: Vec<&'static str>,
}

impl FrameworkDiff {
    pub fn is_empty(&self) -> bool {
        self.options.is_empty()
            && self.users.is_empty()
            && self.arguments.is_empty()
            && self.relations.is_empty()
            && self.base_scores.is_empty()
            && self.settings.is_empty()
    }
}

fn by_id(list: &[ArgumentDef]) -> BTreeMap<&str, &ArgumentDef> {
    list.iter().map(|a| (a.id.as_str(), a)).collect()
}

/// Added, removed and changed between two keyed lists, each in the order of its revision.
fn changes<'a, T: PartialEq + 'a>(
    before: impl IntoIterator<Item = (String, &'a T)>,
    after: impl IntoIterator<Item = (String, &'a T)>,
) -> IdChanges {
    let before: Vec<(String, &T)> = before.into_iter().collect();
    let after: Vec<(String, &T)> = after.into_iter().collect();
    let old: BTreeMap<&str, &T> = before.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let new: BTreeSet<&str> = after.iter().map(|(k, _)| k.as_str()).collect();
    let mut c = IdChanges::default();
    for (k, v) in &after {
        match old.get(k.as_str()) {
            None => c.added.push(k.clone()),
            Some(o) if *o != *v => c.changed.push(k.clone()),
            Some(_) => {}
        }
    }
    c.removed = before
        .iter()
        .filter(|(k, _)| !new.contains(k.as_str()))
        .map(|(k, _)| k.clone())
        .collect();
    c
}

/// What `after` changes of `before`.
pub fn diff(before: &FrameworkDef, after: &FrameworkDef) -> FrameworkDiff {
    fn args(l: &[ArgumentDef]) -> Vec<(String, &ArgumentDef)> {
        l.iter().map(|a| (a.id.clone(), a)).collect()
    }
    fn rels(l: &[RelationDef]) -> Vec<(String, &RelationDef)> {
        l.iter().map(|r| (relation_key(r), r)).collect()
    }
    fn users(d: &FrameworkDef) -> Vec<(String, &super::session::UserDef)> {
        d.users.iter().map(|u| (u.id.clone(), u)).collect()
    }
    let old = by_id(&before.options)
        .into_iter()
        .chain(by_id(&before.arguments))
        .collect::<BTreeMap<_, _>>();
    let mut base_scores = BTreeMap::new();
    for a in after.options.iter().chain(&after.arguments) {
        if let Some(o) = old.get(a.id.as_str()) {
            let (b, n) = (o.base_score.unwrap_or(0.5), a.base_score.unwrap_or(0.5));
            if b != n {
                base_scores.insert(a.id.clone(), (b, n));
            }
        }
    }
    let mut settings = Vec::new();
    if before.name != after.name {
        settings.push("name");
    }
    if before.description != after.description {
        settings.push("description");
    }
    if before.semantics() != after.semantics() {
        settings.push("semantics");
    }
    if before.tie_policy() != after.tie_policy() {
        settings.push("tie_policy");
    }
    FrameworkDiff {
        options: changes(args(&before.options), args(&after.options)),
        users: changes(users(before), users(after)),
        arguments: changes(args(&before.arguments), args(&after.arguments)),
        relations: changes(rels(&before.relations), rels(&after.relations)),
        base_scores,
        settings,
    }
}

impl FrameworkDiff {
    /// The diff in one sentence, for the revision list and the viewer.
    pub fn sentence(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut list = |what: &str, c: &IdChanges| {
            for (verb, ids) in [
                ("added", &c.added),
                ("removed", &c.removed),
                ("changed", &c.changed),
            ] {
                if !ids.is_empty() {
                    let plural = if ids.len() == 1 { "" } else { "s" };
                    parts.push(format!("{verb} {what}{plural} {}", ids.join(", ")));
                }
            }
        };
        list("option", &self.options);
        list("user", &self.users);
        let arguments = IdChanges {
            // A base score change is said below with its numbers.
            changed: self
                .arguments
                .changed
                .iter()
                .filter(|id| !self.base_scores.contains_key(*id))
                .cloned()
                .collect(),
            ..self.arguments.clone()
        };
        list("argument", &arguments);
        list("relation", &self.relations);
        for (id, (before, after)) in &self.base_scores {
            parts.push(format!("base score of {id} {before} → {after}"));
        }
        for s in &self.settings {
            parts.push(format!("changed its {}", s.replace('_', " ")));
        }
        if parts.is_empty() {
            return "Only the test cases changed.".to_string();
        }
        let mut text = parts.join("; ");
        if let Some(first) = text.get(..1) {
            text = first.to_uppercase() + &text[1..];
        }
        text + "."
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::session::UserDef;
    use crate::qbaf::RelationKind;

    fn arg(id: &str, score: f64) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(score),
            owner: Some("u".into()),
            ..ArgumentDef::default()
        }
    }

    fn def(arguments: Vec<ArgumentDef>, relations: Vec<(&str, &str)>) -> FrameworkDef {
        FrameworkDef {
            id: "f".into(),
            name: "f".into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![arg("o1", 0.5), arg("o2", 0.5)],
            users: vec![UserDef {
                id: "u".into(),
                label: None,
            }],
            arguments,
            relations: relations
                .into_iter()
                .map(|(from, to)| RelationDef {
                    kind: RelationKind::Support,
                    from: from.into(),
                    to: to.into(),
                })
                .collect(),
        }
    }

    #[test]
    fn a_diff_names_what_was_added_removed_and_changed() {
        let before = def(vec![arg("a", 0.5), arg("b", 0.5)], vec![("a", "o1")]);
        let mut after = def(vec![arg("a", 0.7), arg("c", 0.5)], vec![("c", "o2")]);
        after.name = "renamed".into();
        let d = diff(&before, &after);
        assert_eq!(d.arguments.added, ["c"]);
        assert_eq!(d.arguments.removed, ["b"]);
        assert_eq!(d.arguments.changed, ["a"]);
        assert_eq!(d.base_scores, BTreeMap::from([("a".into(), (0.5, 0.7))]));
        assert_eq!(d.relations.added, ["support c -> o2"]);
        assert_eq!(d.relations.removed, ["support a -> o1"]);
        assert!(d.options.is_empty() && d.users.is_empty());
        assert_eq!(d.settings, ["name"]);
        assert_eq!(
            d.sentence(),
            "Added argument c; removed argument b; added relation support c -> o2; removed \
             relation support a -> o1; base score of a 0.5 → 0.7; changed its name."
        );
        assert!(diff(&before, &before).is_empty());
    }
}
