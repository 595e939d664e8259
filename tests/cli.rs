//! `mupqbaf evaluate [FILE|-]` as a user runs it (API.md, "Command line"): the response body on stdout
//! with exit 0; invalid input, malformed JSON included, as a problem document on stderr with exit 2.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

const EXAMPLE_1: &str = r#"{
  "arguments": [{"id": "r"}, {"id": "not_r"},
                {"id": "CG4", "owner": "caregiver"}, {"id": "CG5", "owner": "caregiver"},
                {"id": "CR3", "owner": "care_recipient"}, {"id": "T3"}, {"id": "T1"}],
  "relations": [
    {"type": "support", "from": "CG4", "to": "r"}, {"type": "attack", "from": "CG4", "to": "not_r"},
    {"type": "support", "from": "CG5", "to": "r"}, {"type": "attack", "from": "CG5", "to": "not_r"},
    {"type": "attack", "from": "CR3", "to": "r"}, {"type": "support", "from": "CR3", "to": "not_r"},
    {"type": "support", "from": "T3", "to": "T1"},
    {"type": "attack", "from": "T1", "to": "r"}, {"type": "support", "from": "T1", "to": "not_r"}
  ],
  "options": ["r", "not_r"],
  "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}
}"#;

fn mupqbaf(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the mupqbaf binary runs");
    let mut pipe = child.stdin.take().unwrap();
    pipe.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(pipe);
    child.wait_with_output().unwrap()
}

fn json(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(bytes)))
}

/// σ(r) = 50/101 and σ(not_r) = 51/101 (paper Example 1 after T3, T1); a few ulps for the JSON round
/// trip of the printed shortest representation.
fn assert_example_1(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out.stdout);
    assert_eq!(v["decision"]["selected"], "not_r");
    assert_eq!(v["decision"]["status"], "resolved");
    assert_eq!(v["decision"]["case"], "C.1");
    let r = v["strengths"]["r"].as_f64().unwrap();
    let nr = v["decision"]["strengths"]["not_r"].as_f64().unwrap();
    assert!((r - 50.0 / 101.0).abs() <= 1e-15, "{r}");
    assert!((nr - 51.0 / 101.0).abs() <= 1e-15, "{nr}");
    assert_eq!(v["strengths"]["T1"].as_f64(), Some(0.6));
    assert_eq!(
        (v["converged"].as_bool(), v["iterations"].as_u64()),
        (Some(true), Some(1))
    );
}

#[test]
fn evaluate_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("request.json");
    std::fs::write(&path, EXAMPLE_1).unwrap();
    let out = mupqbaf(&["evaluate", path.to_str().unwrap()], None);
    assert_example_1(&out);
    assert!(out.stderr.is_empty() || !String::from_utf8_lossy(&out.stderr).contains("\"status\""));
}

#[test]
fn evaluate_stdin() {
    assert_example_1(&mupqbaf(&["evaluate", "-"], Some(EXAMPLE_1)));
    // No FILE reads standard input as well.
    assert_example_1(&mupqbaf(&["evaluate"], Some(EXAMPLE_1)));
}

#[test]
fn evaluate_a_cyclic_general_qbaf() {
    // a (1.0) attacks itself: σ = 1/(1 + σ²), the real root of x³ + x − 1 = 0.
    let out = mupqbaf(
        &["evaluate", "-"],
        Some(
            r#"{"arguments":[{"id":"a","base_score":1}],"relations":[{"type":"attack","from":"a","to":"a"}]}"#,
        ),
    );
    assert_eq!(out.status.code(), Some(0));
    let v = json(&out.stdout);
    let x = v["strengths"]["a"].as_f64().unwrap();
    assert!((x - 0.682_327_803_828_019_3).abs() < 1e-9, "{x}");
    assert_eq!(v["converged"], true);
    assert!(v["iterations"].as_u64().unwrap() > 1);
    assert!(v.get("decision").is_none());
}

/// Exit 2, nothing on stdout, a problem document on stderr; returns it.
fn problem(out: &Output) -> Value {
    assert_eq!(
        out.status.code(),
        Some(2),
        "stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let p = json(&out.stderr);
    for key in ["type", "title", "status", "detail"] {
        assert!(p.get(key).is_some(), "problem without {key}: {p}");
    }
    p
}

#[test]
fn malformed_json_exits_2() {
    for body in [
        r#"{"arguments":[{"id":"a"}"#,
        "",
        "not json",
        r#"{"arguments": [}"#,
    ] {
        let p = problem(&mupqbaf(&["evaluate", "-"], Some(body)));
        assert_eq!(p["status"], 400, "{body:?}: {p}");
        assert!(
            p["type"].as_str().unwrap().ends_with("malformed-json"),
            "{p}"
        );
    }
    // Unfinished JSON whose first token already has the wrong type is still malformed (400), while
    // complete JSON of the wrong shape is an invalid value (422).
    let p = problem(&mupqbaf(&["evaluate", "-"], Some("[1, 2")));
    assert_eq!(p["status"], 400, "{p}");
    let p = problem(&mupqbaf(&["evaluate", "-"], Some("[1, 2]")));
    assert_eq!(p["status"], 422, "{p}");
}

#[test]
fn invalid_values_exit_2() {
    let cases = [
        (
            r#"{"arguments":[{"id":"a","base_score":3}]}"#,
            "arguments[0].base_score",
        ),
        (
            r#"{"arguments":[{"id":"a","base_score":-0.1}]}"#,
            "arguments[0].base_score",
        ),
        (r#"{"arguments":[{"id":"has space"}]}"#, "arguments[0].id"),
        (
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"attack","from":"a","to":"b"}]}"#,
            "relations[0].to",
        ),
        (
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"undercut","from":"a","to":"a"}]}"#,
            "relations[0].type",
        ),
        (
            r#"{"arguments":[{"id":"a"}],"semantics":"nope"}"#,
            "semantics",
        ),
        (r#"{"arguments":[{"id":"a"}],"options":[]}"#, "options"),
        (
            r#"{"arguments":[{"id":"a"}],"options":["a"],"preferences":{"u":{"a":"maybe"}}}"#,
            "preferences.u.a",
        ),
        (r#"{"arguments":[{"id":"a"}],"bogus":1}"#, ""),
    ];
    for (body, field) in cases {
        let p = problem(&mupqbaf(&["evaluate", "-"], Some(body)));
        assert_eq!(p["status"], 422, "{body}: {p}");
        if !field.is_empty() {
            assert_eq!(p["field"], field, "{body}: {p}");
        }
    }
    // A base score that is not a finite number cannot even be written in JSON: 1e999 overflows.
    let p = problem(&mupqbaf(
        &["evaluate", "-"],
        Some(r#"{"arguments":[{"id":"a","base_score":1e999}]}"#),
    ));
    assert!(p["status"] == 400 || p["status"] == 422, "{p}");
}

#[test]
fn invalid_structure_exits_2_naming_the_argument() {
    let p = problem(&mupqbaf(
        &["evaluate", "-"],
        Some(
            r#"{"arguments":[{"id":"r"},{"id":"X"}],"relations":[{"type":"attack","from":"r","to":"X"}],"options":["r"]}"#,
        ),
    ));
    assert_eq!(p["status"], 422);
    assert_eq!(p["argument"], "r");
    assert!(p["type"].as_str().unwrap().ends_with("invalid-structure"));
}

#[test]
fn missing_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("absent.json");
    let p = problem(&mupqbaf(&["evaluate", path.to_str().unwrap()], None));
    assert_eq!(p["status"], 400);
    // The detail names the file and what it should hold, not only the OS error.
    let detail = p["detail"].as_str().unwrap();
    assert!(detail.contains("absent.json"), "{detail}");
    assert!(
        detail.contains("expected a JSON body of POST /v1/evaluate"),
        "{detail}"
    );
    let p = problem(&mupqbaf(
        &["evaluate", "--format", "bag", path.to_str().unwrap()],
        None,
    ));
    let detail = p["detail"].as_str().unwrap();
    assert!(
        detail.contains("absent.json") && detail.contains("a .bag text"),
        "{detail}"
    );
    // A file that is there but not the format: the parse error names the file too.
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "not json").unwrap();
    let p = problem(&mupqbaf(&["evaluate", bad.to_str().unwrap()], None));
    let detail = p["detail"].as_str().unwrap();
    assert!(
        detail.starts_with(&format!("{:?}: ", bad.to_str().unwrap())),
        "{detail}"
    );
}

/// Paper Example 1 after T3 and T1, as Uncertainpy's `.bag` (the committed example).
const EXAMPLE_1_BAG: &str = include_str!("../examples/example1.bag");

#[test]
fn evaluate_a_bag_file_and_stdin() {
    let out = mupqbaf(
        &["evaluate", "--format", "bag", "examples/example1.bag"],
        None,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_file = json(&out.stdout);
    // A bag has no options: strengths only, those of the JSON example.
    assert!(from_file.get("decision").is_none());
    let r = from_file["strengths"]["r"].as_f64().unwrap();
    assert!((r - 50.0 / 101.0).abs() <= 1e-15, "{r}");
    let out = mupqbaf(&["evaluate", "--format", "bag", "-"], Some(EXAMPLE_1_BAG));
    assert_eq!(json(&out.stdout), from_file);

    let out = mupqbaf(
        &["evaluate", "--format", "bag", "--semantics", "df_quad", "-"],
        Some(EXAMPLE_1_BAG),
    );
    assert_eq!(json(&out.stdout)["semantics"], "df_quad");
    // --semantics is for bags; a JSON body names its own.
    let p = problem(&mupqbaf(
        &["evaluate", "--semantics", "df_quad", "-"],
        Some(EXAMPLE_1),
    ));
    assert_eq!(p["field"], "--semantics");
}

#[test]
fn a_broken_bag_exits_2_naming_line_and_column() {
    let p = problem(&mupqbaf(
        &["evaluate", "--format", "bag", "-"],
        Some("arg(a, 0.5).\nsup(a, b).\n"),
    ));
    assert_eq!(p["status"], 422);
    assert_eq!(
        (p["line"].as_u64(), p["column"].as_u64()),
        (Some(2), Some(8))
    );
    assert_eq!(p["field"], "relations[0].to");
}

#[test]
fn convert_writes_a_bag_and_reads_it_back() {
    let out = mupqbaf(
        &["convert", "--to", "bag", "examples/evaluate-example1.json"],
        None,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bag = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        bag, EXAMPLE_1_BAG,
        "the committed example is this conversion"
    );
    // What a bag cannot carry is named on stderr.
    assert!(String::from_utf8_lossy(&out.stderr).contains("labels"));

    let out = mupqbaf(&["convert", "--to", "json", "-"], Some(&bag));
    assert_eq!(out.status.code(), Some(0));
    let body = json(&out.stdout);
    assert_eq!(
        body["arguments"][0],
        serde_json::json!({"id": "r", "base_score": 0.5})
    );
    assert_eq!(body["relations"].as_array().unwrap().len(), 9);
    let again = mupqbaf(&["convert", "--to", "bag", "-"], Some(&body.to_string()));
    assert_eq!(String::from_utf8(again.stdout).unwrap(), bag);

    // An invalid JSON body is refused, not written as a bag that fails later.
    let p = problem(&mupqbaf(
        &["convert", "--to", "bag", "-"],
        Some(r#"{"arguments":[{"id":"a"}],"relations":[{"type":"attack","from":"a","to":"b"}]}"#),
    ));
    assert_eq!(p["field"], "relations[0].to");
}

/// An interaction body (`POST /v1/interactions`) is decided statelessly over the built-ins: the
/// paper's Example 1 after T3 and the speed feature, from one observation.
#[test]
fn evaluate_an_interaction_body() {
    let body = r#"{"features": {
        "repeat": {"framework": "frailty-repeat", "preferences":
            {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}},
        "speed": {"framework": "robot-speed", "preferences":
            {"caregiver": {"fast": "+"}, "care_recipient": {"very_slow": "+"}}}},
        "active": ["CG4", "CG5", "CR3", "CGS1", "CGS2", "CRS2", "T3"]}"#;
    let out = mupqbaf(&["evaluate", "-"], Some(body));
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out.stdout);
    assert_eq!(v["decisions"]["repeat"], "not_r");
    assert_eq!(v["decisions"]["speed"], "very_slow");
    let r = v["features"]["repeat"]["strengths"]["r"].as_f64().unwrap();
    assert!((r - 50.0 / 101.0).abs() <= 1e-15, "{r}");
    // An argument no built-in feature has: exit 2 with the field named.
    let out = mupqbaf(
        &["evaluate", "-"],
        Some(r#"{"features": {"speed": {"framework": "robot-speed"}}, "active": ["CG4"]}"#),
    );
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(problem(&out)["field"], "active[0]");
}

/// `evaluate --change BEFORE AFTER`: Example 1 without and with the observation; the change
/// explanation on stdout; a bad AFTER is a problem naming `after.…` with exit 2.
#[test]
fn evaluate_change_explains_two_files() {
    let dir = std::env::temp_dir().join(format!("mupqbaf-change-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The example of docs/GUIDE.md ("Why did the robot change its mind?") runs the committed files:
    // the one without the observation is the committed Example 1 less T3 and T1.
    let mut derived: Value =
        serde_json::from_str(include_str!("../examples/evaluate-example1.json")).unwrap();
    derived["arguments"]
        .as_array_mut()
        .unwrap()
        .retain(|a| a["id"] != "T3" && a["id"] != "T1");
    derived["relations"]
        .as_array_mut()
        .unwrap()
        .retain(|r| r["from"] != "T3" && r["from"] != "T1");
    let committed: Value =
        serde_json::from_str(include_str!("../examples/change-before.json")).unwrap();
    assert_eq!(committed, derived, "examples/change-before.json");
    let (b, a) = ("examples/change-before.json", dir.join("after.json"));
    let out = mupqbaf(
        &[
            "evaluate",
            "--change",
            "examples/change-before.json",
            "examples/evaluate-example1.json",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out.stdout);
    assert_eq!(v["before"]["selected"], "r");
    assert_eq!(v["after"]["selected"], "not_r");
    assert_eq!(v["counterfactual"], serde_json::json!([["T1"]]));
    std::fs::write(
        &a,
        r#"{"arguments": [{"id": "r", "base_score": 2}], "options": ["r"]}"#,
    )
    .unwrap();
    let out = mupqbaf(&["evaluate", "--change", b, a.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    let p = json(&out.stderr);
    assert!(
        p["field"]
            .as_str()
            .unwrap()
            .starts_with("after.arguments[0]"),
        "{p}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file of 1 MB or more is mapped rather than read (`cli::convert::Input`) and read in one pass
/// on two threads: it answers what the same body on standard input answers, byte for byte, and
/// a broken one gives the same problem.
#[test]
fn a_large_file_answers_what_standard_input_answers() {
    let n = 20_000;
    let arguments: Vec<String> = (0..n)
        .map(|i| {
            format!(
                r#"{{"id": "arg_{i}", "base_score": 0.{}, "label": "caf\u00e9 \"{i}\""}}"#,
                i % 10
            )
        })
        .collect();
    let relations: Vec<String> = (1..n)
        .map(|i| {
            let kind = if i % 3 == 0 { "support" } else { "attack" };
            format!(
                r#"{{"type": "{kind}", "from": "arg_{i}", "to": "arg_{}"}}"#,
                i / 2
            )
        })
        .collect();
    let body = format!(
        r#"{{"arguments": [{}], "relations": [{}], "semantics": "df_quad"}}"#,
        arguments.join(", "),
        relations.join(", ")
    );
    assert!(body.len() >= 1 << 20, "{}", body.len());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("large.json");
    let path_arg = path.to_str().unwrap();
    std::fs::write(&path, &body).unwrap();
    let file = mupqbaf(&["evaluate", path_arg], None);
    assert_eq!(
        file.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&file.stderr)
    );
    assert_eq!(file.stdout, mupqbaf(&["evaluate", "-"], Some(&body)).stdout);
    let strengths = json(&file.stdout)["strengths"].as_object().map(|s| s.len());
    assert_eq!(strengths, Some(n));

    let broken = body.replacen(r#""to": "arg_7""#, r#""to": "nowhere""#, 1);
    std::fs::write(&path, &broken).unwrap();
    let from_file = problem(&mupqbaf(&["evaluate", path_arg], None));
    let from_stdin = problem(&mupqbaf(&["evaluate", "-"], Some(&broken)));
    assert_eq!(from_file["status"], 422, "{from_file}");
    for key in ["type", "status", "field", "argument"] {
        assert_eq!(from_file[key], from_stdin[key], "{key}: {from_file}");
    }
}
