//! MUPCR (paper Alg. 1) with the tie policies g of Alg. 2 (SPEC §5).

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::conflict::{Case, Classification, classify};
use super::preferences::{Profile, Sign};

/// Strengths within this distance of the maximum tie: strict equality is what the paper uses, the
/// tolerance only absorbs floating-point noise.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// The function g applied to the maximising options.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum TiePolicy {
    /// Report the tie (`selected: null`): the robot should ask the users for more arguments.
    #[default]
    Report,
    /// The first tied option in the framework's option order.
    First,
    /// A declared safe default (an option id) when it is among the tied, else `First`.
    Prefer(String),
}

/// A `prefer:<option_id>` tie policy whose option is not one of the framework's options.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("prefer:{option} names no option (the options are {})", options.join(", "))]
pub struct UnknownPreferredOption {
    /// The option the policy names.
    pub option: String,
    /// The framework's options, in option order.
    pub options: Vec<String>,
}

impl TiePolicy {
    /// SPEC §5: `prefer:<option_id>` must name one of the framework's options (`option_ids`, in
    /// option order); `report` and `first` always pass. The one home of this rule: framework
    /// templates, sessions, `/v1/evaluate` and the CLI all check a policy with it.
    pub fn check(&self, option_ids: &[&str]) -> Result<(), UnknownPreferredOption> {
        match self {
            TiePolicy::Prefer(o) if !option_ids.contains(&o.as_str()) => {
                Err(UnknownPreferredOption {
                    option: o.clone(),
                    options: option_ids.iter().map(|&id| id.to_string()).collect(),
                })
            }
            _ => Ok(()),
        }
    }
}

impl fmt::Display for TiePolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TiePolicy::Report => f.write_str("report"),
            TiePolicy::First => f.write_str("first"),
            TiePolicy::Prefer(o) => write!(f, "prefer:{o}"),
        }
    }
}

impl FromStr for TiePolicy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "report" => Ok(TiePolicy::Report),
            "first" => Ok(TiePolicy::First),
            _ => match s.strip_prefix("prefer:") {
                Some(o) if !o.is_empty() => Ok(TiePolicy::Prefer(o.to_string())),
                _ => Err(format!(
                    "tie policy must be \"report\", \"first\" or \"prefer:<option_id>\", not {s:?}"
                )),
            },
        }
    }
}

impl Serialize for TiePolicy {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for TiePolicy {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// Whether MUPCR found a unique maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DecisionStatus {
    Resolved,
    Tie,
}

/// MUPCR's outcome over option positions (0..|O| in framework order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Selection {
    pub status: DecisionStatus,
    pub selected: Option<usize>,
    /// Options sharing the maximum strength (empty when resolved).
    pub tied: Vec<usize>,
    pub candidates: Vec<usize>,
    pub classification: Classification,
}

/// Alg. 1: classify p̂, pick the candidate set, maximise σ over it, apply the tie policy.
/// `strengths[k]` is σ of option k; `option_ids` resolves `prefer:` policies.
pub fn mupcr(
    strengths: &[f64],
    profile: &Profile,
    policy: &TiePolicy,
    option_ids: &[&str],
) -> Selection {
    let classification = classify(profile);
    let all: Vec<usize> = (0..strengths.len()).collect();
    let candidates = match classification.case {
        c if c.is_conflict_like() => all.clone(),
        Case::NC1 => {
            let plus = profile.options_with(Sign::Plus);
            let zero = profile.options_with(Sign::Zero);
            if !plus.is_empty() {
                plus
            } else if !zero.is_empty() {
                zero
            } else {
                profile.options_with(Sign::Minus)
            }
        }
        Case::NC2 => profile.options_with(Sign::Plus),
        _ => {
            let minus = profile.options_with(Sign::Minus);
            profile
                .options_with(Sign::Zero)
                .into_iter()
                .filter(|o| !minus.contains(o))
                .collect()
        }
    };
    let candidates = if candidates.is_empty() {
        all
    } else {
        candidates
    };
    let max = candidates
        .iter()
        .map(|&o| strengths[o])
        .fold(f64::NEG_INFINITY, f64::max);
    let top: Vec<usize> = candidates
        .iter()
        .copied()
        .filter(|&o| strengths[o] >= max - TIE_TOLERANCE)
        .collect();
    let (status, selected, tied) = if top.len() == 1 {
        (DecisionStatus::Resolved, Some(top[0]), Vec::new())
    } else {
        let pick = match policy {
            TiePolicy::Report => None,
            TiePolicy::First => top.first().copied(),
            TiePolicy::Prefer(id) => top
                .iter()
                .copied()
                .find(|&o| option_ids.get(o) == Some(&id.as_str()))
                .or(top.first().copied()),
        };
        (DecisionStatus::Tie, pick, top)
    };
    Selection {
        status,
        selected,
        tied,
        candidates,
        classification,
    }
}

/// Something the decision's consumer should know, e.g. an inconsistent user (SPEC §5).
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// Machine-readable kind, e.g. `inconsistent_user`.
    pub kind: String,
    /// The user concerned.
    pub user: Option<String>,
    /// The option concerned.
    pub option: Option<String>,
    /// The user's preference for that option.
    pub preference: Option<Sign>,
    /// A sentence for people.
    pub message: String,
}

/// A MUPCR decision, with options named by id.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub status: DecisionStatus,
    /// The chosen option; null when tied and the tie policy is `report`.
    pub selected: Option<String>,
    /// Option ids sharing the maximum strength (empty when resolved).
    pub tied: Vec<String>,
    /// The case MUPCR used: C.1-C.3, NC.1-NC.3 or unclassified.
    pub case: Case,
    /// Every matching conflict case (empty when none).
    pub cases: Vec<Case>,
    pub warnings: Vec<Warning>,
    /// The option set MUPCR maximised over.
    pub candidates: Vec<String>,
    /// Option strengths.
    pub strengths: BTreeMap<String, f64>,
    /// The tie policy applied.
    pub tie_policy: TiePolicy,
}

impl Decision {
    /// Names the options of a [`Selection`].
    pub fn new(
        selection: &Selection,
        option_ids: &[&str],
        strengths: &[f64],
        policy: &TiePolicy,
        warnings: Vec<Warning>,
    ) -> Self {
        let name = |o: &usize| option_ids[*o].to_string();
        Decision {
            status: selection.status,
            selected: selection.selected.as_ref().map(name),
            tied: selection.tied.iter().map(name).collect(),
            case: selection.classification.case,
            cases: selection.classification.cases.clone(),
            warnings,
            candidates: selection.candidates.iter().map(name).collect(),
            strengths: option_ids
                .iter()
                .zip(strengths)
                .map(|(id, s)| (id.to_string(), *s))
                .collect(),
            tie_policy: policy.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(rows: &[&str]) -> Profile {
        let m = rows.first().map_or(2, |r| r.len());
        let mut p = Profile::new((0..rows.len()).map(|i| format!("u{i}")).collect(), m);
        for (i, row) in rows.iter().enumerate() {
            for (o, c) in row.chars().enumerate() {
                p.set(i, o, c.to_string().parse().unwrap());
            }
        }
        p
    }

    const IDS: [&str; 3] = ["a", "b", "c"];

    #[test]
    fn conflict_maximises_over_all_options() {
        let s = mupcr(
            &[0.4, 0.6],
            &profile(&["+0", "-+"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!(s.status, DecisionStatus::Resolved);
        assert_eq!(s.selected, Some(1));
        assert_eq!(s.candidates, vec![0, 1]);
    }

    #[test]
    fn nc_candidate_sets() {
        // NC.1 with a shared +: only that option is a candidate, even if weaker.
        let s = mupcr(
            &[0.2, 0.9],
            &profile(&["+0", "+0"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!(
            (s.classification.case, s.candidates.clone(), s.selected),
            (Case::NC1, vec![0], Some(0))
        );
        // NC.1 all indifferent: O⁰.
        let s = mupcr(
            &[0.2, 0.9],
            &profile(&["00", "00"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!((s.candidates.clone(), s.selected), (vec![0, 1], Some(1)));
        // NC.1 all −: O⁰ empty, O⁻.
        let s = mupcr(
            &[0.2, 0.9],
            &profile(&["--", "--"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!((s.candidates.clone(), s.selected), (vec![0, 1], Some(1)));
        // NC.2: O⁺.
        let s = mupcr(
            &[0.2, 0.9],
            &profile(&["+0", "00"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!((s.classification.case, s.selected), (Case::NC2, Some(0)));
        // NC.3: O⁰ \ O⁻.
        let s = mupcr(
            &[0.2, 0.9, 0.5],
            &profile(&["0-0", "000"]),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!(
            (s.classification.case, s.candidates.clone(), s.selected),
            (Case::NC3, vec![0, 2], Some(2))
        );
        // No users: NC.1 with every set empty falls back to O.
        let s = mupcr(
            &[0.2, 0.9],
            &Profile::new(vec![], 2),
            &TiePolicy::Report,
            &IDS,
        );
        assert_eq!(
            (s.classification.case, s.candidates.clone(), s.selected),
            (Case::NC1, vec![0, 1], Some(1))
        );
    }

    #[test]
    fn tie_policies() {
        let p = profile(&["+0", "-+"]);
        let tied = [0.5, 0.5 + 1e-12, 0.1];
        let s = mupcr(&tied, &profile(&["+00", "-+0"]), &TiePolicy::Report, &IDS);
        assert_eq!(
            (s.status, s.selected, s.tied.clone()),
            (DecisionStatus::Tie, None, vec![0, 1])
        );
        let s = mupcr(&tied, &profile(&["+00", "-+0"]), &TiePolicy::First, &IDS);
        assert_eq!((s.status, s.selected), (DecisionStatus::Tie, Some(0)));
        let s = mupcr(
            &tied,
            &profile(&["+00", "-+0"]),
            &TiePolicy::Prefer("b".into()),
            &IDS,
        );
        assert_eq!(s.selected, Some(1));
        // The preferred default is not among the tied: first.
        let s = mupcr(
            &tied,
            &profile(&["+00", "-+0"]),
            &TiePolicy::Prefer("c".into()),
            &IDS,
        );
        assert_eq!(s.selected, Some(0));
        // Outside the tolerance there is no tie.
        let s = mupcr(&[0.5, 0.5 + 1e-8], &p, &TiePolicy::Report, &IDS);
        assert_eq!((s.status, s.selected), (DecisionStatus::Resolved, Some(1)));
    }

    #[test]
    fn tie_policy_strings() {
        assert_eq!(
            "prefer:not_r".parse(),
            Ok(TiePolicy::Prefer("not_r".into()))
        );
        assert!("prefer:".parse::<TiePolicy>().is_err());
        assert!("random".parse::<TiePolicy>().is_err());
        assert_eq!(TiePolicy::Prefer("x".into()).to_string(), "prefer:x");
    }

    #[test]
    fn tie_policy_check_needs_a_known_option() {
        let ids = ["r", "not_r"];
        assert_eq!(TiePolicy::Report.check(&ids), Ok(()));
        assert_eq!(TiePolicy::First.check(&ids), Ok(()));
        assert_eq!(TiePolicy::Prefer("not_r".into()).check(&ids), Ok(()));
        let err = TiePolicy::Prefer("maybe".into()).check(&ids).unwrap_err();
        assert_eq!(
            err,
            UnknownPreferredOption {
                option: "maybe".into(),
                options: vec!["r".into(), "not_r".into()],
            }
        );
        assert_eq!(
            err.to_string(),
            "prefer:maybe names no option (the options are r, not_r)"
        );
    }
}
