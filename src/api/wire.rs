//! Wire shapes of the core's results: the JSON the API and the CLI print, with their OpenAPI
//! schemas, converted from the core's values once. The core itself knows nothing of either.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::explain::{self, Method};
use crate::mup::{self, Case, DecisionStatus, Sign, TiePolicy};
use crate::qbaf::RelationKind;

/// user id → option id → sign: every user's preferences (p̂ in the paper, Sec. 4.2.1). In a
/// request, options missing from a user's row mean `"0"`; a session shows every option.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(transparent)]
#[schema(
    value_type = BTreeMap<String, BTreeMap<String, Sign>>,
    example = json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
)]
pub struct Preferences(pub BTreeMap<String, BTreeMap<String, Sign>>);

impl<'a> IntoIterator for &'a Preferences {
    type Item = (&'a String, &'a BTreeMap<String, Sign>);
    type IntoIter = std::collections::btree_map::Iter<'a, String, BTreeMap<String, Sign>>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl std::ops::Deref for Preferences {
    type Target = BTreeMap<String, BTreeMap<String, Sign>>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

/// Something the decision's consumer should know, e.g. an inconsistent user (SPEC §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DecisionWarning {
    /// Machine-readable kind, e.g. `inconsistent_user`.
    pub kind: String,
    /// The user concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub user: Option<String>,
    /// The option concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub option: Option<String>,
    /// The user's preference for that option.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub preference: Option<Sign>,
    /// A sentence for people.
    pub message: String,
}

/// A MUPCR decision as the API shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Decision {
    pub status: DecisionStatus,
    /// The chosen option; null when tied and the tie policy is `report`.
    #[schema(required = true)]
    pub selected: Option<String>,
    /// Option ids sharing the maximum strength (empty when resolved).
    pub tied: Vec<String>,
    /// The case MUPCR used: C.1-C.3, NC.1-NC.3 or unclassified.
    pub case: Case,
    /// Every matching conflict case (empty when none).
    pub cases: Vec<Case>,
    pub warnings: Vec<DecisionWarning>,
    /// The option set MUPCR maximised over.
    pub candidates: Vec<String>,
    /// Option strengths.
    pub strengths: BTreeMap<String, f64>,
    /// The tie policy applied.
    pub tie_policy: TiePolicy,
}

/// One relation's contribution to each topic (API.md "Explanation").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RelationAttribution {
    #[serde(rename = "type")]
    #[schema(value_type = String, pattern = "^(attack|support)$", example = "attack")]
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
    /// Topic id → Shapley value; exactly 0.0 when the relation has no path to the topic.
    pub contributions: BTreeMap<String, f64>,
    /// Topic id → standard error of the sampled estimate (0 for exact topics); only when sampled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub std_error: Option<BTreeMap<String, f64>>,
}

/// Relation Attribution Explanations of a set of topics, with a summary and, on request,
/// counterfactuals (API.md "Explanation").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Explanation {
    pub method: Method,
    /// Permutations drawn per sampled topic (the largest count when several were sampled); 0 when
    /// exact.
    pub samples: u64,
    /// The seed of the sampler, when sampled: the same request gives the same estimates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub seed: Option<u64>,
    /// Every relation among active arguments, in framework order.
    pub relations: Vec<RelationAttribution>,
    /// Two or three sentences for the people involved.
    pub summary: String,
    /// At most 25 words, for the robot to say aloud.
    pub summary_short: String,
    /// Decisions: what spoke for the choice and what despite it, naming who raised each argument
    /// (the caregiver, the care recipient, the robot's observation), from the argument attributions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub for_and_despite: Option<String>,
    /// Decisions: each active argument's removal contribution and Shapley value over arguments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub arguments: Option<ArgumentAttributions>,
    /// Only when requested.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub counterfactuals: Option<Vec<Counterfactual>>,
}

/// Argument attributions of a decision: for each option (by id), each active non-option argument's
/// removal contribution σ(active) − σ(active without it) and its Shapley value over arguments
/// (exact up to 16 reaching arguments, sampled beyond with standard errors). Per option the
/// Shapley values sum to the option's strength minus `baseline`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ArgumentAttributions {
    pub method: Method,
    /// Permutations drawn (0 when exact).
    pub samples: u64,
    /// Option id → its strength with every attributed argument removed.
    pub baseline: BTreeMap<String, f64>,
    pub items: Vec<ArgumentAttribution>,
}

/// One active argument's contributions to each option.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ArgumentAttribution {
    pub argument: String,
    /// Who raised it: a user id or `task` (the robot's observation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub owner: Option<String>,
    /// Option id → σ(active) − σ(active without this argument).
    pub removal: BTreeMap<String, f64>,
    /// Option id → Shapley value over arguments.
    pub shapley: BTreeMap<String, f64>,
    /// Option id → standard error, when sampled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub std_error: Option<BTreeMap<String, f64>>,
}

impl From<&explain::ArgumentAttributions> for ArgumentAttributions {
    fn from(a: &explain::ArgumentAttributions) -> Self {
        let by_option = |v: &[f64]| -> BTreeMap<String, f64> {
            a.options.iter().cloned().zip(v.iter().copied()).collect()
        };
        Self {
            method: a.method,
            samples: a.samples,
            baseline: by_option(&a.baseline),
            items: a
                .items
                .iter()
                .map(|it| ArgumentAttribution {
                    argument: it.id.clone(),
                    owner: it.owner.clone(),
                    removal: by_option(&it.removal),
                    shapley: by_option(&it.shapley),
                    std_error: it.std_error.as_deref().map(by_option),
                })
                .collect(),
        }
    }
}

/// A single change that flips the decision (API.md "Explanation"); `kind` tells which.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
#[schema(discriminator(property_name = "kind", mapping(
    ("base_score" = "#/components/schemas/BaseScoreCounterfactual"),
    ("deactivate" = "#/components/schemas/DeactivateCounterfactual")
)))]
pub enum Counterfactual {
    BaseScore(BaseScoreCounterfactual),
    Deactivate(DeactivateCounterfactual),
}

/// `base_score`: the only value of [`BaseScoreCounterfactual::kind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum BaseScoreKind {
    BaseScore,
}

/// `deactivate`: the only value of [`DeactivateCounterfactual::kind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DeactivateKind {
    Deactivate,
}

/// Setting `argument`'s base score from `from` to `to` makes the decision `selected`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct BaseScoreCounterfactual {
    #[schema(inline)]
    pub kind: BaseScoreKind,
    pub argument: String,
    pub from: f64,
    pub to: f64,
    pub selected: String,
    /// The counterfactual in a sentence for people (who raised the argument, the option in words).
    #[schema(
        example = "If the robot's observation \"Risk of falling detected\" weighed 0.37 instead of 0.50, the robot would choose \"Repeat the test\"."
    )]
    pub sentence: String,
}

/// Removing `argument` (alone) makes the decision `selected`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DeactivateCounterfactual {
    #[schema(inline)]
    pub kind: DeactivateKind,
    pub argument: String,
    pub selected: String,
    /// The counterfactual in a sentence for people.
    #[schema(
        example = "Without the caregiver's \"Allow retaking tests\", the robot would choose \"Do not repeat the test\"."
    )]
    pub sentence: String,
}

impl From<&mup::Warning> for DecisionWarning {
    fn from(w: &mup::Warning) -> Self {
        Self {
            kind: w.kind.clone(),
            user: w.user.clone(),
            option: w.option.clone(),
            preference: w.preference,
            message: w.message.clone(),
        }
    }
}

impl From<&mup::Decision> for Decision {
    fn from(d: &mup::Decision) -> Self {
        Self {
            status: d.status,
            selected: d.selected.clone(),
            tied: d.tied.clone(),
            case: d.case,
            cases: d.cases.clone(),
            warnings: d.warnings.iter().map(DecisionWarning::from).collect(),
            candidates: d.candidates.clone(),
            strengths: d.strengths.clone(),
            tie_policy: d.tie_policy.clone(),
        }
    }
}

impl From<&explain::RelationAttribution> for RelationAttribution {
    fn from(r: &explain::RelationAttribution) -> Self {
        Self {
            kind: r.kind,
            from: r.from.clone(),
            to: r.to.clone(),
            contributions: r.contributions.clone(),
            std_error: r.std_error.clone(),
        }
    }
}

impl From<&explain::Counterfactual> for Counterfactual {
    fn from(c: &explain::Counterfactual) -> Self {
        match c {
            explain::Counterfactual::BaseScore {
                argument,
                from,
                to,
                selected,
                sentence,
            } => Counterfactual::BaseScore(BaseScoreCounterfactual {
                kind: BaseScoreKind::BaseScore,
                argument: argument.clone(),
                from: *from,
                to: *to,
                selected: selected.clone(),
                sentence: sentence.clone(),
            }),
            explain::Counterfactual::Deactivate {
                argument,
                selected,
                sentence,
            } => Counterfactual::Deactivate(DeactivateCounterfactual {
                kind: DeactivateKind::Deactivate,
                argument: argument.clone(),
                selected: selected.clone(),
                sentence: sentence.clone(),
            }),
        }
    }
}

impl From<&explain::Explanation> for Explanation {
    fn from(e: &explain::Explanation) -> Self {
        Self {
            method: e.method,
            samples: e.samples,
            seed: e.seed,
            relations: e.relations.iter().map(RelationAttribution::from).collect(),
            summary: e.summary.clone(),
            summary_short: e.summary_short.clone(),
            for_and_despite: e.for_and_despite.clone(),
            arguments: e.arguments.as_ref().map(ArgumentAttributions::from),
            counterfactuals: e
                .counterfactuals
                .as_ref()
                .map(|l| l.iter().map(Counterfactual::from).collect()),
        }
    }
}

/// OpenAPI schemas of the core's value enums: strings with the paper's names, which the core's
/// serde names are. The core stays free of schema concerns; these impls are the API's.
macro_rules! string_enum_schema {
    ($ty:ty, $name:literal, $description:literal, [$($value:literal),+ $(,)?]) => {
        string_enum_schema!($ty, $name, $description, [$($value),+], None);
    };
    ($ty:ty, $name:literal, $description:literal, [$($value:literal),+ $(,)?], $varnames:expr) => {
        impl utoipa::PartialSchema for $ty {
            fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
                let varnames: Option<&[&str]> = $varnames;
                utoipa::openapi::ObjectBuilder::new()
                    .schema_type(utoipa::openapi::schema::Type::String)
                    .description(Some($description))
                    .enum_values(Some([$($value),+]))
                    .extensions(varnames.map(|names| {
                        utoipa::openapi::extensions::ExtensionsBuilder::new()
                            .add("x-enum-varnames", names)
                            .build()
                    }))
                    .into()
            }
        }

        impl utoipa::ToSchema for $ty {
            fn name() -> std::borrow::Cow<'static, str> {
                std::borrow::Cow::Borrowed($name)
            }
        }
    };
}

string_enum_schema!(
    Sign,
    "Sign",
    "A user's categorical preference for one option: `+` (for it), `-` (against it), `0` \
     (indifferent). Generated clients name them plus, minus and zero (`x-enum-varnames`).",
    ["+", "-", "0"],
    Some(&["plus", "minus", "zero"])
);
string_enum_schema!(
    crate::qbaf::SemanticsKind,
    "SemanticsKind",
    "The semantics a request can name.",
    [
        "quadratic_energy",
        "df_quad",
        "euler_based",
        "mlp_based",
        "squared_df_quad",
        "euler_based_top"
    ]
);
string_enum_schema!(
    crate::mup::Activation,
    "Activation",
    "How an argument becomes active in a session (SPEC §3).",
    ["explicit", "any_supporter"]
);
string_enum_schema!(
    DecisionStatus,
    "DecisionStatus",
    "Whether MUPCR found a unique maximum.",
    ["resolved", "tie"]
);
string_enum_schema!(
    Case,
    "Case",
    "The preference situation MUPCR branches on.",
    ["C.1", "C.2", "C.3", "NC.1", "NC.2", "NC.3", "unclassified"]
);
string_enum_schema!(
    Method,
    "Method",
    "How the contributions were computed.",
    ["exact", "sampled"]
);

impl utoipa::PartialSchema for TiePolicy {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        utoipa::openapi::ObjectBuilder::new()
            .schema_type(utoipa::openapi::schema::Type::String)
            .pattern(Some("^(report|first|prefer:[A-Za-z0-9_.:-]{1,64})$"))
            .description(Some(
                "What to do when options tie: `report` (status tie, selected null), `first` (first tied \
                 option in framework order), `prefer:<option_id>` (that option when tied, else first).",
            ))
            .examples(["report"])
            .into()
    }
}

impl utoipa::ToSchema for TiePolicy {
    fn name() -> std::borrow::Cow<'static, str> {
        std::borrow::Cow::Borrowed("TiePolicy")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The schemas list exactly the values serde writes, so the document cannot drift from the wire.
    #[test]
    fn enum_schemas_list_the_serde_names() {
        use crate::mup::Activation;
        use crate::qbaf::SemanticsKind;
        fn values<T: utoipa::PartialSchema>() -> Vec<String> {
            let json = serde_json::to_value(T::schema()).unwrap();
            json["enum"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_string())
                .collect()
        }
        fn names<T: Serialize>(all: &[T]) -> Vec<String> {
            all.iter()
                .map(|v| {
                    serde_json::to_value(v)
                        .unwrap()
                        .as_str()
                        .unwrap()
                        .to_string()
                })
                .collect()
        }
        assert_eq!(
            values::<Sign>(),
            names(&[Sign::Plus, Sign::Minus, Sign::Zero])
        );
        assert_eq!(values::<SemanticsKind>(), names(&SemanticsKind::ALL));
        assert_eq!(
            values::<Activation>(),
            names(&[Activation::Explicit, Activation::AnySupporter])
        );
        assert_eq!(
            values::<DecisionStatus>(),
            names(&[DecisionStatus::Resolved, DecisionStatus::Tie])
        );
        assert_eq!(
            values::<Case>(),
            names(&[
                Case::C1,
                Case::C2,
                Case::C3,
                Case::NC1,
                Case::NC2,
                Case::NC3,
                Case::Unclassified
            ])
        );
        assert_eq!(values::<Method>(), names(&[Method::Exact, Method::Sampled]));
    }
}
