//! The `mupqbaf` command line: thin wrappers around the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use mupqbaf::api::evaluate::{evaluate, evaluate_owned};
use mupqbaf::api::evaluate_body::parse_fast;
use mupqbaf::app::Rejection;

mod cli;

#[derive(Parser)]
#[command(
    name = "mupqbaf",
    version,
    about = "Multi-user preference decisions with quantitative bipolar argumentation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate a `/v1/evaluate` request body from FILE (or `-` / nothing for stdin) and print the
    /// response. A `POST /v1/interactions` body (one with `features`) is decided statelessly over
    /// the built-in frameworks: every feature's decision at once.
    Evaluate {
        /// Request file; `-` or absent reads standard input.
        file: Option<String>,
        /// Input format: `json` (a `/v1/evaluate` body) or `bag` (Uncertainpy's `.bag` text).
        #[arg(long, value_enum, default_value = "json")]
        format: cli::convert::Format,
        /// Gradual semantics of a `.bag` input (a JSON body names its own; default quadratic_energy).
        #[arg(long)]
        semantics: Option<mupqbaf::qbaf::SemanticsKind>,
        /// Explain the change between two request files instead (`POST /v1/evaluate/change`):
        /// both decisions and the minimal sufficient, counterfactual and necessary sets.
        #[arg(long, num_args = 2, value_names = ["BEFORE", "AFTER"], conflicts_with = "file")]
        change: Option<Vec<String>>,
        #[command(flatten)]
        unknowns: cli::unknowns::UnknownArgs,
    },
    /// Convert a QBAF between a `/v1/evaluate` JSON body and Uncertainpy's `.bag` text format.
    Convert(cli::convert::ConvertArgs),
    /// Sensitivity analysis: every activation pattern of the free arguments, or a base-score sweep.
    Analyze(cli::analyze::AnalyzeArgs),
    /// Run framework test suites (`mupqbaf-suite/1` files): exit 0 when every case passes, 1 on a
    /// failure, 2 when a suite cannot be read.
    Test(cli::test::TestArgs),
    /// What a framework revision would change: every pattern of the observations and, with
    /// `--database`, the stored sessions whose decision would change (exit 2 on a problem).
    Impact(cli::impact::ImpactArgs),
    /// Move a framework's stored sessions from one revision onto another, in batches, each as an
    /// audited event (exit 1 when some could not be carried, 2 on a problem).
    Migrate(cli::migrate::MigrateArgs),
    /// Run the REST service (embedded SQLite; see `--help` for the flags and their env vars).
    Serve(mupqbaf::http::cli::ServeArgs),
    /// Print the OpenAPI document (the committed `openapi/openapi.json` is its output).
    Openapi,
    /// Exit 0 when the server at MUPQBAF_LISTEN answers GET /healthz with 200 (Docker HEALTHCHECK).
    Healthcheck {
        #[arg(long, env = "MUPQBAF_LISTEN", default_value = "127.0.0.1:8080")]
        listen: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Evaluate {
            change: Some(files),
            format,
            semantics,
            ..
        } => run_change(&files, format, semantics),
        Command::Evaluate {
            file,
            format,
            semantics,
            change: None,
            unknowns,
        } => run_evaluate(file.as_deref(), format, semantics, &unknowns),
        Command::Convert(args) => cli::convert::run(&args),
        Command::Analyze(args) => cli::analyze::run(args),
        Command::Test(args) => cli::test::run(&args),
        Command::Impact(args) => run_impact(&args),
        Command::Migrate(args) => run_migrate(&args),
        Command::Serve(args) => mupqbaf::http::cli::serve(&args),
        Command::Openapi => {
            print!("{}", mupqbaf::http::openapi_json());
            ExitCode::SUCCESS
        }
        Command::Healthcheck { listen } => mupqbaf::http::cli::healthcheck(&listen),
    }
}

/// `impact`: offline over two files, or over a database's sessions.
fn run_impact(args: &cli::impact::ImpactArgs) -> ExitCode {
    let Some(database) = &args.database else {
        return cli::finish(cli::impact::offline(args));
    };
    cli::finish(with_store(database, |app| async move {
        cli::impact::with_database(args, &app).await
    }))
}

/// `migrate`: batches over a database's sessions; exit 1 when some could not move.
fn run_migrate(args: &cli::migrate::MigrateArgs) -> ExitCode {
    let result = with_store(&args.database, |app| async move {
        cli::migrate::run(args, &app).await
    });
    match result {
        Ok((report, all)) => {
            print!("{report}");
            if all {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(r) => cli::finish(Err(r)),
    }
}

/// Runs `job` on the service over the database at `database` (opened here: the CLI modules do
/// not reach the store).
fn with_store<T, F>(
    database: &std::path::Path,
    job: impl FnOnce(mupqbaf::app::Service) -> F,
) -> Result<T, Rejection>
where
    F: std::future::Future<Output = Result<T, Rejection>>,
{
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| {
            Rejection::new(
                mupqbaf::app::RejectKind::UnreadableInput,
                format!("cannot start the runtime: {e}"),
            )
        })?;
    runtime.block_on(async {
        let settings = mupqbaf::store::PgSettings {
            pool_size: 2,
            ..Default::default()
        };
        let store = mupqbaf::store::open(database, &settings)
            .await
            .map_err(|e| {
                Rejection::new(
                    mupqbaf::app::RejectKind::UnreadableInput,
                    format!("cannot open {}: {e}", database.display()),
                )
                .with_field("--database")
            })?;
        job(mupqbaf::app::Service::new(store, 0)).await
    })
}

/// A stateless interaction answer: every feature's decision from its built-in framework.
fn run_interaction(body: &[u8]) -> Result<String, Rejection> {
    use mupqbaf::api::interaction::{CreateInteraction, evaluate_interaction};
    let req: CreateInteraction = mupqbaf::api::strict::parse_body(body)?;
    let answer = evaluate_interaction(&req)?;
    Ok(pretty(&answer))
}

/// Reads one request (a file, or stdin for `-` / nothing) in `format`, with `--semantics` for
/// `.bag` input.
fn read(
    file: Option<&str>,
    format: cli::convert::Format,
    semantics: Option<mupqbaf::qbaf::SemanticsKind>,
) -> Result<mupqbaf::api::evaluate::EvaluateRequest, Rejection> {
    cli::convert::read_input(file, format).and_then(|b| request(file, &b, format, semantics))
}

/// One request body in `format` read from `file`, with `--semantics` for `.bag` input.
fn request(
    file: Option<&str>,
    body: &[u8],
    format: cli::convert::Format,
    semantics: Option<mupqbaf::qbaf::SemanticsKind>,
) -> Result<mupqbaf::api::evaluate::EvaluateRequest, Rejection> {
    let mut req = cli::convert::read_request(body, format)
        .map_err(|p| cli::convert::in_input(file, format, p))?;
    if semantics.is_some() {
        if format == cli::convert::Format::Json {
            return Err(Rejection::invalid(
                "--semantics",
                "--semantics is for --format bag; a JSON body names its `semantics`",
            ));
        }
        req.semantics = semantics;
    }
    Ok(req)
}

fn pretty<T: serde::Serialize>(value: &T) -> String {
    format!(
        "{}\n",
        serde_json::to_string_pretty(value).unwrap_or_default()
    )
}

/// Prints the response (exit 0) or the problem document on stderr (exit 2).
fn run_evaluate(
    file: Option<&str>,
    format: cli::convert::Format,
    semantics: Option<mupqbaf::qbaf::SemanticsKind>,
    unknowns: &cli::unknowns::UnknownArgs,
) -> ExitCode {
    let input = cli::convert::read_input(file, format);
    // The one-pass read of a JSON body; anything it does not accept is read again below, the
    // usual way, which names the problem (an interaction body among them: it has `features`).
    let fast = match (&input, format, semantics) {
        (Ok(body), cli::convert::Format::Json, None) => parse_fast(body),
        _ => None,
    };
    if let Some((framework, rest)) = fast {
        // Nothing borrows the body any more: its memory goes before the evaluation's comes.
        drop(input);
        let result = unknowns
            .apply(rest)
            .and_then(|rest| rest.finish(framework))
            .and_then(evaluate_owned);
        return match result {
            Ok(response) => {
                let code = print_json(&response);
                // The process ends next: freeing a large response's ids one by one (10^6 of
                // them) costs more than the system taking back its pages at exit.
                std::mem::forget(response);
                code
            }
            Err(rejection) => cli::finish(Err(rejection)),
        };
    }
    if format == cli::convert::Format::Json
        && let Ok(body) = &input
        && cli::is_interaction(body)
    {
        return cli::finish(run_interaction(body));
    }
    let result = input
        .and_then(|b| request(file, &b, format, semantics))
        .and_then(|req| unknowns.apply(req))
        .and_then(|req| evaluate(&req))
        .map(|resp| pretty(&resp));
    cli::finish(result)
}

/// `value` as [`pretty`] prints it, written through a buffer instead of built as one string.
fn print_json<T: serde::Serialize>(value: &T) -> ExitCode {
    use std::io::Write;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let written = serde_json::to_writer_pretty(&mut out, value)
        .map_err(std::io::Error::from)
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cannot write the response: {e}");
            ExitCode::from(1)
        }
    }
}

/// `evaluate --change BEFORE AFTER`: the change explanation (exit 0) or the problem document on
/// stderr (exit 2); a problem in AFTER names `after.…`.
fn run_change(
    files: &[String],
    format: cli::convert::Format,
    semantics: Option<mupqbaf::qbaf::SemanticsKind>,
) -> ExitCode {
    let side = |i: usize, name: &str| {
        read(files.get(i).map(String::as_str), format, semantics).map_err(|p| {
            let field = format!("{name}.{}", p.field.clone().unwrap_or_default());
            p.with_field(field.trim_end_matches('.').to_string())
        })
    };
    let result = side(0, "before")
        .and_then(|before| Ok((before, side(1, "after")?)))
        .and_then(|(before, after)| {
            mupqbaf::api::change::evaluate_change(&mupqbaf::api::change::ChangeRequest {
                before,
                after,
            })
        })
        .map(|view| pretty(&view));
    cli::finish(result)
}
