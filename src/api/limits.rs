//! Growth limits (docs/OPERATIONS.md "Limits"): how large one framework, one evaluation and one session may
//! become, and how long names, labels and descriptions may be. Exceeding one is a 422
//! `limit-exceeded` problem whose `field` names the request list and whose `limit` names the limit
//! and its value; nothing is changed.
//!
//! The counts are server flags ([`Limits`]); the lengths are fixed ([`MAX_NAME_CHARS`],
//! [`MAX_DESCRIPTION_CHARS`]) and stated as `maxLength` in the OpenAPI document.

use crate::app::sessions::SessionLimits;

use super::evaluate::EvaluateRequest;
use super::framework::FrameworkSpec;
use crate::app::rejection::{RejectKind, Rejection};

/// Longest framework name, argument or user label, or argument owner, in characters.
pub const MAX_NAME_CHARS: usize = 256;
/// Longest framework or argument description, in characters.
pub const MAX_DESCRIPTION_CHARS: usize = 4096;

/// The configurable counts (the `serve` flags of the same names).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Arguments (options included) of one framework (`POST /v1/frameworks`).
    pub max_framework_arguments: usize,
    /// Relations of one framework.
    pub max_framework_relations: usize,
    /// Arguments of one `POST /v1/evaluate`.
    pub max_evaluate_arguments: usize,
    /// Relations of one `POST /v1/evaluate`.
    pub max_evaluate_relations: usize,
    /// Arguments a session may add (`add_arguments`), in total over all its change sets.
    pub max_session_added_arguments: usize,
    /// Relations a session may add (`add_relations`), in total over all its change sets.
    pub max_session_added_relations: usize,
    /// Explanation topics of one request (`topics`).
    pub max_topics: usize,
    /// Sessions the server keeps (`POST /v1/sessions` beyond it is refused); `None` = no limit.
    pub max_sessions: Option<u64>,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_framework_arguments: 10_000,
            max_framework_relations: 50_000,
            max_evaluate_arguments: 10_000,
            max_evaluate_relations: 50_000,
            max_session_added_arguments: 1_000,
            max_session_added_relations: 5_000,
            max_topics: 64,
            max_sessions: None,
        }
    }
}

/// 422: `field` holds `count` items where `name` allows `max`.
pub fn exceeded(field: &str, name: &str, count: usize, max: usize, what: &str) -> Rejection {
    Rejection::new(
        RejectKind::LimitExceeded,
        format!("{what}: {count}, more than the server's limit {name} = {max}"),
    )
    .with_field(field)
    .with_limit(name, max as u64)
}

fn at_most(field: &str, name: &str, count: usize, max: usize, what: &str) -> Result<(), Rejection> {
    if count > max {
        Err(exceeded(field, name, count, max, what))
    } else {
        Ok(())
    }
}

/// A text field no longer than `max` characters.
pub fn check_length(field: &str, value: Option<&str>, max: usize) -> Result<(), Rejection> {
    let Some(v) = value else { return Ok(()) };
    // Bytes bound characters from above: count characters only when the bytes could exceed.
    if v.len() <= max {
        return Ok(());
    }
    let chars = v.chars().count();
    if chars <= max {
        return Ok(());
    }
    let name = if max == MAX_DESCRIPTION_CHARS {
        "max_description_chars"
    } else {
        "max_name_chars"
    };
    Err(Rejection::new(
        RejectKind::LimitExceeded,
        format!("{field} has {chars} characters; at most {max} are accepted"),
    )
    .with_field(field)
    .with_limit(name, max as u64))
}

impl Limits {
    /// A framework's size (before anything else is validated, so a huge one costs little).
    pub fn check_framework(&self, spec: &FrameworkSpec) -> Result<(), Rejection> {
        let arguments = spec.options.len() + spec.arguments.len();
        at_most(
            "arguments",
            "max_framework_arguments",
            arguments,
            self.max_framework_arguments,
            "options and arguments",
        )?;
        at_most(
            "relations",
            "max_framework_relations",
            spec.relations.len(),
            self.max_framework_relations,
            "relations",
        )
    }

    /// An evaluation's size and topics.
    pub fn check_evaluate(&self, req: &EvaluateRequest) -> Result<(), Rejection> {
        at_most(
            "arguments",
            "max_evaluate_arguments",
            req.arguments.len(),
            self.max_evaluate_arguments,
            "arguments",
        )?;
        at_most(
            "relations",
            "max_evaluate_relations",
            req.relations.len(),
            self.max_evaluate_relations,
            "relations",
        )?;
        at_most(
            "topics",
            "max_topics",
            req.topics.as_ref().map_or(0, Vec::len),
            self.max_topics,
            "topics",
        )
    }

    /// The numbers of the session rule chain (`app::sessions::rules`).
    pub fn session_limits(&self) -> SessionLimits {
        SessionLimits {
            max_added_arguments: self.max_session_added_arguments,
            max_added_relations: self.max_session_added_relations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_count_characters_not_bytes() {
        let ok = "é".repeat(MAX_NAME_CHARS);
        assert!(check_length("name", Some(&ok), MAX_NAME_CHARS).is_ok());
        let long = "é".repeat(MAX_NAME_CHARS + 1);
        let p = check_length("name", Some(&long), MAX_NAME_CHARS).unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("name"))
        );
        assert_eq!(p.limit.unwrap().name, "max_name_chars");
    }
}
