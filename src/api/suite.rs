//! The test suite format `mupqbaf-suite/1` (issue 24; docs/GUIDE.md "Test suites"): a framework
//! and cases, each a `POST /v1/sessions` body's state (preferences, active arguments, base scores)
//! with the outcome it must lead to. Parsed strictly ([`parse_body`]: unknown fields, repeated
//! keys and wrong types refused, the error naming the field and the case), each case resolved
//! into a session exactly as `POST /v1/sessions` resolves its body ([`CreateSession::resolve`]),
//! then run by [`crate::app::suite::run`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::dto::present;
use super::framework::{FrameworkSpec, builtin_frameworks};
use super::session::CreateSession;
use super::strict::parse_body;
use super::wire::Preferences;
use crate::app::Rejection;
use crate::app::session::Template;
use crate::app::suite::{self, Case, Expected, RelationRef, SuiteReport};
use crate::mup::{DecisionStatus, TiePolicy};
use crate::qbaf::SemanticsKind;

/// The `format` this version reads. A later, incompatible format gets a new number; this one
/// keeps reading `/1` files.
pub const FORMAT: &str = "mupqbaf-suite/1";

/// A suite file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// Always [`FORMAT`].
    pub format: String,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub name: Option<String>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub description: Option<String>,
    /// A built-in framework id (`"frailty-repeat"`), a path to a framework file ending in
    /// `.json` (relative to the suite file), or a framework body as `POST /v1/frameworks` takes
    /// it. Read as a value first and parsed as a framework when it is an object, so its errors
    /// name `framework.…`.
    pub framework: serde_json::Value,
    pub cases: Vec<CaseFile>,
}

/// One case: the state of a new session of the framework and what its decision must be.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[derive(PartialEq, utoipa::ToSchema)]
pub struct CaseFile {
    pub name: String,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub description: Option<String>,
    /// As in `POST /v1/sessions`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub preferences: Option<Preferences>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub active: Option<Vec<String>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub base_scores: Option<BTreeMap<String, f64>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub semantics: Option<SemanticsKind>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub tie_policy: Option<TiePolicy>,
    pub expect: ExpectFile,
}

/// What a case expects; at least one field.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[derive(PartialEq, utoipa::ToSchema)]
pub struct ExpectFile {
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub status: Option<DecisionStatus>,
    /// The selected option; `null` for none (a tie reported).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub selected: Option<Option<String>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub tied: Option<Vec<String>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub most_influential: Option<InfluentialFile>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub summary_contains: Option<String>,
}

/// The most influential relation and/or argument.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[derive(PartialEq, utoipa::ToSchema)]
pub struct InfluentialFile {
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub relation: Option<RelationFile>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    pub argument: Option<String>,
}

/// A relation by its ends.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[derive(PartialEq, utoipa::ToSchema)]
pub struct RelationFile {
    pub from: String,
    pub to: String,
}

/// A parsed suite: its framework compiled and every case resolved.
#[derive(Clone, Debug)]
pub struct Suite {
    pub name: Option<String>,
    pub template: Template,
    pub cases: Vec<Case>,
}

impl Suite {
    /// Runs every case ([`suite::run`]).
    pub fn run(&self) -> SuiteReport {
        suite::run(&self.template, &self.cases)
    }
}

/// Parses a suite file. `load` reads a framework file the suite names by path (the caller knows
/// where the suite lives; this module does no I/O).
pub fn parse(
    bytes: &[u8],
    load: impl Fn(&str) -> Result<Vec<u8>, Rejection>,
) -> Result<Suite, Rejection> {
    let file: SuiteFile = parse_body(bytes).map_err(|e| name_case(e, bytes))?;
    if file.format != FORMAT {
        return Err(Rejection::invalid(
            "format",
            format!(
                "format {:?} is not one this version reads; it reads {FORMAT:?}",
                file.format
            ),
        ));
    }
    let template = framework(&file.framework, &load)?;
    let cases = resolve_cases(&template, &file.cases)?;
    Ok(Suite {
        name: file.name,
        template,
        cases,
    })
}

/// Cases resolved against `template` as `POST /v1/sessions` resolves its body (at least one, names
/// unique); errors name `cases[i].…` and start with the case's name. The server's suite of a stored
/// framework resolves its cases here too.
pub fn resolve_cases(template: &Template, cases: &[CaseFile]) -> Result<Vec<Case>, Rejection> {
    if cases.is_empty() {
        return Err(Rejection::invalid("cases", "a suite has at least one case"));
    }
    let mut resolved = Vec::with_capacity(cases.len());
    for (i, c) in cases.iter().enumerate() {
        let at = |e: Rejection| in_case(e, i, &c.name);
        if let Some(j) = cases[..i].iter().position(|d| d.name == c.name) {
            return Err(at(Rejection::invalid(
                "name",
                format!("case {j} has the same name; names identify cases in reports"),
            )));
        }
        resolved.push(case(template, c).map_err(at)?);
    }
    Ok(resolved)
}

/// The test cases a framework carries (its body's `tests`), resolved against its template; errors
/// name `tests[i].…`.
pub fn framework_tests(template: &Template, tests: &[CaseFile]) -> Result<Vec<Case>, Rejection> {
    resolve_cases(template, tests).map_err(|e| {
        let field = e.field.as_deref().map(|f| {
            f.strip_prefix("cases")
                .map_or(f.to_string(), |rest| format!("tests{rest}"))
        });
        match field {
            Some(f) => e.with_field(f),
            None => e,
        }
    })
}

/// The test cases a stored revision carries, as [`FrameworkSpec::tests_text`] wrote them.
pub fn stored_tests(text: &str) -> Result<Vec<CaseFile>, serde_json::Error> {
    serde_json::from_str(text)
}

/// The suite's framework: a built-in id, a `.json` path, or a body.
fn framework(
    value: &serde_json::Value,
    load: &impl Fn(&str) -> Result<Vec<u8>, Rejection>,
) -> Result<Template, Rejection> {
    let under = |e: Rejection, prefix: &str| {
        let field = match e.field.as_deref() {
            Some(f) if !f.is_empty() => format!("{prefix}.{f}"),
            _ => prefix.to_string(),
        };
        e.with_field(field)
    };
    match value {
        serde_json::Value::String(s) => {
            if let Some(spec) = builtin_frameworks().into_iter().find(|f| f.id == *s) {
                return spec.template().map_err(|e| under(e, "framework"));
            }
            if !s.ends_with(".json") {
                return Err(Rejection::invalid(
                    "framework",
                    format!(
                        "{s:?} is no built-in framework ({}) and no path ending in .json",
                        builtin_frameworks()
                            .iter()
                            .map(|f| f.id.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            let bytes = load(s).map_err(|e| under(e, "framework"))?;
            let spec: FrameworkSpec = parse_body(&bytes).map_err(|e| {
                let detail = format!("in {s}: {}", e.detail);
                let e = Rejection { detail, ..e };
                under(e, "framework")
            })?;
            spec.template().map_err(|e| under(e, "framework"))
        }
        serde_json::Value::Object(_) => {
            let bytes = serde_json::to_vec(value).map_err(|e| {
                Rejection::invalid("framework", format!("cannot be read back: {e}"))
            })?;
            let spec: FrameworkSpec = parse_body(&bytes).map_err(|e| under(e, "framework"))?;
            spec.template().map_err(|e| under(e, "framework"))
        }
        _ => Err(Rejection::invalid(
            "framework",
            "a built-in framework id, a path ending in .json, or a framework object",
        )),
    }
}

/// One case resolved as `POST /v1/sessions` resolves its body; errors name the case's fields.
fn case(template: &Template, c: &CaseFile) -> Result<Case, Rejection> {
    let body = CreateSession {
        framework: template.id().to_string(),
        preferences: c.preferences.clone(),
        active: c.active.clone(),
        base_scores: c.base_scores.clone(),
        semantics: c.semantics,
        tie_policy: c.tie_policy.clone(),
        ..CreateSession::default()
    };
    let session = body.resolve(template)?.next;
    Ok(Case {
        name: c.name.clone(),
        session,
        expected: expected(template, &c.expect)?,
    })
}

/// The expectations, their option and argument ids checked against the framework.
fn expected(template: &Template, e: &ExpectFile) -> Result<Expected, Rejection> {
    let f = &template.framework;
    let q = f.qbaf();
    let options = f.option_ids();
    let option = |field: &str, id: &str| {
        if options.contains(&id) {
            Ok(())
        } else {
            Err(Rejection::invalid(
                field,
                format!(
                    "{id:?} is not an option of {} ({})",
                    template.id(),
                    options.join(", ")
                ),
            ))
        }
    };
    if let Some(Some(s)) = &e.selected {
        option("expect.selected", s)?;
    }
    if let Some(tied) = &e.tied {
        for (k, t) in tied.iter().enumerate() {
            option(&format!("expect.tied[{k}]"), t)?;
        }
    }
    let influential = e.most_influential.as_ref();
    let relation = influential.and_then(|m| m.relation.as_ref());
    if let Some(r) = relation {
        let exists = q
            .relations()
            .iter()
            .any(|x| q.id(x.from).as_str() == r.from && q.id(x.to).as_str() == r.to);
        if !exists {
            return Err(Rejection::invalid(
                "expect.most_influential.relation",
                format!(
                    "{} has no relation from {:?} to {:?}",
                    template.id(),
                    r.from,
                    r.to
                ),
            ));
        }
    }
    let argument = influential.and_then(|m| m.argument.as_ref());
    if let Some(a) = argument
        && q.index_of(a).is_none_or(|i| f.is_option(i))
    {
        return Err(Rejection::invalid(
            "expect.most_influential.argument",
            format!("{a:?} is not a non-option argument of {}", template.id()),
        )
        .with_argument(a.as_str()));
    }
    let expected = Expected {
        status: e.status,
        selected: e.selected.clone(),
        tied: e.tied.clone(),
        most_influential_relation: relation.map(|r| RelationRef {
            from: r.from.clone(),
            to: r.to.clone(),
        }),
        most_influential_argument: argument.cloned(),
        summary_contains: e.summary_contains.clone(),
    };
    if expected == Expected::default() {
        return Err(Rejection::invalid(
            "expect",
            "a case expects something: status, selected, tied, most_influential or \
             summary_contains",
        ));
    }
    Ok(expected)
}

/// `e` inside case `i`: its field under `cases[i]`, its detail naming the case.
fn in_case(e: Rejection, i: usize, name: &str) -> Rejection {
    let field = match e.field.as_deref() {
        Some(f) if !f.is_empty() => format!("cases[{i}].{f}"),
        _ => format!("cases[{i}]"),
    };
    let detail = format!("case {name:?}: {}", e.detail);
    Rejection { detail, ..e }.with_field(field)
}

/// A parse error inside `cases[i]` with the case's name in its detail, when the name can be read.
fn name_case(e: Rejection, bytes: &[u8]) -> Rejection {
    let Some(i) = e
        .field
        .as_deref()
        .and_then(|f| f.strip_prefix("cases["))
        .and_then(|f| f.split(']').next())
        .and_then(|n| n.parse::<usize>().ok())
    else {
        return e;
    };
    let name = serde_json::from_slice::<serde_json::Value>(bytes)
        .ok()
        .and_then(|v| v["cases"][i]["name"].as_str().map(str::to_string));
    match name {
        Some(name) => {
            let detail = format!("case {name:?}: {}", e.detail);
            Rejection { detail, ..e }
        }
        None => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Value, json};

    const FRAILTY_SUITE: &str = include_str!("../../examples/suites/frailty-repeat.json");

    fn no_files(name: &str) -> Result<Vec<u8>, Rejection> {
        panic!("no framework file expected, asked for {name}")
    }

    fn caregiver_repeats() -> Value {
        json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
    }

    fn suite(cases: Value) -> Vec<u8> {
        json!({"format": FORMAT, "framework": "frailty-repeat", "cases": cases})
            .to_string()
            .into_bytes()
    }

    fn refused(body: &[u8]) -> Rejection {
        parse(body, no_files).expect_err("the suite is refused")
    }

    #[test]
    fn the_frailty_suite_passes_and_covers_the_whole_framework() {
        let report = parse(FRAILTY_SUITE.as_bytes(), no_files).unwrap().run();
        let failed: Vec<_> = report.cases.iter().filter(|c| !c.passed).collect();
        assert!(failed.is_empty(), "{failed:#?}");
        assert_eq!((report.passed, report.failed), (15, 0));
        // 21 non-option arguments and 30 relations in templates/frailty-repeat.json.
        let c = &report.coverage;
        assert_eq!((c.arguments, c.relations), (21, 30));
        assert_eq!((c.arguments_exercised, c.relations_exercised), (21, 30));
        assert_eq!(c.percent, 100.0);
    }

    #[test]
    fn cases_written_back_read_the_same() {
        // A framework carrying its cases stores them as written here.
        let file: SuiteFile = parse_body(FRAILTY_SUITE.as_bytes()).unwrap();
        let written = serde_json::to_vec(&file.cases).unwrap();
        let read: Vec<CaseFile> = serde_json::from_slice(&written).unwrap();
        let suite = parse(FRAILTY_SUITE.as_bytes(), no_files).unwrap();
        let again = suite::run(
            &suite.template,
            &resolve_cases(&suite.template, &read).unwrap(),
        );
        assert_eq!(again, suite.run());
        // `"selected": null` stays null, an absent field stays absent.
        let tie = serde_json::to_value(&read[4].expect).unwrap();
        assert_eq!(
            tie,
            json!({"status": "tie", "selected": null, "tied": ["r", "not_r"]})
        );
    }

    #[test]
    fn coverage_counts_what_reached_an_option_in_some_case() {
        // Example 1 before and after: CG4, CG5, CR3 with their six relations to the options,
        // then T3 → T1 and T1's two relations; nothing else is active.
        let body = suite(json!([
            {"name": "before", "preferences": caregiver_repeats(),
             "active": ["CG4", "CG5", "CR3"], "expect": {"selected": "r"}},
            {"name": "after", "preferences": caregiver_repeats(),
             "active": ["CG4", "CG5", "CR3", "T3"], "expect": {"selected": "not_r"}}
        ]));
        let report = parse(&body, no_files).unwrap().run();
        assert!(report.all_passed(), "{:#?}", report.cases);
        let c = &report.coverage;
        assert_eq!((c.arguments_exercised, c.relations_exercised), (5, 9));
        assert!((c.percent - 100.0 * 14.0 / 51.0).abs() < 1e-12);
        assert!(c.unexercised_arguments.contains(&"CG1".to_string()));
        assert!(!c.unexercised_arguments.contains(&"T1".to_string()));
        let t3 = RelationRef {
            from: "T3".into(),
            to: "T1".into(),
        };
        assert!(!c.unexercised_relations.contains(&t3));
        assert_eq!(c.unexercised_relations.len(), 30 - 9);
        assert_eq!(c.unexercised_arguments.len(), 21 - 5);
    }

    #[test]
    fn a_wrong_case_fails_with_each_unmet_expectation_named() {
        let body = suite(json!([
            {"name": "right", "preferences": caregiver_repeats(),
             "active": ["CG4", "CG5", "CR3"], "expect": {"selected": "r"}},
            {"name": "wrong", "preferences": caregiver_repeats(),
             "active": ["CG4", "CG5", "CR3", "T3"],
             "expect": {"status": "tie", "selected": "r", "tied": ["r", "not_r"],
                        "most_influential": {"argument": "CG4"},
                        "summary_contains": "nothing like this"}}
        ]));
        let report = parse(&body, no_files).unwrap().run();
        assert_eq!((report.passed, report.failed), (1, 1));
        let wrong = &report.cases[1];
        assert_eq!(wrong.name, "wrong");
        assert!(!wrong.passed);
        assert_eq!(
            wrong.failures[..4],
            [
                "status: expected tie, got resolved",
                "selected: expected r, got not_r",
                "tied: expected [r, not_r], got []",
                "most_influential.argument: expected CG4, got T1",
            ]
        );
        assert!(wrong.failures[4].starts_with("summary_contains: \"nothing like this\""));
        assert_eq!(wrong.failures.len(), 5);
    }

    #[test]
    fn selected_null_expects_a_reported_tie() {
        let body = suite(json!([
            {"name": "resolved", "preferences": caregiver_repeats(),
             "active": ["CG4"], "expect": {"selected": null}}
        ]));
        let report = parse(&body, no_files).unwrap().run();
        assert_eq!(report.cases[0].failures, ["selected: expected none, got r"]);
    }

    #[test]
    fn unknown_fields_are_refused_naming_the_case_and_field() {
        let body = suite(json!([
            {"name": "fine", "active": [], "expect": {"status": "tie"}},
            {"name": "typo", "active": [], "expect": {"selectd": "r"}}
        ]));
        let e = refused(&body);
        assert_eq!(e.field.as_deref(), Some("cases[1].expect.selectd"));
        assert!(e.detail.starts_with("case \"typo\": "), "{}", e.detail);
        assert!(e.detail.contains("selectd"), "{}", e.detail);
    }

    #[test]
    fn repeated_keys_are_refused() {
        let body = format!(
            r#"{{"format": "{FORMAT}", "framework": "frailty-repeat", "cases": [{{"name": "a", "expect": {{"status": "tie", "status": "resolved"}}}}]}}"#
        );
        let e = refused(body.as_bytes());
        assert_eq!(e.field.as_deref(), Some("cases[0].expect.status"));
    }

    #[test]
    fn the_format_is_versioned() {
        let body = json!({"format": "mupqbaf-suite/2", "framework": "frailty-repeat",
                          "cases": [{"name": "a", "expect": {"status": "tie"}}]});
        let e = refused(body.to_string().as_bytes());
        assert_eq!(e.field.as_deref(), Some("format"));
        assert!(e.detail.contains("mupqbaf-suite/1"), "{}", e.detail);
    }

    #[test]
    fn case_errors_are_those_of_post_sessions_under_the_case() {
        let body = suite(json!([
            {"name": "ok", "expect": {"status": "tie"}},
            {"name": "bad id", "active": ["CG4", "NOPE"], "expect": {"status": "tie"}}
        ]));
        let e = refused(&body);
        assert_eq!(e.field.as_deref(), Some("cases[1].active[1]"));
        assert_eq!(e.argument.as_deref(), Some("NOPE"));
        assert!(e.detail.starts_with("case \"bad id\": "), "{}", e.detail);

        let body = suite(json!([
            {"name": "score", "base_scores": {"CG1": 1.5}, "expect": {"status": "tie"}}
        ]));
        assert_eq!(
            refused(&body).field.as_deref(),
            Some("cases[0].base_scores.CG1")
        );
    }

    #[test]
    fn expectations_must_name_the_frameworks_options_and_relations() {
        for (expect, field) in [
            (json!({"selected": "maybe"}), "cases[0].expect.selected"),
            (json!({"tied": ["r", "later"]}), "cases[0].expect.tied[1]"),
            (
                json!({"most_influential": {"relation": {"from": "CG1", "to": "T1"}}}),
                "cases[0].expect.most_influential.relation",
            ),
            (
                json!({"most_influential": {"argument": "r"}}),
                "cases[0].expect.most_influential.argument",
            ),
            (json!({}), "cases[0].expect"),
        ] {
            let body = suite(json!([{"name": "c", "expect": expect}]));
            assert_eq!(refused(&body).field.as_deref(), Some(field), "{expect}");
        }
    }

    #[test]
    fn case_names_are_unique_and_a_suite_has_cases() {
        let body = suite(json!([
            {"name": "same", "expect": {"status": "tie"}},
            {"name": "same", "expect": {"status": "tie"}}
        ]));
        assert_eq!(refused(&body).field.as_deref(), Some("cases[1].name"));
        assert_eq!(refused(&suite(json!([]))).field.as_deref(), Some("cases"));
    }

    /// A two-option framework body: one argument for each option.
    fn speed_framework() -> Value {
        json!({
            "id": "corridor", "name": "Corridor speed",
            "options": [{"id": "fast"}, {"id": "slow"}],
            "users": [{"id": "nurse"}],
            "arguments": [{"id": "N1", "owner": "nurse", "base_score": 0.6},
                          {"id": "O1", "owner": "task", "base_score": 0.8}],
            "relations": [{"type": "support", "from": "N1", "to": "fast"},
                          {"type": "attack", "from": "O1", "to": "fast"}]
        })
    }

    #[test]
    fn a_framework_body_or_file_instead_of_a_built_in() {
        let cases = json!([{"name": "obstacle", "active": ["N1", "O1"],
                            "expect": {"selected": "slow",
                                       "most_influential": {"argument": "O1"}}}]);
        let inline = json!({"format": FORMAT, "framework": speed_framework(), "cases": cases});
        let report = parse(inline.to_string().as_bytes(), no_files)
            .unwrap()
            .run();
        assert!(report.all_passed(), "{:#?}", report.cases);
        assert_eq!(report.framework, "corridor");

        let by_path = json!({"format": FORMAT, "framework": "corridor.json", "cases": cases});
        let asked = std::cell::RefCell::new(Vec::new());
        let load = |name: &str| {
            asked.borrow_mut().push(name.to_string());
            Ok(speed_framework().to_string().into_bytes())
        };
        let report = parse(by_path.to_string().as_bytes(), load).unwrap().run();
        assert!(report.all_passed(), "{:#?}", report.cases);
        assert_eq!(*asked.borrow(), ["corridor.json"]);

        let mut bad = speed_framework();
        bad["relations"][0]["to"] = json!("nowhere");
        let body = json!({"format": FORMAT, "framework": bad, "cases": cases});
        let e = refused(body.to_string().as_bytes());
        assert!(
            e.field
                .as_deref()
                .is_some_and(|f| f.starts_with("framework.relations[0]")),
            "{e:?}"
        );

        let body = json!({"format": FORMAT, "framework": "no-such-framework", "cases": cases});
        assert_eq!(
            refused(body.to_string().as_bytes()).field.as_deref(),
            Some("framework")
        );
    }
}
