//! Wire shapes shared by several endpoints (API.md "Shared shapes").

use serde::{Deserialize, Serialize};

use crate::app::session::{ArgumentDef, RelationDef};
use crate::mup::{Activation, ArgumentInfo, Profile};
use crate::qbaf::{ArgumentId, BaseScore, RelationKind};

use crate::app::rejection::Rejection;

/// An argument: `{"id": "T1", "base_score": 0.5, "label": "...", "owner": "task"}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ArgumentDto {
    /// 1-64 characters of `[A-Za-z0-9_.:-]`.
    #[schema(pattern = "^[A-Za-z0-9_.:-]{1,64}$", example = "T1")]
    pub id: String,
    /// τ: finite, 0 ≤ x ≤ 1 (default 0.5).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present_number"
    )]
    #[schema(minimum = 0.0, maximum = 1.0, example = 0.5)]
    pub base_score: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_length = 256)]
    pub label: Option<String>,
    /// A user id, `task` or `option`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_length = 256)]
    pub owner: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_length = 4096)]
    pub description: Option<String>,
    /// `explicit` (default) or `any_supporter` (active when any supporter is).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activation: Option<Activation>,
}

/// An argument's fields as read from a body, borrowed: what [`ArgumentFields::check`] validates,
/// for the DTO ([`ArgumentDto::parse`]) and for the evaluate body read in one pass
/// (`api::evaluate_body::parse_fast`) alike.
#[derive(Clone, Copy, Debug, Default)]
pub struct ArgumentFields<'a> {
    pub id: &'a str,
    pub base_score: Option<f64>,
    pub label: Option<&'a str>,
    pub owner: Option<&'a str>,
    pub description: Option<&'a str>,
    pub activation: Option<Activation>,
}

impl ArgumentFields<'_> {
    /// Validates the lengths, the id and the base score; `field` gives this argument's path,
    /// e.g. `arguments[2]` (made only for an error: a body may hold millions of arguments).
    pub fn check(&self, field: &dyn Fn() -> String) -> Result<(ArgumentId, BaseScore), Rejection> {
        use super::limits::{MAX_DESCRIPTION_CHARS, MAX_NAME_CHARS, check_length};
        let text = |name: &str, value: Option<&str>, max| match value {
            Some(v) if v.len() > max => check_length(&format!("{}.{name}", field()), Some(v), max)
                .map_err(|p| p.with_argument(self.id)),
            _ => Ok(()),
        };
        text("label", self.label, MAX_NAME_CHARS)?;
        text("owner", self.owner, MAX_NAME_CHARS)?;
        text("description", self.description, MAX_DESCRIPTION_CHARS)?;
        let id = ArgumentId::parse(self.id).map_err(|e| {
            Rejection::invalid(format!("{}.id", field()), e.to_string()).with_argument(self.id)
        })?;
        let score = BaseScore::new(self.base_score.unwrap_or(0.5)).map_err(|e| {
            Rejection::invalid(
                format!("{}.base_score", field()),
                format!("argument {}: {e}", self.id),
            )
            .with_argument(self.id)
        })?;
        Ok((id, score))
    }

    /// What the decision layer keeps of the argument, or `None` when it is all default.
    pub fn info(&self) -> Option<ArgumentInfo> {
        let activation = self.activation.unwrap_or_default();
        (self.label.is_some() || self.owner.is_some() || activation != Activation::default()).then(
            || ArgumentInfo {
                label: self.label.map(str::to_string),
                owner: self.owner.map(str::to_string),
                activation,
            },
        )
    }
}

impl ArgumentDto {
    /// The fields, borrowed, for [`ArgumentFields::check`].
    pub fn fields(&self) -> ArgumentFields<'_> {
        ArgumentFields {
            id: &self.id,
            base_score: self.base_score,
            label: self.label.as_deref(),
            owner: self.owner.as_deref(),
            description: self.description.as_deref(),
            activation: self.activation,
        }
    }

    /// Validates the id and base score; `field` is this argument's path, e.g. `arguments[2]`.
    pub fn parse(&self, field: &str) -> Result<(ArgumentId, BaseScore, ArgumentInfo), Rejection> {
        let fields = self.fields();
        let (id, score) = fields.check(&|| field.to_string())?;
        Ok((id, score, fields.info().unwrap_or_default()))
    }
}

impl ArgumentDto {
    /// A framework argument's `owner` must be one of the framework's users, `task` or `option`
    /// (API.md), since consistency warnings match owners to users.
    pub fn check_owner(&self, field: &str, users: &[String]) -> Result<(), Rejection> {
        match self.owner.as_deref() {
            None | Some("task") | Some("option") => Ok(()),
            Some(o) if users.iter().any(|u| u == o) => Ok(()),
            Some(o) => Err(Rejection::invalid(
                format!("{field}.owner"),
                format!(
                    "argument {}: owner {o:?} is not a user of this framework ({}), \"task\" or \"option\"",
                    self.id,
                    if users.is_empty() { "none declared".to_string() } else { users.join(", ") }
                ),
            )
            .with_argument(&self.id)),
        }
    }
}

/// A relation: `{"type": "attack", "from": "T1", "to": "r"}`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RelationDto {
    #[serde(rename = "type")]
    #[schema(value_type = String, pattern = "^(attack|support)$", example = "attack")]
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
}

impl RelationDto {
    pub fn new(kind: RelationKind, from: &str, to: &str) -> Self {
        Self {
            kind,
            from: from.to_string(),
            to: to.to_string(),
        }
    }
}

/// An optional number that, when present, must be a number: `null` is refused rather than read as
/// "absent", so a client bug does not silently become the default.
fn present_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    f64::deserialize(d).map(Some)
}

/// An optional field that, when present, must hold a value: `null` is refused (422 naming the
/// field) rather than read as "absent", as the document says (the fields are not nullable).
pub fn present<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

pub use super::wire::Preferences;

/// Builds p̂ over `users` (declared users first, then any named in `prefs`), validating user ids and
/// that every named option is one. `field` is the request field holding the preferences.
pub fn parse_preferences(
    prefs: &Preferences,
    users: &[String],
    option_ids: &[&str],
    field: &str,
    allow_new_users: bool,
) -> Result<Profile, Rejection> {
    let mut profile = Profile::new(users.to_vec(), option_ids.len());
    for (user, row) in prefs {
        if let Err(reason) = crate::qbaf::graph::validate_id(user) {
            return Err(Rejection::invalid(
                format!("{field}.{user}"),
                format!("user id {user:?} {reason}"),
            ));
        }
        if !allow_new_users && !users.iter().any(|u| u == user) {
            return Err(Rejection::invalid(
                format!("{field}.{user}"),
                format!(
                    "unknown user {user:?}; the framework's users are: {}",
                    users.join(", ")
                ),
            ));
        }
        let u = profile.user_index_or_insert(user);
        for (option, sign) in row {
            let Some(k) = option_ids.iter().position(|o| o == option) else {
                return Err(Rejection::invalid(
                    format!("{field}.{user}.{option}"),
                    format!(
                        "{option:?} is not an option; preferences may only name options ({})",
                        option_ids.join(", ")
                    ),
                )
                .with_argument(option));
            };
            profile.set(u, k, *sign);
        }
    }
    Ok(profile)
}

impl From<&ArgumentDto> for ArgumentDef {
    fn from(a: &ArgumentDto) -> Self {
        Self {
            id: a.id.clone(),
            base_score: a.base_score,
            label: a.label.clone(),
            owner: a.owner.clone(),
            description: a.description.clone(),
            activation: a.activation,
        }
    }
}

impl From<&ArgumentDef> for ArgumentDto {
    fn from(a: &ArgumentDef) -> Self {
        Self {
            id: a.id.clone(),
            base_score: a.base_score,
            label: a.label.clone(),
            owner: a.owner.clone(),
            description: a.description.clone(),
            activation: a.activation,
        }
    }
}

impl From<&RelationDto> for RelationDef {
    fn from(r: &RelationDto) -> Self {
        Self {
            kind: r.kind,
            from: r.from.clone(),
            to: r.to.clone(),
        }
    }
}

impl From<&RelationDef> for RelationDto {
    fn from(r: &RelationDef) -> Self {
        Self::new(r.kind, &r.from, &r.to)
    }
}
