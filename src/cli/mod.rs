//! Subcommand implementations of the `mupqbaf` binary that are more than a few lines.

use std::process::ExitCode;

use mupqbaf::api::Problem;

pub mod analyze;
pub mod convert;
pub mod unknowns;

/// The commands' shared ending: output on stdout and exit 0, or the problem document on stderr and
/// exit 2 (API.md, "Command line").
pub fn finish(result: Result<String, Problem>) -> ExitCode {
    match result {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(problem) => {
            eprintln!(
                "{}",
                serde_json::to_string_pretty(&problem).unwrap_or_else(|_| problem.to_string())
            );
            ExitCode::from(2)
        }
    }
}
