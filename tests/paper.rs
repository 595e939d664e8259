//! The paper's worked examples (Sec. 5.3) through the stateless request API, every conflict case and
//! tie policy of MUPCR (Alg. 1, SPEC §4-5) through the same API, and the structure errors with the
//! fields of their problem documents.

use mupqbaf::api::Problem;
use mupqbaf::api::evaluate::{EvaluateRequest, EvaluateResponse, evaluate, parse_json};
use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::mup::{Case, DecisionStatus, Profile, Sign, State, TiePolicy};
use mupqbaf::qbaf::SemanticsKind;
use serde_json::{Value, json};

fn eval(body: &Value) -> Result<EvaluateResponse, Problem> {
    let req: EvaluateRequest = parse_json(body.to_string().as_bytes())?;
    Ok(evaluate(&req)?)
}

/// A request with the frailty template's options and the named arguments (with their template labels,
/// owners and base scores, overridden by `scores`), and every template relation among them.
fn frailty_request(active: &[&str], scores: &[(&str, f64)], preferences: Value) -> Value {
    let spec = &builtin_frameworks()[0];
    let keep = |id: &str| id == "r" || id == "not_r" || active.contains(&id);
    let arguments: Vec<Value> = spec
        .options
        .iter()
        .chain(&spec.arguments)
        .filter(|a| keep(&a.id))
        .map(|a| {
            let mut a = a.clone();
            if let Some(&(_, s)) = scores.iter().find(|(id, _)| *id == a.id) {
                a.base_score = Some(s);
            }
            serde_json::to_value(a).unwrap()
        })
        .collect();
    assert_eq!(
        arguments.len(),
        2 + active.len(),
        "unknown id in {active:?}"
    );
    let relations: Vec<Value> = spec
        .relations
        .iter()
        .filter(|r| keep(&r.from) && keep(&r.to))
        .map(|r| serde_json::to_value(r).unwrap())
        .collect();
    json!({
        "arguments": arguments,
        "relations": relations,
        "options": ["r", "not_r"],
        "preferences": preferences,
    })
}

/// σ(o) within half a unit of the paper's last printed digit.
fn printed(value: f64, paper: &str) {
    let decimals = paper.split('.').nth(1).map_or(0, str::len) as i32;
    let p: f64 = paper.parse().unwrap();
    assert!(
        (value - p).abs() <= 0.5 * 10f64.powi(-decimals),
        "{value} does not print as {paper}"
    );
}

/// Closed forms here are rationals computed in a different order than the solver; a few ulps.
const CLOSED_FORM: f64 = 1e-15;

fn caregiver_repeats() -> Value {
    json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
}

fn caregiver_does_not_repeat() -> Value {
    json!({"caregiver": {"r": "-", "not_r": "+"}, "care_recipient": {"r": "+", "not_r": "-"}})
}

#[test]
fn example_1_adding_arguments() {
    // CG4, CG5 support r and attack not_r; CR3 the opposite; all 0.5.
    // E(r) = 0.5 + 0.5 − 0.5 = 0.5 → σ(r) = 0.5 + 0.5·0.25/1.25 = 0.6; σ(not_r) = 0.4.
    let r = eval(&frailty_request(
        &["CG4", "CG5", "CR3"],
        &[],
        caregiver_repeats(),
    ))
    .unwrap();
    let d = r.decision.unwrap();
    printed(d.strengths["r"], "0.6");
    printed(d.strengths["not_r"], "0.4");
    assert!((d.strengths["r"] - 0.6).abs() <= CLOSED_FORM);
    assert!((d.strengths["not_r"] - 0.4).abs() <= CLOSED_FORM);
    assert_eq!(d.status, DecisionStatus::Resolved);
    assert_eq!(d.selected.as_deref(), Some("r"));
    assert_eq!(d.case, Case::C1);
    assert_eq!(d.cases, vec![Case::C1, Case::C2, Case::C3]);
    assert_eq!(d.candidates, vec!["r", "not_r"]);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);

    // T3 (lost balance) supports T1 (risk of falling): σ(T1) = 0.5 + 0.5·0.25/1.25 = 0.6.
    // E(r) = 1 − 0.5 − 0.6 = −0.1 → σ(r) = 0.5·(1 − 0.01/1.01) = 50/101; σ(not_r) = 51/101.
    let r = eval(&frailty_request(
        &["CG4", "CG5", "CR3", "T3", "T1"],
        &[],
        caregiver_repeats(),
    ))
    .unwrap();
    assert!((r.strengths["T1"] - 0.6).abs() <= CLOSED_FORM);
    let d = r.decision.unwrap();
    printed(d.strengths["r"], "0.495");
    printed(d.strengths["not_r"], "0.505");
    assert!((d.strengths["r"] - 50.0 / 101.0).abs() <= CLOSED_FORM);
    assert!((d.strengths["not_r"] - 51.0 / 101.0).abs() <= CLOSED_FORM);
    assert_eq!(d.selected.as_deref(), Some("not_r"));
    assert_eq!(d.status, DecisionStatus::Resolved);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}

#[test]
fn example_1_through_the_template_activation() {
    // The same example on the compiled template: activating T3 alone brings in T1 (any_supporter).
    let spec = &builtin_frameworks()[0];
    let f = spec.compile().unwrap();
    let q = f.qbaf();
    let state = |active: &[&str]| {
        let mut explicit = vec![false; q.len()];
        for a in active {
            explicit[q.index_of(a).unwrap()] = true;
        }
        let mut profile = Profile::new(f.users().to_vec(), 2);
        profile.set(0, 0, Sign::Plus);
        profile.set(0, 1, Sign::Minus);
        profile.set(1, 0, Sign::Minus);
        profile.set(1, 1, Sign::Plus);
        State {
            explicit,
            base: q.base_scores().to_vec(),
            profile,
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        }
    };
    let e = f.evaluate(&state(&["CG4", "CG5", "CR3"]));
    assert!(!e.active[q.index_of("T1").unwrap()]);
    assert_eq!(e.decision.selected.as_deref(), Some("r"));
    assert!((e.decision.strengths["r"] - 0.6).abs() <= CLOSED_FORM);
    let e = f.evaluate(&state(&["CG4", "CG5", "CR3", "T3"]));
    assert!(e.active[q.index_of("T1").unwrap()]);
    assert_eq!(e.decision.selected.as_deref(), Some("not_r"));
    assert!((e.decision.strengths["r"] - 50.0 / 101.0).abs() <= CLOSED_FORM);
    assert!((e.decision.strengths["not_r"] - 51.0 / 101.0).abs() <= CLOSED_FORM);
}

#[test]
fn example_2_changing_base_scores() {
    // CG1 (0.9) attacks r and supports not_r; CR2 (0.7) the opposite.
    // E(r) = 0.7 − 0.9 = −0.2 → σ(r) = 0.5 − 0.5·0.04/1.04 = 25/52; σ(not_r) = 27/52.
    let r = eval(&frailty_request(
        &["CG1", "CR2"],
        &[("CG1", 0.9), ("CR2", 0.7)],
        caregiver_does_not_repeat(),
    ))
    .unwrap();
    let d = r.decision.unwrap();
    printed(d.strengths["r"], "0.48");
    printed(d.strengths["not_r"], "0.52");
    assert!((d.strengths["r"] - 25.0 / 52.0).abs() <= CLOSED_FORM);
    assert!((d.strengths["not_r"] - 27.0 / 52.0).abs() <= CLOSED_FORM);
    assert_eq!(d.selected.as_deref(), Some("not_r"));
    assert_eq!(d.case, Case::C1);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);

    // CG1 lowered to 0.6: E(r) = 0.1 → σ(r) = 0.5 + 0.5·0.01/1.01 = 51/101; σ(not_r) = 50/101.
    let r = eval(&frailty_request(
        &["CG1", "CR2"],
        &[("CG1", 0.6), ("CR2", 0.7)],
        caregiver_does_not_repeat(),
    ))
    .unwrap();
    let d = r.decision.unwrap();
    printed(d.strengths["r"], "0.505");
    printed(d.strengths["not_r"], "0.495");
    assert!((d.strengths["r"] - 51.0 / 101.0).abs() <= CLOSED_FORM);
    assert!((d.strengths["not_r"] - 50.0 / 101.0).abs() <= CLOSED_FORM);
    assert_eq!(d.selected.as_deref(), Some("r"));
    assert_eq!(d.status, DecisionStatus::Resolved);
}

#[test]
fn the_readme_example_file_matches_example_1() {
    let body = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/evaluate-example1.json"
    ))
    .unwrap();
    let req: EvaluateRequest = parse_json(&body).unwrap();
    let d = evaluate(&req).unwrap().decision.unwrap();
    assert_eq!(d.selected.as_deref(), Some("not_r"));
    assert!((d.strengths["r"] - 50.0 / 101.0).abs() <= CLOSED_FORM);
}

// ----------------------------------------------------------------------------------------------------
// Conflict cases and tie policies through the request API
// ----------------------------------------------------------------------------------------------------

/// Three options with distinct strengths, plus two more that tie:
/// σ(o1) > σ(o2) = σ(o4) = 0.5 > σ(o3), σ(o5) = 0.5.
/// s (0.8) supports o1: σ(o1) = 0.5 + 0.5·0.64/1.64; x (0.8) attacks o3: σ(o3) = 0.5 − 0.5·0.64/1.64.
fn options_request(options: &[&str], preferences: Value, tie_policy: Option<&str>) -> Value {
    let mut body = json!({
        "arguments": [
            {"id": "o1"}, {"id": "o2"}, {"id": "o3"}, {"id": "o4"}, {"id": "o5"},
            {"id": "s", "base_score": 0.8}, {"id": "x", "base_score": 0.8}
        ],
        "relations": [
            {"type": "support", "from": "s", "to": "o1"},
            {"type": "attack", "from": "x", "to": "o3"}
        ],
        "options": options,
        "preferences": preferences,
    });
    // The relations of s and x need their options; drop unused arguments so the structure holds.
    let all = ["o1", "o2", "o3", "o4", "o5"];
    let unused: Vec<&str> = all
        .iter()
        .copied()
        .filter(|o| !options.contains(o))
        .collect();
    let drop = |id: &str| {
        unused.contains(&id)
            || (id == "s" && unused.contains(&"o1"))
            || (id == "x" && unused.contains(&"o3"))
    };
    let args = body["arguments"].as_array().unwrap().clone();
    body["arguments"] = args
        .into_iter()
        .filter(|a| !drop(a["id"].as_str().unwrap()))
        .collect();
    let rels = body["relations"].as_array().unwrap().clone();
    body["relations"] = rels
        .into_iter()
        .filter(|r| !drop(r["from"].as_str().unwrap()) && !drop(r["to"].as_str().unwrap()))
        .collect();
    if let Some(p) = tie_policy {
        body["tie_policy"] = json!(p);
    }
    body
}

struct Outcome {
    case: Case,
    cases: Vec<Case>,
    candidates: Vec<String>,
    status: DecisionStatus,
    selected: Option<String>,
    tied: Vec<String>,
}

fn decide(options: &[&str], preferences: Value, tie_policy: Option<&str>) -> Outcome {
    let r = eval(&options_request(options, preferences, tie_policy)).unwrap();
    let d = r.decision.unwrap();
    let expected_o1 = 0.5 + 0.5 * 0.64 / 1.64;
    if let Some(s) = d.strengths.get("o1") {
        assert!((s - expected_o1).abs() <= CLOSED_FORM);
    }
    Outcome {
        case: d.case,
        cases: d.cases,
        candidates: d.candidates,
        status: d.status,
        selected: d.selected,
        tied: d.tied,
    }
}

const O123: [&str; 3] = ["o1", "o2", "o3"];

#[test]
fn conflict_cases_maximise_over_every_option() {
    // C.1 only: o3 is + for u1 and − for u2 (no crossed + or −).
    let o = decide(&O123, json!({"u1": {"o3": "+"}, "u2": {"o3": "-"}}), None);
    assert_eq!((o.case, o.cases.clone()), (Case::C1, vec![Case::C1]));
    assert_eq!(o.candidates, O123);
    assert_eq!(o.selected.as_deref(), Some("o1"));

    // C.2 only: u1 prefers o2, u2 prefers o3; o1 wins although nobody asked for it.
    let o = decide(&O123, json!({"u1": {"o2": "+"}, "u2": {"o3": "+"}}), None);
    assert_eq!((o.case, o.cases.clone()), (Case::C2, vec![Case::C2]));
    assert_eq!(o.selected.as_deref(), Some("o1"));

    // C.3 only: u1 rejects o1, u2 rejects o2.
    let o = decide(&O123, json!({"u1": {"o1": "-"}, "u2": {"o2": "-"}}), None);
    assert_eq!((o.case, o.cases.clone()), (Case::C3, vec![Case::C3]));
    assert_eq!(o.selected.as_deref(), Some("o1"));

    // All three at once; `case` is the first.
    let o = decide(
        &O123,
        json!({"u1": {"o1": "+", "o2": "-"}, "u2": {"o1": "-", "o2": "+"}}),
        None,
    );
    assert_eq!(o.case, Case::C1);
    assert_eq!(o.cases, vec![Case::C1, Case::C2, Case::C3]);

    // Unclassified (u1 prefers two options, u2 indifferent): decided like a conflict.
    let o = decide(&O123, json!({"u1": {"o2": "+", "o3": "+"}, "u2": {}}), None);
    assert_eq!((o.case, o.cases.clone()), (Case::Unclassified, vec![]));
    assert_eq!(o.candidates, O123);
    assert_eq!(o.selected.as_deref(), Some("o1"));
}

#[test]
fn no_conflict_cases_restrict_the_candidates() {
    // NC.1 with a shared +: only o3 is a candidate, though it is the weakest.
    let o = decide(&O123, json!({"u1": {"o3": "+"}, "u2": {"o3": "+"}}), None);
    assert_eq!((o.case, o.cases.clone()), (Case::NC1, vec![]));
    assert_eq!(o.candidates, vec!["o3"]);
    assert_eq!(o.selected.as_deref(), Some("o3"));

    // NC.1 with identical rows of − and 0: O⁺ empty, O⁰ = {o2, o3}.
    let o = decide(&O123, json!({"u1": {"o1": "-"}, "u2": {"o1": "-"}}), None);
    assert_eq!(o.case, Case::NC1);
    assert_eq!(o.candidates, vec!["o2", "o3"]);
    assert_eq!(o.selected.as_deref(), Some("o2"));

    // NC.1 with everything −: O⁻.
    let all_minus = json!({"o1": "-", "o2": "-", "o3": "-"});
    let o = decide(&O123, json!({"u1": all_minus, "u2": all_minus}), None);
    assert_eq!(o.case, Case::NC1);
    assert_eq!(o.candidates, O123);
    assert_eq!(o.selected.as_deref(), Some("o1"));

    // NC.2: u1 prefers o3, u2 is indifferent to everything: O⁺ = {o3}.
    let o = decide(&O123, json!({"u1": {"o3": "+"}, "u2": {}}), None);
    assert_eq!(
        (o.case, o.candidates.clone()),
        (Case::NC2, vec!["o3".into()])
    );
    assert_eq!(o.selected.as_deref(), Some("o3"));

    // NC.3: u1 rejects o1, u2 indifferent: O⁰ \ O⁻ = {o2, o3}.
    let o = decide(&O123, json!({"u1": {"o1": "-"}, "u2": {}}), None);
    assert_eq!(
        (o.case, o.candidates.clone()),
        (Case::NC3, vec!["o2".into(), "o3".into()])
    );
    assert_eq!(o.selected.as_deref(), Some("o2"));

    // No preferences at all: NC.1 with every set empty falls back to O.
    let o = decide(&O123, json!({}), None);
    assert_eq!(
        (o.case, o.candidates.clone()),
        (Case::NC1, O123.map(String::from).to_vec())
    );
    assert_eq!(o.selected.as_deref(), Some("o1"));
}

#[test]
fn tie_policies() {
    // o2 and o4 both have σ = 0.5 exactly; o3 is weaker. u1 wants o2, u2 wants o4 (C.2).
    let opts = ["o2", "o3", "o4"];
    let prefs = || json!({"u1": {"o2": "+"}, "u2": {"o4": "+"}});
    let o = decide(&opts, prefs(), None);
    assert_eq!(o.case, Case::C2);
    assert_eq!((o.status, o.selected.clone()), (DecisionStatus::Tie, None));
    assert_eq!(o.tied, vec!["o2", "o4"]);
    let o = decide(&opts, prefs(), Some("report"));
    assert_eq!((o.status, o.selected.clone()), (DecisionStatus::Tie, None));
    let o = decide(&opts, prefs(), Some("first"));
    assert_eq!(
        (o.status, o.selected.as_deref()),
        (DecisionStatus::Tie, Some("o2"))
    );
    assert_eq!(o.tied, vec!["o2", "o4"]);
    let o = decide(&opts, prefs(), Some("prefer:o4"));
    assert_eq!(
        (o.status, o.selected.as_deref()),
        (DecisionStatus::Tie, Some("o4"))
    );
    // The declared default is not among the tied: first.
    let o = decide(&opts, prefs(), Some("prefer:o3"));
    assert_eq!(o.selected.as_deref(), Some("o2"));

    // A tie outside the candidate set does not matter: NC.2 restricts to o3.
    let o = decide(&opts, json!({"u1": {"o3": "+"}, "u2": {}}), None);
    assert_eq!(o.case, Case::NC2);
    assert_eq!(
        (o.status, o.selected.as_deref()),
        (DecisionStatus::Resolved, Some("o3"))
    );
    assert!(o.tied.is_empty());

    // With the strongest option among the candidates there is no tie.
    let o = decide(&["o1", "o2", "o4"], json!({}), None);
    assert_eq!(
        (o.status, o.selected.as_deref()),
        (DecisionStatus::Resolved, Some("o1"))
    );

    // prefer: naming something that is not an option is a 422 on tie_policy; a malformed policy is a
    // 422 too.
    for bad in ["prefer:o1", "prefer:nope", "random", "prefer:"] {
        let p = eval(&options_request(&opts, prefs(), Some(bad))).unwrap_err();
        assert_eq!(
            (p.status, p.field.as_deref()),
            (422, Some("tie_policy")),
            "{bad}"
        );
    }
}

#[test]
fn paper_examples_tie_at_the_balance_point() {
    // Example 2 with CG1 = CR2: E(r) = E(not_r) = 0, both 0.5: a tie the robot must report.
    let r = eval(&frailty_request(
        &["CG1", "CR2"],
        &[("CG1", 0.7), ("CR2", 0.7)],
        caregiver_does_not_repeat(),
    ))
    .unwrap();
    let d = r.decision.unwrap();
    assert_eq!(d.strengths["r"], 0.5);
    assert_eq!(d.status, DecisionStatus::Tie);
    assert_eq!(d.selected, None);
    assert_eq!(d.tied, vec!["r", "not_r"]);
}

// ----------------------------------------------------------------------------------------------------
// Structure errors
// ----------------------------------------------------------------------------------------------------

fn structure_error(body: Value) -> Problem {
    let p = eval(&body).unwrap_err();
    assert_eq!(p.status, 422, "{p:?}");
    assert!(p.type_.ends_with("/invalid-structure"), "{}", p.type_);
    p
}

#[test]
fn option_with_outgoing_relation() {
    let p = structure_error(json!({
        "arguments": [{"id": "r"}, {"id": "not_r"}, {"id": "T1"}],
        "relations": [
            {"type": "attack", "from": "T1", "to": "r"},
            {"type": "attack", "from": "r", "to": "not_r"}
        ],
        "options": ["r", "not_r"]
    }));
    assert_eq!(p.argument.as_deref(), Some("r"));
    let rel = p.relation.unwrap();
    assert_eq!(
        (rel.kind, rel.from.as_str(), rel.to.as_str()),
        (mupqbaf::qbaf::RelationKind::Attack, "r", "not_r")
    );
    assert!(p.detail.contains("\"r\""), "{}", p.detail);
}

#[test]
fn argument_without_path_to_an_option() {
    // X attacks Y, Y reaches nothing: both lack a path; the first one declared is named.
    let p = structure_error(json!({
        "arguments": [{"id": "r"}, {"id": "not_r"}, {"id": "CG1"}, {"id": "X"}, {"id": "Y"}],
        "relations": [
            {"type": "attack", "from": "CG1", "to": "r"},
            {"type": "attack", "from": "X", "to": "Y"}
        ],
        "options": ["r", "not_r"]
    }));
    assert_eq!(p.argument.as_deref(), Some("X"));
    assert!(p.detail.contains("\"X\""), "{}", p.detail);
}

#[test]
fn cycle_members_are_reported() {
    let p = structure_error(json!({
        "arguments": [{"id": "r"}, {"id": "A"}, {"id": "B"}, {"id": "C"}, {"id": "D"}],
        "relations": [
            {"type": "attack", "from": "D", "to": "A"},
            {"type": "attack", "from": "A", "to": "B"},
            {"type": "support", "from": "B", "to": "C"},
            {"type": "attack", "from": "C", "to": "A"},
            {"type": "support", "from": "C", "to": "r"}
        ],
        "options": ["r"]
    }));
    let mut members = p.arguments.unwrap();
    members.sort();
    // D leads into the cycle but is not on it.
    assert_eq!(members, vec!["A", "B", "C"]);

    // A self-support is a cycle of one.
    let p = structure_error(json!({
        "arguments": [{"id": "r"}, {"id": "A"}],
        "relations": [
            {"type": "support", "from": "A", "to": "A"},
            {"type": "support", "from": "A", "to": "r"}
        ],
        "options": ["r"]
    }));
    assert_eq!(p.arguments.unwrap(), vec!["A"]);

    // Without options the same graph is a general QBAF and is solved.
    let r = eval(&json!({
        "arguments": [{"id": "r"}, {"id": "A"}],
        "relations": [
            {"type": "support", "from": "A", "to": "A"},
            {"type": "support", "from": "A", "to": "r"}
        ]
    }))
    .unwrap();
    assert!(r.converged && r.decision.is_none());
}

#[test]
fn option_errors_name_the_option() {
    let base = || json!({"arguments": [{"id": "a"}, {"id": "b"}], "relations": [{"type": "support", "from": "b", "to": "a"}]});
    let mut body = base();
    body["options"] = json!(["zz"]);
    let p = eval(&body).unwrap_err();
    assert_eq!(
        (p.status, p.field.as_deref(), p.argument.as_deref()),
        (422, Some("options[0]"), Some("zz"))
    );
    let mut body = base();
    body["options"] = json!(["a", "a"]);
    let p = eval(&body).unwrap_err();
    assert_eq!(
        (p.field.as_deref(), p.argument.as_deref()),
        (Some("options[1]"), Some("a"))
    );
    let mut body = base();
    body["options"] = json!([]);
    assert_eq!(eval(&body).unwrap_err().field.as_deref(), Some("options"));
    // A preference for a non-option and an invalid sign.
    let mut body = base();
    body["options"] = json!(["a"]);
    body["preferences"] = json!({"u": {"b": "+"}});
    let p = eval(&body).unwrap_err();
    assert_eq!(
        (p.status, p.field.as_deref()),
        (422, Some("preferences.u.b"))
    );
    body["preferences"] = json!({"u": {"a": "yes"}});
    let p = eval(&body).unwrap_err();
    assert_eq!(
        (p.status, p.field.as_deref()),
        (422, Some("preferences.u.a"))
    );
}

/// Explains the change between two frailty requests (`POST /v1/evaluate/change`'s function).
fn change(before: Value, after: Value) -> mupqbaf::api::change::ChangeExplanationView {
    let req: mupqbaf::api::change::ChangeRequest = parse_json(
        json!({"before": before, "after": after})
            .to_string()
            .as_bytes(),
    )
    .unwrap();
    mupqbaf::api::change::evaluate_change(&req).unwrap()
}

#[test]
fn example_1_change_is_explained_by_the_risk_of_falling() {
    // Observing T3 (lost balance) brings in T1 (risk of falling): r 0.6 → 50/101, the robot
    // flips to not_r. Reverting T1 alone restores r > not_r (T3 only acts through T1); reverting
    // T3 alone leaves T1 at its base 0.5 and ties the options (E = 0), so {T3} is not enough.
    let e = change(
        frailty_request(&["CG4", "CG5", "CR3"], &[], caregiver_repeats()),
        frailty_request(&["CG4", "CG5", "CR3", "T3", "T1"], &[], caregiver_repeats()),
    );
    assert!(e.decision_changed && e.order_changed);
    assert_eq!(e.order_before[0].relation, ">");
    assert_eq!(e.order_after[0].relation, "<");
    assert_eq!(e.candidates, vec!["T1", "T3"]);
    assert_eq!(e.sufficient, vec![vec!["T1"]]);
    assert_eq!(e.counterfactual, vec![vec!["T1"]]);
    assert_eq!(e.necessary, Some(vec![vec!["T1".to_string()]]));
    assert!(e.search.exact);
    assert_eq!(
        e.sentence,
        "The robot changed its mind because it observed \"Risk of falling detected\"; without that it would still choose \"Repeat the test\"."
    );
    assert_eq!(e.counterfactual_sentences.len(), 1);
}

#[test]
fn example_2_change_is_explained_by_the_caregivers_lowered_score() {
    // CG1 0.9 → 0.6 flips not_r to r; CG1 is the only argument that differs.
    let e = change(
        frailty_request(
            &["CG1", "CR2"],
            &[("CG1", 0.9), ("CR2", 0.7)],
            caregiver_does_not_repeat(),
        ),
        frailty_request(
            &["CG1", "CR2"],
            &[("CG1", 0.6), ("CR2", 0.7)],
            caregiver_does_not_repeat(),
        ),
    );
    assert!(e.decision_changed && e.order_changed);
    assert_eq!(e.candidates, vec!["CG1"]);
    assert_eq!(e.sufficient, vec![vec!["CG1"]]);
    assert_eq!(e.counterfactual, vec![vec!["CG1"]]);
    assert_eq!(e.necessary, Some(vec![vec!["CG1".to_string()]]));
    assert!(
        e.sentence
            .starts_with("The robot changed its mind because the weight of the caregiver's"),
        "{}",
        e.sentence
    );
    assert!(
        e.sentence.ends_with(
            "went from 0.90 to 0.60; without that it would still choose \"Do not repeat the test\"."
        ),
        "{}",
        e.sentence
    );
}

#[test]
fn a_change_that_keeps_the_order_has_only_the_empty_explanation() {
    let body = frailty_request(
        &["CG1", "CR2"],
        &[("CG1", 0.9), ("CR2", 0.7)],
        caregiver_does_not_repeat(),
    );
    let e = change(body.clone(), body);
    assert!(!e.decision_changed && !e.order_changed);
    assert_eq!(e.sufficient, vec![Vec::<String>::new()]);
    assert_eq!(e.counterfactual, vec![Vec::<String>::new()]);
    assert_eq!(
        e.sentence,
        "Nothing that changed altered the order of the options or the decision."
    );
}

#[test]
fn change_requests_need_the_same_options_and_semantics() {
    let a = frailty_request(&["CG1"], &[], caregiver_does_not_repeat());
    let mut b = a.clone();
    b["semantics"] = json!("df_quad");
    let req: mupqbaf::api::change::ChangeRequest =
        parse_json(json!({"before": a, "after": b}).to_string().as_bytes()).unwrap();
    let p = mupqbaf::api::change::evaluate_change(&req).unwrap_err();
    assert_eq!(
        (Problem::from(&p).status, p.field.as_deref()),
        (422, Some("after.semantics"))
    );
    let mut c = a.clone();
    c["options"] = json!(["not_r", "r"]);
    let req: mupqbaf::api::change::ChangeRequest =
        parse_json(json!({"before": a, "after": c}).to_string().as_bytes()).unwrap();
    let p = mupqbaf::api::change::evaluate_change(&req).unwrap_err();
    assert_eq!(p.field.as_deref(), Some("after.options"));
    let mut d = a.clone();
    d["arguments"][0]["base_score"] = json!(2.0);
    let req: mupqbaf::api::change::ChangeRequest =
        parse_json(json!({"before": d, "after": a}).to_string().as_bytes()).unwrap();
    let p = mupqbaf::api::change::evaluate_change(&req).unwrap_err();
    assert!(
        p.field
            .as_deref()
            .unwrap_or("")
            .starts_with("before.arguments[0]"),
        "{:?}",
        p.field
    );
}
