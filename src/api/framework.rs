//! Framework templates (`POST /v1/frameworks`) and the built-ins `frailty-repeat` and
//! `robot-speed`.

use serde::{Deserialize, Serialize};

use crate::app::session::{FrameworkDef, Template, UserDef};
use crate::mup::{MupFramework, TiePolicy};
use crate::qbaf::{Qbaf, QbafError, SemanticsKind};

use super::dto::{ArgumentDto, RelationDto, present};
use super::suite::CaseFile;
use crate::app::rejection::{RejectKind, Rejection};

/// A user of a framework.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct UserDto {
    #[schema(pattern = "^[A-Za-z0-9_.:-]{1,64}$", example = "caregiver")]
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_length = 256)]
    pub label: Option<String>,
}

/// A MUP-QBAF template: the options, users, every argument that may occur and the relations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"id": "corridor-speed", "name": "Move fast or slow", "tie_policy": "prefer:slow", "options": [{"id": "fast", "label": "Move fast"}, {"id": "slow", "label": "Move slowly"}], "users": [{"id": "nurse", "label": "Nurse"}, {"id": "patient", "label": "Patient"}], "arguments": [{"id": "N1", "label": "The ward round is running late", "owner": "nurse", "base_score": 0.6}, {"id": "P1", "label": "Fast motion frightens me", "owner": "patient", "base_score": 0.7}, {"id": "O1", "label": "An obstacle is in the corridor", "owner": "task", "base_score": 0.8}], "relations": [{"type": "support", "from": "N1", "to": "fast"}, {"type": "attack", "from": "P1", "to": "fast"}, {"type": "support", "from": "P1", "to": "slow"}, {"type": "attack", "from": "O1", "to": "fast"}], "tests": [{"name": "late round, clear corridor", "active": ["N1"], "preferences": {"nurse": {"fast": "+", "slow": "-"}}, "expect": {"selected": "fast"}}, {"name": "a frightened patient and an obstacle: slow", "active": ["P1", "O1"], "preferences": {"patient": {"fast": "-", "slow": "+"}}, "expect": {"selected": "slow", "most_influential": {"argument": "P1"}}}], "note": "First version, agreed with the ward team"}))]
pub struct FrameworkSpec {
    #[schema(pattern = "^[A-Za-z0-9_.:-]{1,64}$", example = "frailty-repeat")]
    pub id: String,
    #[schema(max_length = 256)]
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_length = 4096)]
    pub description: Option<String>,
    /// Default semantics of its sessions (quadratic_energy when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantics: Option<SemanticsKind>,
    /// Default tie policy of its sessions (`report` when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tie_policy: Option<TiePolicy>,
    /// Option arguments, in option order (base score 0.5 unless set). Options and `arguments`
    /// together: at most `--max-framework-arguments` (default 10000).
    pub options: Vec<ArgumentDto>,
    #[serde(default)]
    pub users: Vec<UserDto>,
    /// Every non-option argument that may occur in a session.
    #[serde(default)]
    pub arguments: Vec<ArgumentDto>,
    /// At most `--max-framework-relations` (default 50000).
    #[serde(default)]
    pub relations: Vec<RelationDto>,
    /// Test cases the framework carries: the `cases` of a `mupqbaf-suite/1` file (docs/GUIDE.md
    /// "Test suites"). Every revision that carries them is refused (422 naming the failing case)
    /// unless all of them pass; `POST /v1/frameworks/{id}/tests` runs them.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub tests: Option<Vec<CaseFile>>,
    /// A one-line note on why this revision was made (shown in the revision list; not part of
    /// the framework: a body that differs only in its note makes no new revision).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(max_length = 256)]
    pub note: Option<String>,
}

/// The built-in templates present on every fresh database: the paper's frailty case study and
/// the illustrative robot-speed feature, which shares its task arguments by id (interactions).
pub fn builtin_frameworks() -> Vec<FrameworkSpec> {
    const FRAILTY: &str = include_str!("../../templates/frailty-repeat.json");
    const SPEED: &str = include_str!("../../templates/robot-speed.json");
    // The templates are part of the binary and covered by tests, so a parse failure is a build
    // defect.
    let frailty: FrameworkSpec =
        serde_json::from_str(FRAILTY).expect("templates/frailty-repeat.json is valid");
    let speed: FrameworkSpec =
        serde_json::from_str(SPEED).expect("templates/robot-speed.json is valid");
    vec![frailty, speed]
}

impl From<&FrameworkSpec> for FrameworkDef {
    fn from(s: &FrameworkSpec) -> Self {
        Self {
            id: s.id.clone(),
            name: s.name.clone(),
            description: s.description.clone(),
            semantics: s.semantics,
            tie_policy: s.tie_policy.clone(),
            options: s.options.iter().map(Into::into).collect(),
            users: s
                .users
                .iter()
                .map(|u| UserDef {
                    id: u.id.clone(),
                    label: u.label.clone(),
                })
                .collect(),
            arguments: s.arguments.iter().map(Into::into).collect(),
            relations: s.relations.iter().map(Into::into).collect(),
        }
    }
}

impl From<&FrameworkDef> for FrameworkSpec {
    fn from(d: &FrameworkDef) -> Self {
        Self {
            id: d.id.clone(),
            name: d.name.clone(),
            description: d.description.clone(),
            semantics: d.semantics,
            tie_policy: d.tie_policy.clone(),
            options: d.options.iter().map(Into::into).collect(),
            users: d
                .users
                .iter()
                .map(|u| UserDto {
                    id: u.id.clone(),
                    label: u.label.clone(),
                })
                .collect(),
            arguments: d.arguments.iter().map(Into::into).collect(),
            relations: d.relations.iter().map(Into::into).collect(),
            tests: None,
            note: None,
        }
    }
}

impl FrameworkSpec {
    /// The test cases as the store keeps them (JSON text), if any.
    pub fn tests_text(&self) -> Option<String> {
        self.tests
            .as_ref()
            .map(|t| serde_json::to_string(t).unwrap_or_default())
    }

    /// Validates the spec (every error names its field) and compiles it into a template.
    pub fn template(&self) -> Result<Template, Rejection> {
        self.compile()?;
        Template::compile(self.into()).map_err(|e| {
            // `compile` checked everything the domain's compile checks.
            Rejection::invalid(
                "id",
                format!("framework {:?} does not compile: {e}", self.id),
            )
        })
    }

    /// Validates everything (ids, scores, relations, structure rules, tie policy) into a framework.
    /// Arguments are indexed options first, then `arguments`, each in list order.
    pub fn compile(&self) -> Result<MupFramework, Rejection> {
        if let Err(reason) = crate::qbaf::graph::validate_id(&self.id) {
            return Err(Rejection::invalid(
                "id",
                format!("framework id {:?} {reason}", self.id),
            ));
        }
        use super::limits::{MAX_DESCRIPTION_CHARS, MAX_NAME_CHARS, check_length};
        check_length("name", Some(&self.name), MAX_NAME_CHARS)?;
        check_length(
            "description",
            self.description.as_deref(),
            MAX_DESCRIPTION_CHARS,
        )?;
        check_length("note", self.note.as_deref(), MAX_NAME_CHARS)?;
        if self
            .note
            .as_deref()
            .is_some_and(|n| n.contains(['\n', '\r']))
        {
            return Err(Rejection::invalid("note", "a note is one line"));
        }
        for (i, u) in self.users.iter().enumerate() {
            check_length(
                &format!("users[{i}].label"),
                u.label.as_deref(),
                MAX_NAME_CHARS,
            )?;
        }
        if self.options.is_empty() {
            return Err(Rejection::invalid(
                "options",
                "a framework needs at least one option",
            ));
        }
        let mut users = Vec::new();
        for (i, u) in self.users.iter().enumerate() {
            if let Err(reason) = crate::qbaf::graph::validate_id(&u.id) {
                return Err(Rejection::invalid(
                    format!("users[{i}].id"),
                    format!("user id {:?} {reason}", u.id),
                ));
            }
            if users.contains(&u.id) {
                return Err(Rejection::invalid(
                    format!("users[{i}].id"),
                    format!("user {:?} is declared twice", u.id),
                ));
            }
            users.push(u.id.clone());
        }
        let mut qbaf = Qbaf::default();
        let mut info = Vec::new();
        let listed = self
            .options
            .iter()
            .enumerate()
            .map(|(i, a)| (format!("options[{i}]"), a))
            .chain(
                self.arguments
                    .iter()
                    .enumerate()
                    .map(|(i, a)| (format!("arguments[{i}]"), a)),
            );
        for (field, a) in listed {
            let (id, score, meta) = a.parse(&field)?;
            a.check_owner(&field, &users)?;
            qbaf.push_argument(id, score).map_err(|e| match e {
                QbafError::DuplicateArgument { id, .. } => Rejection::new(
                    RejectKind::DuplicateArgument,
                    format!("argument {id:?} is declared more than once"),
                )
                .with_field(format!("{field}.id"))
                .with_argument(id),
                other => Rejection::from_qbaf(&other, "arguments", "relations"),
            })?;
            info.push(meta);
        }
        for (i, r) in self.relations.iter().enumerate() {
            qbaf.push_relation(r.kind, &r.from, &r.to, i)
                .map_err(|e| Rejection::from_qbaf(&e, "arguments", "relations"))?;
        }
        let options = (0..self.options.len()).collect();
        let framework = MupFramework::new(qbaf, options, info, users)
            .map_err(|e| Rejection::from_structure(&e, "options"))?;
        if let Some(policy) = &self.tie_policy {
            policy.check(&framework.option_ids()).map_err(|e| {
                Rejection::invalid(
                    "tie_policy",
                    format!("prefer:{} names no option of this framework", e.option),
                )
            })?;
        }
        Ok(framework)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_frailty_template_is_a_valid_mup_qbaf() {
        let spec = &builtin_frameworks()[0];
        assert_eq!(spec.id, "frailty-repeat");
        let f = spec.compile().unwrap();
        assert_eq!(f.option_ids(), vec!["r", "not_r"]);
        assert_eq!(f.qbaf().len(), 2 + spec.arguments.len());
        assert_eq!(f.qbaf().relations().len(), 30);
    }

    #[test]
    fn the_builtin_speed_template_shares_the_frailty_task_arguments_by_id() {
        let (frailty, speed) = (&builtin_frameworks()[0], &builtin_frameworks()[1]);
        assert_eq!(speed.id, "robot-speed");
        let f = speed.compile().unwrap();
        assert_eq!(f.option_ids(), vec!["fast", "slow", "very_slow"]);
        // One fact, one definition: the same id, base score and activation in both templates.
        for id in ["T1", "T2", "T3", "T4", "T5"] {
            let find = |s: &FrameworkSpec| s.arguments.iter().find(|a| a.id == id).cloned();
            let (a, b) = (find(frailty).unwrap(), find(speed).unwrap());
            assert_eq!(
                (a.base_score, a.activation),
                (b.base_score, b.activation),
                "{id}"
            );
        }
        // What activates T1 is the same too: its supporters among the task arguments.
        let supporters = |s: &FrameworkSpec| {
            let mut v: Vec<String> = s
                .relations
                .iter()
                .filter(|r| r.to == "T1" && r.kind == crate::qbaf::RelationKind::Support)
                .map(|r| r.from.clone())
                .collect();
            v.sort();
            v
        };
        assert_eq!(supporters(frailty), supporters(speed));
    }

    #[test]
    fn errors_name_the_field() {
        let mut spec = builtin_frameworks()[0].clone();
        spec.relations.push(RelationDto::new(
            crate::qbaf::RelationKind::Attack,
            "r",
            "T1",
        ));
        let p = spec.compile().unwrap_err();
        assert_eq!(crate::api::Problem::from(&p).status, 422);
        assert_eq!(p.argument.as_deref(), Some("r"));

        let mut spec = builtin_frameworks()[0].clone();
        spec.arguments[3].base_score = Some(1.5);
        let p = spec.compile().unwrap_err();
        assert_eq!(p.field.as_deref(), Some("arguments[3].base_score"));

        let mut spec = builtin_frameworks()[0].clone();
        spec.arguments[1].id = "r".into();
        let p = spec.compile().unwrap_err();
        assert_eq!(p.field.as_deref(), Some("arguments[1].id"));

        let mut spec = builtin_frameworks()[0].clone();
        spec.arguments[2].owner = Some("nurse".into());
        let p = spec.compile().unwrap_err();
        assert_eq!(p.field.as_deref(), Some("arguments[2].owner"));

        let mut spec = builtin_frameworks()[0].clone();
        spec.tie_policy = Some(TiePolicy::Prefer("nope".into()));
        assert_eq!(
            spec.compile().unwrap_err().field.as_deref(),
            Some("tie_policy")
        );
    }
}
