//! Why a request is refused, in the application's own words: a kind, the request field it concerns
//! and the arguments, relation or limit involved. No status code and no wire type: the edge maps
//! each [`RejectKind`] to a status and a problem `type` in one table (`api::problem`), so every
//! path (PATCH, what-if, interactions, the CLI) refuses the same input with the same problem.

use crate::mup::StructureError;
use crate::mup::framework::ExtendError;
use crate::qbaf::{QbafError, RelationKind};

/// What kind of refusal; each has one status and one problem `type` at the edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RejectKind {
    /// A value is invalid (`field` names it).
    InvalidValue,
    /// A query parameter is invalid.
    InvalidQuery,
    /// A change set that changes nothing.
    EmptyChange,
    UnknownArgument,
    DuplicateArgument,
    DuplicateRelation,
    AttackAndSupport,
    /// A MUP-QBAF structure rule is broken.
    InvalidStructure,
    /// An interaction change would leave a shared observation different between features.
    ObservationConflict,
    /// A feature session's own change names (or derives) an observation its interaction shares.
    SharedObservation,
    /// A change of the labels linking a session to its interaction.
    InteractionLabel,
    /// Erasing a feature session on its own.
    InteractionFeature,
    /// A limit of the server (`limit` names it).
    LimitExceeded,
    /// An analysis above the server's limit.
    TooManyPatterns,
    /// A framework revision whose own test cases do not all pass (`field` names the case).
    TestFailed,
    /// A body that is not JSON, or has data after the document.
    MalformedJson,
    /// A `.bag` body that is not the format (`line`/`column` say where).
    MalformedBag,
    /// An input the command line could not read.
    UnreadableInput,
    /// An output the command line could not write.
    UnwritableOutput,
    /// A plot the command line could not draw.
    PlotFailed,
}

/// A relation named by a refusal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RelationRef {
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
}

impl RelationRef {
    pub fn new(kind: RelationKind, from: &str, to: &str) -> Self {
        Self {
            kind,
            from: from.to_string(),
            to: to.to_string(),
        }
    }
}

/// A limit named by a refusal: its name (the `serve` flag in snake case) and the value in force.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LimitRef {
    pub name: String,
    pub value: u64,
}

/// A refused request: what is wrong, where, and with what.
#[derive(Clone, Debug, PartialEq)]
pub struct Rejection {
    pub kind: RejectKind,
    /// What went wrong, in a sentence a user can act on.
    pub detail: String,
    /// The offending request field, as a path like `add_relations[3].to`.
    pub field: Option<String>,
    pub argument: Option<String>,
    /// Several offending argument ids (e.g. a cycle's members).
    pub arguments: Option<Vec<String>>,
    pub relation: Option<RelationRef>,
    pub limit: Option<Box<LimitRef>>,
    /// Where in a text body (line and column from 1).
    pub line: Option<u32>,
    pub column: Option<u32>,
}

impl Rejection {
    pub fn new(kind: RejectKind, detail: impl Into<String>) -> Self {
        Self {
            kind,
            detail: detail.into(),
            field: None,
            argument: None,
            arguments: None,
            relation: None,
            limit: None,
            line: None,
            column: None,
        }
    }

    /// A well-formed request whose value at `field` is invalid.
    pub fn invalid(field: impl Into<String>, detail: impl Into<String>) -> Self {
        Self::new(RejectKind::InvalidValue, detail).with_field(field)
    }

    /// `field` holds `count` items where the limit `name` allows `max`.
    pub fn exceeded(field: &str, name: &str, count: usize, max: usize, what: &str) -> Self {
        Self::new(
            RejectKind::LimitExceeded,
            format!("{what}: {count}, more than the server's limit {name} = {max}"),
        )
        .with_field(field)
        .with_limit(name, max as u64)
    }

    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    pub fn with_argument(mut self, id: impl Into<String>) -> Self {
        self.argument = Some(id.into());
        self
    }

    pub fn with_relation(mut self, relation: RelationRef) -> Self {
        self.relation = Some(relation);
        self
    }

    /// Names the limit this request exceeds.
    pub fn with_limit(mut self, name: &str, value: u64) -> Self {
        // Boxed: refusals travel by value and this member is rare.
        self.limit = Some(Box::new(LimitRef {
            name: name.to_string(),
            value,
        }));
        self
    }

    /// Names the position in a text body (`line` and `column` from 1).
    pub fn at(mut self, line: u32, column: u32) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    /// A QBAF validation error, with `arguments_field`/`relations_field` naming the request lists.
    pub fn from_qbaf(e: &QbafError, arguments_field: &str, relations_field: &str) -> Self {
        let detail = e.to_string();
        match e {
            QbafError::InvalidId { id, .. } => {
                Self::invalid(arguments_field, detail).with_argument(id.clone())
            }
            QbafError::InvalidBaseScore { .. } => Self::invalid(arguments_field, detail),
            QbafError::DuplicateArgument { id, index } => {
                Self::new(RejectKind::DuplicateArgument, detail)
                    .with_field(format!("{arguments_field}[{index}].id"))
                    .with_argument(id.clone())
            }
            QbafError::UnknownArgument {
                index,
                kind,
                from,
                to,
                unknown,
            } => {
                let end = if unknown == from { "from" } else { "to" };
                Self::new(RejectKind::UnknownArgument, detail)
                    .with_field(format!("{relations_field}[{index}].{end}"))
                    .with_argument(unknown.clone())
                    .with_relation(RelationRef::new(*kind, from, to))
            }
            QbafError::DuplicateRelation {
                index,
                kind,
                from,
                to,
            } => Self::new(RejectKind::DuplicateRelation, detail)
                .with_field(format!("{relations_field}[{index}]"))
                .with_relation(RelationRef::new(*kind, from, to)),
            QbafError::AttackAndSupport { index, from, to } => {
                Self::new(RejectKind::AttackAndSupport, detail)
                    .with_field(format!("{relations_field}[{index}]"))
                    .with_relation(RelationRef::new(RelationKind::Attack, from, to))
            }
        }
    }

    /// A violated MUP-QBAF structure rule.
    pub fn from_structure(e: &StructureError, options_field: &str) -> Self {
        let p = Self::new(RejectKind::InvalidStructure, e.to_string());
        match e {
            StructureError::OptionHasOutgoing { option, kind, to } => p
                .with_field("relations")
                .with_argument(option.clone())
                .with_relation(RelationRef::new(*kind, option, to)),
            StructureError::NoPathToOption { argument } => {
                p.with_field("relations").with_argument(argument.clone())
            }
            StructureError::Cycle { members } => Rejection {
                arguments: Some(members.clone()),
                ..p.with_field("relations")
            },
            StructureError::UnknownOption { option }
            | StructureError::DuplicateOption { option } => {
                p.with_field(options_field).with_argument(option.clone())
            }
            StructureError::NoOptions => p.with_field(options_field),
        }
    }

    /// An error extending a session's framework (`add_arguments` / `add_relations`).
    pub fn from_extend(e: &ExtendError) -> Self {
        match e {
            ExtendError::Argument(i, q) => {
                let mut p = Self::from_qbaf(q, "add_arguments", "add_relations");
                p.field = Some(format!("add_arguments[{i}]"));
                p
            }
            ExtendError::Relation(_, q) => Self::from_qbaf(q, "add_arguments", "add_relations"),
            ExtendError::Structure(s) => Self::from_structure(s, "options"),
        }
    }
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.field {
            Some(field) => write!(f, "{field}: {}", self.detail),
            None => f.write_str(&self.detail),
        }
    }
}

impl std::error::Error for Rejection {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_limit_names_itself_and_the_field() {
        let r = Rejection::exceeded(
            "add_arguments",
            "max_session_added_arguments",
            3,
            2,
            "added",
        );
        assert_eq!(r.kind, RejectKind::LimitExceeded);
        assert_eq!(r.field.as_deref(), Some("add_arguments"));
        assert_eq!(
            r.limit.as_deref(),
            Some(&LimitRef {
                name: "max_session_added_arguments".into(),
                value: 2
            })
        );
        assert_eq!(
            r.detail,
            "added: 3, more than the server's limit max_session_added_arguments = 2"
        );
    }

    #[test]
    fn an_unknown_relation_end_is_named() {
        let e = QbafError::UnknownArgument {
            index: 2,
            kind: RelationKind::Support,
            from: "a".into(),
            to: "zz".into(),
            unknown: "zz".into(),
        };
        let r = Rejection::from_qbaf(&e, "arguments", "relations");
        assert_eq!(r.kind, RejectKind::UnknownArgument);
        assert_eq!(r.field.as_deref(), Some("relations[2].to"));
        assert_eq!(r.argument.as_deref(), Some("zz"));
        assert_eq!(
            r.relation,
            Some(RelationRef::new(RelationKind::Support, "a", "zz"))
        );
    }
}
