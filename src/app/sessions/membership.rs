//! A shared observation is one fact: the interaction rules for a session that is a feature of an
//! interaction. Its own changes may not move an observation another feature shares (only the
//! interaction's change moves it in every feature at once), may not change the labels linking it
//! to the interaction, and it is not erased on its own.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use super::rules::DirectChange;
use crate::app::rejection::{RejectKind, Rejection};
use crate::app::session::Session;

/// Labels every session of an interaction carries beside the interaction's own: the
/// interaction's id and the feature's name (`GET /v1/sessions?label=interaction=<id>`).
pub const LINK_LABELS: [&str; 2] = ["interaction", "feature"];

/// A session that is a feature of an interaction, for its direct changes: the other features'
/// sessions, and which argument ids their frameworks have.
#[derive(Clone, Debug)]
pub struct Membership {
    pub interaction: String,
    pub feature: String,
    /// Argument id → the other features whose frameworks have it.
    pub others: BTreeMap<String, Vec<String>>,
    /// The other features' sessions (an erased one left out), as read before the change.
    pub siblings: BTreeMap<String, Arc<Session>>,
}

impl Membership {
    /// The membership of a session as feature `feature` of `interaction`, given the other
    /// features' sessions.
    pub fn of(interaction: &str, feature: &str, siblings: BTreeMap<String, Arc<Session>>) -> Self {
        let mut ids: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for (name, s) in siblings.iter().filter(|(name, _)| *name != feature) {
            for id in s.framework().qbaf().ids() {
                ids.entry(id.to_string()).or_default().push(name.clone());
            }
        }
        Self {
            interaction: interaction.to_string(),
            feature: feature.to_string(),
            others: ids,
            siblings,
        }
    }

    /// Refuses a direct change to `session` that would let the features' facts part: one that
    /// activates, deactivates or scores an argument another feature has, adds an argument under
    /// an id another feature has or a relation into such an argument, or changes the labels that
    /// link the session to its interaction. Preferences, the session's own arguments and other
    /// labels may change directly. Runs before the change is resolved, so that the refusal names
    /// the shared id even where the change would also be invalid for other reasons.
    pub fn check_direct(
        &self,
        session: &Session,
        change: &dyn DirectChange,
    ) -> Result<(), Rejection> {
        let ix = &self.interaction;
        for (field, id) in change.named() {
            let Some(features) = self.others.get(id) else {
                continue;
            };
            // An id this session lacks is the change's own error (unknown argument); an added
            // argument's id is new here by definition.
            if !field.starts_with("add_arguments")
                && session.framework().qbaf().index_of(id).is_none()
            {
                continue;
            }
            return Err(Rejection::new(
                RejectKind::SharedObservation,
                format!(
                    "{id} is one observation of interaction {ix}, shared with feature{} {}: \
                     change it with PATCH /v1/interactions/{ix}, which changes it in every \
                     feature at once",
                    if features.len() == 1 { "" } else { "s" },
                    features.join(", ")
                ),
            )
            .with_field(field)
            .with_argument(id));
        }
        if let Some(key) = change
            .label_keys()
            .into_iter()
            .find(|k| LINK_LABELS.contains(k))
        {
            return Err(Rejection::new(
                RejectKind::InteractionLabel,
                format!(
                    "the label {key:?} links this session to interaction {ix} as feature {}; \
                     it cannot be changed while the interaction lasts",
                    self.feature
                ),
            )
            .with_field(format!("labels.{key}")));
        }
        Ok(())
    }

    /// Refuses a direct change whose result would leave a shared observation active or scored
    /// differently from another feature, though it names none: an activation derived through the
    /// session's own arguments or relations (`T9` added as a supporter of `T1`). `field` is the
    /// change's field that can move an observation without naming it.
    pub fn check_facts(
        &self,
        before: &Session,
        field: &str,
        after: &Session,
    ) -> Result<(), Rejection> {
        let siblings: BTreeMap<String, &Session> = self
            .siblings
            .iter()
            .map(|(f, s)| (f.clone(), &**s))
            .collect();
        let (mut was, mut now) = (siblings.clone(), siblings);
        was.insert(self.feature.clone(), before);
        now.insert(self.feature.clone(), after);
        one_fact(&was, &now, field).map_err(|p| {
            let ix = &self.interaction;
            let mut refused = Rejection::new(
                RejectKind::SharedObservation,
                format!(
                    "{}; change shared observations with PATCH /v1/interactions/{ix}, which \
                     changes them in every feature at once",
                    p.detail
                ),
            )
            .with_field(field);
            refused.argument = p.argument;
            refused
        })
    }

    /// The refusal of erasing the session on its own: an interaction's sessions are erased with
    /// it, so that no interaction is left deciding with a feature missing.
    pub fn erasure_refused(&self) -> Rejection {
        let ix = &self.interaction;
        Rejection::new(
            RejectKind::InteractionFeature,
            format!(
                "this session is feature {} of interaction {ix}: erase the interaction (DELETE \
                 /v1/interactions/{ix}), which erases all its sessions with an erasure record each",
                self.feature
            ),
        )
    }
}

/// Refuses a change that leaves a shared argument (a non-option id several features have)
/// differently active or scored in two features, when the change touched it; `before` and
/// `after` are every feature's session before and after the change.
pub fn one_fact(
    before: &BTreeMap<String, &Session>,
    after: &BTreeMap<String, &Session>,
    field: &str,
) -> Result<(), Rejection> {
    type Fact = (bool, f64);
    let facts = |sessions: &BTreeMap<String, &Session>| {
        let mut facts: BTreeMap<String, BTreeMap<String, Fact>> = BTreeMap::new();
        for (feature, s) in sessions {
            let active: BTreeSet<String> = s.active_ids().into_iter().collect();
            let f = s.framework();
            for (id, score) in s.base_scores() {
                let is_option = f.qbaf().index_of(&id).is_some_and(|i| f.is_option(i));
                if !is_option {
                    let fact = (active.contains(&id), score);
                    facts.entry(id).or_default().insert(feature.clone(), fact);
                }
            }
        }
        facts
    };
    let (was, now) = (facts(before), facts(after));
    for (id, by_feature) in &now {
        let mut values = by_feature.values();
        let Some(first) = values.next() else { continue };
        let differs = values.any(|v| v != first);
        if differs && was.get(id) != Some(by_feature) {
            let lines: Vec<String> = by_feature
                .iter()
                .map(|(feature, (active, score))| {
                    let state = if *active { "active" } else { "inactive" };
                    format!("{state} with base score {score} in {feature}")
                })
                .collect();
            return Err(Rejection::new(
                RejectKind::ObservationConflict,
                format!(
                    "{id} is one observation shared by several features, but this change would \
                     leave it {}",
                    lines.join(", ")
                ),
            )
            .with_field(field)
            .with_argument(id.as_str()));
        }
    }
    Ok(())
}
