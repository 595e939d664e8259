//! Subcommand implementations of the `mupqbaf` binary that are more than a few lines.

use std::process::ExitCode;

use mupqbaf::api::Problem;
use mupqbaf::app::Rejection;

pub mod analyze;
pub mod convert;
pub mod impact;
pub mod migrate;
pub mod test;
pub mod unknowns;

/// Whether a JSON body is an interaction (it has `features`), read without building the document:
/// a body of 10^6 arguments as a `serde_json::Value` takes more memory than its evaluation.
pub fn is_interaction(body: &[u8]) -> bool {
    #[derive(serde::Deserialize)]
    struct Probe {
        // Present at all, `null` included, as `Value::get` would say.
        #[serde(default, deserialize_with = "present")]
        features: bool,
    }
    fn present<'de, D: serde::Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
        serde::de::IgnoredAny::deserialize(d).map(|_| true)
    }
    use serde::Deserialize;
    body.trim_ascii_start().starts_with(b"{")
        && serde_json::from_slice::<Probe>(body).is_ok_and(|p| p.features)
}

/// The commands' shared ending: output on stdout and exit 0, or the problem document on stderr and
/// exit 2 (API.md, "Command line").
pub fn finish(result: Result<String, Rejection>) -> ExitCode {
    match result {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(rejection) => {
            let problem = Problem::from(&rejection);
            eprintln!(
                "{}",
                serde_json::to_string_pretty(&problem).unwrap_or_else(|_| problem.to_string())
            );
            ExitCode::from(2)
        }
    }
}
