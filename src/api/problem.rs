//! RFC 9457 problem details, produced by validation and rendered by the HTTP layer and the CLI.

use serde::{Deserialize, Serialize};

use crate::app::rejection::{RejectKind, Rejection};

use super::dto::RelationDto;

/// Base of the `type` URIs; they identify the problem kind (they are not fetched).
pub const TYPE_BASE: &str = "https://mupqbaf.org/problems/";

/// An RFC 9457 problem document (`application/problem+json`). `type` is
/// `https://mupqbaf.org/problems/<kind>` (an identifier, not fetched), with these kinds:
/// `malformed-json` (400, the body is not JSON), `unreadable-body` (400), `invalid-if-match` (400,
/// an unquoted entity tag), `unauthorized` (401, no or an unknown API key), `forbidden` (403, the key's role may not do
/// this), `not-found` (404, no resource with this id), `unknown-route` (404),
/// `method-not-allowed` (405), `framework-exists` (409), `contended` (409, the session kept
/// changing; retry), `invalid-idempotency-key` (400), `idempotency-key-in-flight` (409, a request
/// with this key is still running), `idempotency-key-reused` (422, the key was used for another
/// request), `stale-version` (412, `If-Match` names another version; `ETag` has the
/// current one), `too-large` (413), `uri-too-long` (414), `headers-too-large` (431),
/// `limit-exceeded` (413 or 422, a growth limit of the server; `limit` names it),
/// `unsupported-media-type` (415), `malformed-bag` (400, a `.bag` body that is not the format;
/// `line`/`column` say where), `invalid-value` (422, a value
/// is invalid; `field` names it), `invalid-query` (422), `empty-change` (422, a change set that changes nothing), `unknown-argument` (422), `duplicate-argument`
/// (422), `duplicate-relation` (422), `attack-and-support` (422), `observation-conflict` (422,
/// an interaction change that would leave a shared observation different between features;
/// `argument` names it), `shared-observation` (409, a session's own change naming an observation
/// other features of its interaction share; `field` and `argument` name it),
/// `interaction-label` (409, a change of the labels linking a session to its interaction),
/// `interaction-feature` (409, erasing an interaction's session on its own),
/// `invalid-structure` (422, a
/// MUP-QBAF structure rule; `argument`/`arguments`/`relation` name what breaks it),
/// `too-many-patterns` (422, an analysis above the server's limit), `internal` (500, details in the
/// server log under `instance`), `storage-full` (507, the disk is full; nothing was written), `timeout` (503), `too-many-connections` (503, at `--max-connections`), `not-ready` (503), `http-error` (any other status).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Problem {
    /// URI identifying the problem kind.
    #[serde(rename = "type")]
    pub type_: String,
    /// Short summary of the problem kind.
    pub title: String,
    /// HTTP status code.
    pub status: u16,
    /// What went wrong with this request, in a sentence a user can act on.
    pub detail: String,
    /// The offending request field, as a path like `relations[3].to`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// The offending argument id.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub argument: Option<String>,
    /// Several offending argument ids (e.g. a cycle's members).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arguments: Option<Vec<String>>,
    /// The offending relation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relation: Option<RelationDto>,
    /// The server limit the request exceeds, with its configured value (413, 414, 422, 431 and 503
    /// refusals of a limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<Box<ProblemLimit>>,
    /// Where in a text body the problem is (a `.bag` body): the line, counted from 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 3)]
    pub line: Option<u32>,
    /// The column on `line`, in characters counted from 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 5)]
    pub column: Option<u32>,
    /// This occurrence: the request id (the `X-Request-Id` response header), to find it in the
    /// server's log.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b")]
    pub instance: Option<String>,
}

/// A server limit: its name (the `serve` flag without dashes, in snake case, or a fixed limit's
/// name) and the value in force.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ProblemLimit {
    #[schema(example = "max_framework_arguments")]
    pub name: String,
    #[schema(example = 10000)]
    pub value: u64,
}

impl Problem {
    pub fn new(status: u16, slug: &str, title: &str, detail: impl Into<String>) -> Self {
        Self {
            type_: format!("{TYPE_BASE}{slug}"),
            title: title.to_string(),
            status,
            detail: detail.into(),
            field: None,
            argument: None,
            arguments: None,
            relation: None,
            limit: None,
            line: None,
            column: None,
            instance: None,
        }
    }

    /// Names the limit this request exceeds.
    pub fn with_limit(mut self, name: &str, value: u64) -> Self {
        // Boxed: errors travel by value and this member is rare.
        self.limit = Some(Box::new(ProblemLimit {
            name: name.to_string(),
            value,
        }));
        self
    }

    /// 422: a well-formed request whose values are invalid.
    pub fn invalid(field: impl Into<String>, detail: impl Into<String>) -> Self {
        Self::new(422, "invalid-value", "Invalid value", detail).with_field(field)
    }

    /// 404: an unknown resource.
    pub fn not_found(what: &str, id: &str) -> Self {
        Self::new(
            404,
            "not-found",
            "Not found",
            format!("no {what} with id {id:?}"),
        )
    }

    /// Names the position in a text body (`line` and `column` from 1).
    pub fn at(mut self, line: u32, column: u32) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    pub fn with_argument(mut self, id: impl Into<String>) -> Self {
        self.argument = Some(id.into());
        self
    }

    pub fn with_relation(mut self, relation: RelationDto) -> Self {
        self.relation = Some(relation);
        self
    }
}

/// The one table from a refusal's kind to its status, problem `type` slug and title.
pub fn kind_table(kind: RejectKind) -> (u16, &'static str, &'static str) {
    use RejectKind::*;
    match kind {
        InvalidValue => (422, "invalid-value", "Invalid value"),
        InvalidQuery => (422, "invalid-query", "Invalid query parameter"),
        EmptyChange => (422, "empty-change", "Empty change set"),
        UnknownArgument => (422, "unknown-argument", "Unknown argument"),
        DuplicateArgument => (422, "duplicate-argument", "Duplicate argument"),
        DuplicateRelation => (422, "duplicate-relation", "Duplicate relation"),
        AttackAndSupport => (
            422,
            "attack-and-support",
            "Relation is both attack and support",
        ),
        InvalidStructure => (422, "invalid-structure", "Invalid MUP-QBAF structure"),
        ObservationConflict => (422, "observation-conflict", "Observation conflict"),
        SharedObservation => (409, "shared-observation", "Shared observation"),
        InteractionLabel => (409, "interaction-label", "Label set by the interaction"),
        InteractionFeature => (409, "interaction-feature", "Feature of an interaction"),
        LimitExceeded => (422, "limit-exceeded", "Limit exceeded"),
        TooManyPatterns => (422, "too-many-patterns", "Too many patterns"),
        TestFailed => (422, "test-failed", "A test case of the framework fails"),
        MalformedJson => (400, "malformed-json", "Malformed JSON"),
        MalformedBag => (400, "malformed-bag", "Malformed bag"),
        UnreadableInput => (400, "unreadable-input", "Cannot read input"),
        UnwritableOutput => (500, "unwritable-output", "Cannot write the plot"),
        PlotFailed => (500, "plot-failed", "Cannot draw the plot"),
    }
}

impl From<&Rejection> for Problem {
    fn from(r: &Rejection) -> Self {
        let (status, slug, title) = kind_table(r.kind);
        Problem {
            field: r.field.clone(),
            argument: r.argument.clone(),
            arguments: r.arguments.clone(),
            relation: r
                .relation
                .as_ref()
                .map(|x| RelationDto::new(x.kind, &x.from, &x.to)),
            limit: r.limit.as_ref().map(|l| {
                Box::new(ProblemLimit {
                    name: l.name.clone(),
                    value: l.value,
                })
            }),
            line: r.line,
            column: r.column,
            ..Problem::new(status, slug, title, r.detail.clone())
        }
    }
}

impl From<Rejection> for Problem {
    fn from(r: Rejection) -> Self {
        Problem::from(&r)
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({}): {}", self.title, self.status, self.detail)
    }
}

impl std::error::Error for Problem {}
