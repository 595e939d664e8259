//! `mupqbaf test FILE…`: runs framework test suites (`mupqbaf-suite/1`, `api::suite`) offline and
//! reports them in words, as JUnit XML for CI systems, or as JSON. Exit 0 when every case of every
//! suite passes, 1 when a case fails, 2 when a suite cannot be read (its problem document on
//! stderr; the other suites still run).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use serde::Serialize;

use mupqbaf::api::Problem;
use mupqbaf::api::suite;
use mupqbaf::app::suite::SuiteReport;
use mupqbaf::app::{RejectKind, Rejection};
use mupqbaf::picture::svg::escape as xml;

#[derive(Args, Debug)]
pub struct TestArgs {
    /// Suite files (`"format": "mupqbaf-suite/1"`; docs/GUIDE.md "Test suites").
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print JUnit XML (one `<testsuite>` per file) instead of the report in words.
    #[arg(long, conflicts_with = "json")]
    pub junit: bool,
    /// Print the reports as JSON instead.
    #[arg(long)]
    pub json: bool,
}

/// One suite file's report.
#[derive(Serialize)]
struct FileReport {
    file: String,
    name: Option<String>,
    #[serde(flatten)]
    report: SuiteReport,
}

pub fn run(args: &TestArgs) -> ExitCode {
    let mut reports = Vec::new();
    let mut unreadable = false;
    for path in &args.files {
        match load(path) {
            Ok(s) => reports.push(FileReport {
                file: path.display().to_string(),
                name: s.name.clone(),
                report: s.run(),
            }),
            Err(rejection) => {
                unreadable = true;
                let problem = Problem::from(&rejection);
                eprintln!(
                    "{}: {}",
                    path.display(),
                    serde_json::to_string_pretty(&problem).unwrap_or_else(|_| problem.to_string())
                );
            }
        }
    }
    let out = if args.junit {
        junit(&reports)
    } else if args.json {
        #[derive(Serialize)]
        struct Suites<'a> {
            suites: &'a [FileReport],
        }
        let suites = Suites { suites: &reports };
        format!(
            "{}\n",
            serde_json::to_string_pretty(&suites).unwrap_or_default()
        )
    } else {
        words(&reports)
    };
    print!("{out}");
    if unreadable {
        ExitCode::from(2)
    } else if reports.iter().all(|r| r.report.all_passed()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// A suite file parsed, framework files it names read beside it.
fn load(path: &Path) -> Result<suite::Suite, Rejection> {
    let unreadable = |what: &Path, e: std::io::Error| {
        Rejection::new(
            RejectKind::UnreadableInput,
            format!("cannot read {}: {e}", what.display()),
        )
    };
    let bytes = std::fs::read(path).map_err(|e| unreadable(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    suite::parse(&bytes, |name| {
        let p = dir.join(name);
        std::fs::read(&p).map_err(|e| unreadable(&p, e))
    })
}

/// The report in words: one line per case, each failure beneath it, then the counts and coverage.
fn words(reports: &[FileReport]) -> String {
    let mut out = String::new();
    for r in reports {
        let s = &r.report;
        let title = r.name.as_deref().unwrap_or(&r.file);
        let _ = writeln!(out, "{title} ({}, framework {})", r.file, s.framework);
        for c in &s.cases {
            let outcome = match (&c.observed.selected, c.observed.tied.is_empty()) {
                (Some(o), true) => format!("selected {o}"),
                (Some(o), false) => format!("tie of {}, {o} by policy", c.observed.tied.join(", ")),
                (None, _) => format!("tie of {}", c.observed.tied.join(", ")),
            };
            let mark = if c.passed { "ok  " } else { "FAIL" };
            let _ = writeln!(out, "  {mark} {} ({outcome})", c.name);
            for f in &c.failures {
                let _ = writeln!(out, "         {f}");
            }
        }
        let v = &s.coverage;
        let _ = writeln!(
            out,
            "  {} passed, {} failed; coverage {:.1}% ({} of {} arguments, {} of {} relations)",
            s.passed,
            s.failed,
            v.percent,
            v.arguments_exercised,
            v.arguments,
            v.relations_exercised,
            v.relations
        );
        if !v.unexercised_arguments.is_empty() {
            let _ = writeln!(
                out,
                "  never exercised arguments: {}",
                v.unexercised_arguments.join(", ")
            );
        }
        if !v.unexercised_relations.is_empty() {
            let list: Vec<String> = v
                .unexercised_relations
                .iter()
                .map(ToString::to_string)
                .collect();
            let _ = writeln!(out, "  never exercised relations: {}", list.join(", "));
        }
    }
    out
}

/// JUnit XML: a `<testsuites>` of one `<testsuite>` per file, one `<testcase>` per case with a
/// `<failure>` per failed case; the coverage as the suite's properties.
fn junit(reports: &[FileReport]) -> String {
    let tests: usize = reports.iter().map(|r| r.report.cases.len()).sum();
    let failures: usize = reports.iter().map(|r| r.report.failed).sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"mupqbaf test\" tests=\"{tests}\" failures=\"{failures}\">"
    );
    for r in reports {
        let s = &r.report;
        let name = r.name.as_deref().unwrap_or(&r.file);
        let _ = writeln!(
            out,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\">",
            xml(name),
            s.cases.len(),
            s.failed
        );
        let v = &s.coverage;
        let _ = writeln!(out, "    <properties>");
        for (key, value) in [
            ("file", r.file.clone()),
            ("framework", s.framework.clone()),
            ("coverage.percent", format!("{:.1}", v.percent)),
            (
                "coverage.unexercised_arguments",
                v.unexercised_arguments.join(", "),
            ),
            (
                "coverage.unexercised_relations",
                v.unexercised_relations
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
        ] {
            let _ = writeln!(
                out,
                "      <property name=\"{}\" value=\"{}\"/>",
                xml(key),
                xml(&value)
            );
        }
        let _ = writeln!(out, "    </properties>");
        for c in &s.cases {
            let open = format!(
                "    <testcase name=\"{}\" classname=\"{}\"",
                xml(&c.name),
                xml(name)
            );
            if c.passed {
                let _ = writeln!(out, "{open}/>");
            } else {
                let _ = writeln!(out, "{open}>");
                let _ = writeln!(
                    out,
                    "      <failure message=\"{}\" type=\"expectation\">{}</failure>",
                    xml(c.failures.first().map_or("", String::as_str)),
                    c.failures
                        .iter()
                        .map(|f| xml(f))
                        .collect::<Vec<_>>()
                        .join("\n")
                );
                let _ = writeln!(out, "    </testcase>");
            }
        }
        let _ = writeln!(out, "  </testsuite>");
    }
    out.push_str("</testsuites>\n");
    out
}
