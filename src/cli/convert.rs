//! `mupqbaf convert`, and the input side of `mupqbaf evaluate --format`: a QBAF as a
//! `/v1/evaluate` JSON body or as Uncertainpy's `.bag` text.

use std::io::Read;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use mupqbaf::api::bag;
use mupqbaf::api::evaluate::EvaluateRequest;
use mupqbaf::api::strict::parse_body;
use mupqbaf::app::{RejectKind, Rejection};

/// A QBAF's text format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A `/v1/evaluate` request body.
    Json,
    /// Uncertainpy's `.bag`: `arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line.
    Bag,
}

#[derive(Args)]
pub struct ConvertArgs {
    /// The format to write; the input is the other one.
    #[arg(long, value_enum)]
    to: Format,
    /// Input file; `-` or absent reads standard input.
    file: Option<String>,
}

impl Format {
    /// What an input in this format must hold, for error messages.
    fn expected(self) -> &'static str {
        match self {
            Format::Json => "a JSON body of POST /v1/evaluate",
            Format::Bag => "a .bag text (arg(a, 0.5). att(a, b). sup(a, b).)",
        }
    }
}

/// Where the input comes from, as an error message names it.
fn source(file: Option<&str>) -> String {
    match file {
        None | Some("-") => "standard input".to_string(),
        Some(path) => format!("{path:?}"),
    }
}

/// Reads FILE, or standard input for `-` or none, holding `format`. An error names the file and
/// what it should hold: a bare "No such file or directory" does not say which file was meant.
pub fn read_input(file: Option<&str>, format: Format) -> Result<Input, Rejection> {
    let body = match file {
        None | Some("-") => {
            let mut buf = Vec::new();
            std::io::stdin()
                .read_to_end(&mut buf)
                .map(|_| Input::Read(buf))
        }
        Some(path) => read_file(path),
    };
    body.map_err(|e| {
        Rejection::new(
            RejectKind::UnreadableInput,
            format!(
                "cannot read {}: {e}; expected {}",
                source(file),
                format.expected()
            ),
        )
    })
}

/// An input's bytes: read into memory, or a large regular file mapped.
pub enum Input {
    Read(Vec<u8>),
    Mapped(memmap2::Mmap),
}

impl std::ops::Deref for Input {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            Input::Read(bytes) => bytes,
            Input::Mapped(map) => map,
        }
    }
}

/// From this size a regular file is mapped instead of read: copying 86 MB into fresh memory
/// (10^6 arguments) costs about 0.1 s of page faults and copying, a tenth of the command.
const MAP_BYTES: u64 = 1 << 20;

fn read_file(path: &str) -> std::io::Result<Input> {
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if meta.is_file() && meta.len() >= MAP_BYTES {
        // SAFETY: the map is only read, and the bytes are taken to stay as they are while the
        // command runs: a file truncated meanwhile would end it with SIGBUS, one rewritten in
        // place would change the text under the parse. This is the command line's own input
        // file, which the user does not edit while it is read; the service never maps anything.
        let map = unsafe { memmap2::MmapOptions::new().populate().map(&file) };
        // A file system that cannot map reads like any other.
        if let Ok(map) = map {
            return Ok(Input::Mapped(map));
        }
    }
    let mut buf = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    (&file).read_to_end(&mut buf)?;
    Ok(Input::Read(buf))
}

/// The `/v1/evaluate` body an input holds.
pub fn read_request(body: &[u8], format: Format) -> Result<EvaluateRequest, Rejection> {
    match format {
        Format::Json => parse_body(body),
        Format::Bag => bag::parse_bytes(body),
    }
}

/// `problem` of the input read from `file`, its detail naming that file and what it should hold.
pub fn in_input(file: Option<&str>, format: Format, mut problem: Rejection) -> Rejection {
    problem.detail = format!(
        "{}: {} (expected {})",
        source(file),
        problem.detail,
        format.expected()
    );
    problem
}

/// `--to bag` validates the JSON body's QBAF first (the bag of an invalid QBAF would only fail
/// later) and drops what a bag cannot carry; `--to json` prints the body `POST /v1/evaluate`
/// would evaluate for the bag.
pub fn run(args: &ConvertArgs) -> ExitCode {
    let from = match args.to {
        Format::Bag => Format::Json,
        Format::Json => Format::Bag,
    };
    let file = args.file.as_deref();
    let result = read_input(file, from)
        .and_then(|b| read_request(&b, from).map_err(|p| in_input(file, from, p)))
        .and_then(|req| match args.to {
            Format::Bag => {
                req.parse()?;
                let dropped = dropped(&req);
                if !dropped.is_empty() {
                    eprintln!("note: a .bag cannot carry {}; left out", dropped.join(", "));
                }
                Ok(bag::write(&req))
            }
            Format::Json => Ok(serde_json::to_string_pretty(&req).unwrap_or_default() + "\n"),
        });
    super::finish(result)
}

/// The fields of a JSON body that have no place in a bag.
fn dropped(req: &EvaluateRequest) -> Vec<&'static str> {
    let a = &req.arguments;
    [
        ("labels", a.iter().any(|a| a.label.is_some())),
        ("owners", a.iter().any(|a| a.owner.is_some())),
        ("descriptions", a.iter().any(|a| a.description.is_some())),
        ("activation", a.iter().any(|a| a.activation.is_some())),
        ("semantics", req.semantics.is_some()),
        ("options", req.options.is_some()),
        ("preferences", req.preferences.is_some()),
        ("tie_policy", req.tie_policy.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, present)| present.then_some(name))
    .collect()
}
