//! `mupqbaf test FILE…` as CI runs it (issue 24): the frailty suite of the paper's examples passes
//! and reports its coverage; a wrong case fails with exit 1 and a JUnit `<failure>` naming it; an
//! unreadable suite exits 2 with its problem document on stderr.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{Value, json};

const FRAILTY_SUITE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/examples/suites/frailty-repeat.json"
);

fn mupqbaf_test(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .arg("test")
        .args(args)
        .output()
        .expect("the mupqbaf binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The frailty suite with its second case (Example 1 after T3) expecting the wrong option.
fn one_wrong_case(dir: &Path) -> PathBuf {
    let mut suite: Value =
        serde_json::from_str(&std::fs::read_to_string(FRAILTY_SUITE).unwrap()).unwrap();
    suite["cases"][1]["expect"]["selected"] = json!("r");
    let path = dir.join("wrong.json");
    std::fs::write(&path, suite.to_string()).unwrap();
    path
}

#[test]
fn the_frailty_suite_passes_and_reports_its_coverage() {
    let out = mupqbaf_test(&[FRAILTY_SUITE]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains(
            "15 passed, 0 failed; coverage 100.0% (21 of 21 arguments, 30 of 30 relations)"
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "  ok   Example 2 at the balance point: CG1 = CR2 = 0.7 ties (tie of r, not_r)"
        ),
        "{stdout}"
    );
    assert!(!stdout.contains("FAIL"), "{stdout}");

    let out = mupqbaf_test(&["--json", FRAILTY_SUITE]);
    assert_eq!(out.status.code(), Some(0));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let suite = &report["suites"][0];
    assert_eq!(suite["framework"], "frailty-repeat");
    assert_eq!(
        (suite["passed"].as_u64(), suite["failed"].as_u64()),
        (Some(15), Some(0))
    );
    assert_eq!(suite["coverage"]["percent"], 100.0);
    assert_eq!(suite["coverage"]["unexercised_relations"], json!([]));
    let example_1 = &suite["cases"][1]["observed"];
    assert_eq!(example_1["selected"], "not_r");
    // T1 attacks r and supports not_r with effects equal up to rounding: either is the most
    // influential (the suite's expectation names one and holds for both).
    let strongest = &example_1["most_influential_relation"];
    assert!(
        [
            json!({"from": "T1", "to": "not_r"}),
            json!({"from": "T1", "to": "r"})
        ]
        .contains(strongest),
        "{strongest}"
    );
}

#[test]
fn a_wrong_case_fails_with_exit_1_and_a_junit_failure_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let wrong = one_wrong_case(dir.path());
    let wrong = wrong.to_str().unwrap();

    let out = mupqbaf_test(&[wrong]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(
            "  FAIL Example 1: lost balance (T3) brings in the risk of falling (T1) (selected not_r)\n         selected: expected r, got not_r\n"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("14 passed, 1 failed"), "{stdout}");

    let out = mupqbaf_test(&["--junit", FRAILTY_SUITE, wrong]);
    assert_eq!(out.status.code(), Some(1));
    let xml = text(&out.stdout);
    let doc = roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{e}: {xml}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    assert_eq!(root.attribute("tests"), Some("30"));
    assert_eq!(root.attribute("failures"), Some("1"));
    let failed: Vec<(&str, &str)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("failure"))
        .map(|f| {
            let case = f.parent_element().unwrap();
            let suite = case.parent_element().unwrap();
            (
                case.attribute("name").unwrap(),
                suite.attribute("failures").unwrap(),
            )
        })
        .collect();
    assert_eq!(
        failed,
        [(
            "Example 1: lost balance (T3) brings in the risk of falling (T1)",
            "1"
        )]
    );
    let failure = doc
        .descendants()
        .find(|n| n.has_tag_name("failure"))
        .unwrap();
    assert_eq!(
        failure.attribute("message"),
        Some("selected: expected r, got not_r")
    );
    let suites: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testsuite"))
        .map(|s| s.attribute("failures").unwrap())
        .collect();
    assert_eq!(suites, ["0", "1"]);
}

#[test]
fn an_unreadable_suite_exits_2_with_its_problem() {
    let dir = tempfile::tempdir().unwrap();
    let typo = dir.path().join("typo.json");
    std::fs::write(
        &typo,
        json!({"format": "mupqbaf-suite/1", "framework": "frailty-repeat",
               "cases": [{"name": "a", "expect": {"stauts": "tie"}}]})
        .to_string(),
    )
    .unwrap();
    let missing = dir.path().join("missing.json");
    for (file, field) in [(&typo, Some("cases[0].expect.stauts")), (&missing, None)] {
        // Beside a passing suite: that one is still reported, the exit is still 2.
        let out = mupqbaf_test(&[FRAILTY_SUITE, file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
        assert!(text(&out.stdout).contains("15 passed, 0 failed"));
        let stderr = text(&out.stderr);
        let problem: Value = serde_json::from_str(
            stderr
                .split_once(": ")
                .map(|(_, p)| p)
                .unwrap_or_else(|| panic!("{stderr}")),
        )
        .unwrap_or_else(|e| panic!("{e}: {stderr}"));
        assert_eq!(problem["field"].as_str(), field, "{stderr}");
        if field.is_some() {
            assert!(
                problem["detail"]
                    .as_str()
                    .unwrap()
                    .starts_with("case \"a\": ")
            );
        }
    }
}

#[test]
fn a_framework_file_beside_the_suite_with_partial_coverage() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/templates/robot-speed.json"),
        dir.path().join("speed.json"),
    )
    .unwrap();
    let suite = dir.path().join("speed-suite.json");
    // CGS1 supports fast and attacks very_slow; nobody states a preference (NC.1 over all).
    std::fs::write(
        &suite,
        json!({"format": "mupqbaf-suite/1", "framework": "speed.json",
               "cases": [{"name": "caregiver in a hurry", "active": ["CGS1"],
                          "expect": {"selected": "fast",
                                     "most_influential": {"argument": "CGS1"}}}]})
        .to_string(),
    )
    .unwrap();
    let out = mupqbaf_test(&[suite.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    // CGS1 and its two relations, of robot-speed's 10 arguments and 14 relations: 3 of 24.
    assert!(
        stdout.contains("coverage 12.5% (1 of 10 arguments, 2 of 14 relations)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("never exercised arguments: T1, T2, T3, T4, T5, T9, CGS2, CRS1, CRS2\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("never exercised relations: T1 -> fast, T1 -> very_slow, "),
        "{stdout}"
    );
    assert!(!stdout.contains("CGS1 -> "), "{stdout}");
}
