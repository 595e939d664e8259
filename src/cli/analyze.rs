//! `mupqbaf analyze combinations|sweep`: the sensitivity analysis (SPEC §7) of a framework state
//! given on the command line, printed as a table or as the service's JSON, optionally plotted.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use mupqbaf::analysis::Progress;
use std::collections::BTreeMap;

use mupqbaf::api::analysis::{
    AnalysisLimits, CombinationsRequest, CombinationsResponse, Difference, SweepRequest, TIE,
    combinations_with_progress, sweep_with_progress,
};
use mupqbaf::api::dto::Preferences;
use mupqbaf::api::framework::{FrameworkSpec, builtin_frameworks};
use mupqbaf::api::session::CreateSession;
use mupqbaf::api::strict::parse_body;
use mupqbaf::app::{RejectKind, Rejection};
use mupqbaf::mup::{MupFramework, State, TiePolicy};
use mupqbaf::qbaf::SemanticsKind;

#[derive(Args)]
pub struct AnalyzeArgs {
    #[command(subcommand)]
    pub command: AnalyzeCommand,
}

#[derive(Subcommand)]
pub enum AnalyzeCommand {
    /// Evaluate every activation pattern of the free arguments and count the decisions.
    Combinations(CommonArgs),
    /// Repeat the combination analysis over a grid of one argument's base score.
    Sweep(SweepArgs),
}

/// The framework, the state to analyse and the combination fields.
#[derive(Args)]
pub struct CommonArgs {
    /// A built-in framework id (`frailty-repeat`) or a framework JSON file (a POST /v1/frameworks body).
    #[arg(long)]
    framework: String,
    /// Preferences as JSON (`{"caregiver": {"r": "-"}}`) or a file holding it.
    #[arg(long)]
    preferences: Option<String>,
    /// Explicitly active arguments outside --vary (comma-separated).
    #[arg(long, value_delimiter = ',')]
    active: Vec<String>,
    /// Base score override, `ID=X` (repeatable).
    #[arg(long = "base-score", value_name = "ID=X")]
    base_score: Vec<String>,
    /// Free arguments to enumerate (comma-separated; default: every free argument with a path to
    /// an option).
    #[arg(long, value_delimiter = ',')]
    vary: Option<Vec<String>>,
    /// Arguments taken out of the framework first (comma-separated).
    #[arg(long, value_delimiter = ',')]
    remove: Vec<String>,
    /// Also report the patterns where each of these is active (comma-separated).
    #[arg(long = "condition-on", value_delimiter = ',')]
    condition_on: Vec<String>,
    /// Gradual semantics (default: the framework's).
    #[arg(long)]
    semantics: Option<SemanticsKind>,
    /// Tie policy (default: the framework's); ties are counted as ties whatever it is.
    #[arg(long = "tie-policy")]
    tie_policy: Option<TiePolicy>,
    /// Print the service's JSON response instead of a table.
    #[arg(long)]
    json: bool,
    /// Draw the result as SVG: per group (all patterns, each condition active and inactive) the
    /// band mean ± std of σ(o₁) − σ(o₂) and the stacked outcome percentages; a sweep draws them
    /// against the swept base score.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// The argument whose base score is swept.
    #[arg(long)]
    argument: String,
    #[arg(long, default_value_t = 0.0)]
    from: f64,
    #[arg(long, default_value_t = 1.0)]
    to: f64,
    #[arg(long, default_value_t = 0.05)]
    step: f64,
}

/// Runs the subcommand: output on stdout and exit 0, or the problem document on stderr and exit 2.
pub fn run(args: AnalyzeArgs) -> ExitCode {
    let result = match args.command {
        AnalyzeCommand::Combinations(c) => run_combinations(&c),
        AnalyzeCommand::Sweep(s) => run_sweep(&s),
    };
    super::finish(result)
}

fn run_combinations(c: &CommonArgs) -> Result<String, Rejection> {
    let (framework, state) = load(c)?;
    let req = CombinationsRequest {
        vary: c.vary.clone(),
        remove: Some(c.remove.clone()),
        condition_on: Some(c.condition_on.clone()),
    };
    let bar = Bar::new();
    let r = combinations_with_progress(&framework, &state, &req, &AnalysisLimits::default(), &bar);
    bar.finish();
    let r = r?;
    if let Some(path) = &c.plot {
        write_plot(
            path,
            mupqbaf::analysis::plot::render_combinations_svg(&r.plot(&framework)),
        )?;
    }
    if c.json {
        return Ok(json(&r));
    }
    let keys = outcome_keys(&framework);
    let mut out = header(&r, state.semantics);
    out.push_str(&table_head("", &keys));
    out.push_str(&row(
        "all patterns",
        r.patterns,
        &r.percent,
        r.difference,
        &keys,
    ));
    for (id, s) in &r.conditions {
        out.push_str(&row(
            &format!("{id} active"),
            s.patterns,
            &s.percent,
            s.difference,
            &keys,
        ));
    }
    Ok(out)
}

fn run_sweep(s: &SweepArgs) -> Result<String, Rejection> {
    let c = &s.common;
    let (framework, state) = load(c)?;
    let req = SweepRequest {
        argument: s.argument.clone(),
        from: s.from,
        to: s.to,
        step: s.step,
        vary: c.vary.clone(),
        remove: Some(c.remove.clone()),
        condition_on: Some(c.condition_on.clone()),
    };
    let bar = Bar::new();
    let r = sweep_with_progress(&framework, &state, &req, &AnalysisLimits::default(), &bar);
    bar.finish();
    let r = r?;
    if let Some(path) = &c.plot {
        write_plot(
            path,
            mupqbaf::analysis::plot::render_svg(&r.plot(&framework)),
        )?;
    }
    if c.json {
        return Ok(json(&r));
    }
    let keys = outcome_keys(&framework);
    let mut out = match r.points.first() {
        Some(p) => header(&p.result, state.semantics),
        None => String::new(),
    };
    let groups = std::iter::once(None).chain(
        r.points
            .first()
            .into_iter()
            .flat_map(|p| p.result.conditions.keys().map(Some)),
    );
    for group in groups {
        let title = match group {
            None => "all patterns".to_string(),
            Some(id) => format!("{id} active"),
        };
        out.push_str(&format!("\n{title}\n"));
        out.push_str(&table_head(&format!("τ({})", r.argument), &keys));
        for p in &r.points {
            let label = format!("{:.4}", p.base_score);
            let line = match group {
                None => row(
                    &label,
                    p.result.patterns,
                    &p.result.percent,
                    p.result.difference,
                    &keys,
                ),
                Some(id) => match p.result.conditions.get(id) {
                    Some(s) => row(&label, s.patterns, &s.percent, s.difference, &keys),
                    None => continue,
                },
            };
            out.push_str(&line);
        }
    }
    Ok(out)
}

/// Writes a drawn plot to `path`.
fn write_plot(path: &std::path::Path, svg: Result<String, String>) -> Result<(), Rejection> {
    let svg = svg.map_err(|e| Rejection::new(RejectKind::PlotFailed, e))?;
    std::fs::write(path, svg).map_err(|e| {
        Rejection::new(
            RejectKind::UnwritableOutput,
            format!("{}: {e}", path.display()),
        )
    })
}

fn json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .unwrap_or_default()
}

/// The framework (built-in id or file) and the state the flags describe.
fn load(c: &CommonArgs) -> Result<(MupFramework, State), Rejection> {
    let spec = match builtin_frameworks()
        .into_iter()
        .find(|f| f.id == c.framework)
    {
        Some(spec) => spec,
        None => {
            let bytes = std::fs::read(&c.framework).map_err(|e| {
                Rejection::invalid(
                    "framework",
                    format!(
                        "{:?} is neither a built-in framework id nor a readable file: {e}",
                        c.framework
                    ),
                )
            })?;
            parse_body::<FrameworkSpec>(&bytes)?
        }
    };
    let template = spec.template()?;
    let mut base_scores = BTreeMap::new();
    for setting in &c.base_score {
        let field = "base-score";
        let (id, value) = setting.split_once('=').ok_or_else(|| {
            Rejection::invalid(field, format!("{setting:?} is not of the form ID=X"))
        })?;
        let score = value.trim().parse::<f64>().map_err(|e| {
            Rejection::invalid(field, format!("{id}: {e}")).with_argument(id.trim())
        })?;
        base_scores.insert(id.trim().to_string(), score);
    }
    let preferences = match &c.preferences {
        None => None,
        Some(text) => {
            let bytes = if text.trim_start().starts_with('{') {
                text.as_bytes().to_vec()
            } else {
                std::fs::read(text).map_err(|e| {
                    Rejection::invalid("preferences", format!("cannot read {text:?}: {e}"))
                })?
            };
            Some(parse_body::<Preferences>(&bytes)?)
        }
    };
    // The state is built as the service builds a new session, with the same checks.
    let create = CreateSession {
        framework: template.id().to_string(),
        preferences,
        active: Some(c.active.clone()),
        base_scores: Some(base_scores),
        semantics: c.semantics,
        tie_policy: c.tie_policy.clone(),
        ..CreateSession::default()
    };
    let session = create.resolve(&template).map_err(|mut p| {
        // Name the flag rather than the session field it fills.
        let flag = match p.field.as_deref() {
            Some(f) if f.starts_with("base_scores") => Some("base-score"),
            Some(f) if f.starts_with("active") => Some("active"),
            Some("tie_policy") => Some("tie-policy"),
            _ => None,
        };
        if let Some(flag) = flag {
            p.field = Some(flag.to_string());
        }
        p
    })?;
    let state = session.next.state().clone();
    Ok((session.next.framework().clone(), state))
}

fn outcome_keys(framework: &MupFramework) -> Vec<String> {
    framework
        .option_ids()
        .into_iter()
        .chain([TIE])
        .map(str::to_string)
        .collect()
}

fn header(r: &CombinationsResponse, semantics: SemanticsKind) -> String {
    let list = |v: &[String]| {
        if v.is_empty() {
            "(none)".to_string()
        } else {
            v.join(", ")
        }
    };
    format!(
        "{} patterns of {} free arguments ({semantics})\nvaried:  {}\nignored: {}\n\n",
        r.patterns,
        r.varied.len(),
        list(&r.varied),
        list(&r.ignored)
    )
}

fn table_head(first: &str, keys: &[String]) -> String {
    let mut s = format!("{first:<16} {:>10}", "patterns");
    for k in keys {
        s.push_str(&format!(" {:>9}", format!("{k} %")));
    }
    s.push_str(&format!(" {:>11} {:>10}\n", "mean diff", "std diff"));
    s
}

fn row(
    label: &str,
    patterns: u64,
    percent: &std::collections::BTreeMap<String, f64>,
    difference: Option<Difference>,
    keys: &[String],
) -> String {
    let mut s = format!("{label:<16} {patterns:>10}");
    for k in keys {
        s.push_str(&format!(" {:>9.2}", percent.get(k).copied().unwrap_or(0.0)));
    }
    match difference {
        Some(d) => s.push_str(&format!(" {:>11.6} {:>10.6}\n", d.mean, d.std)),
        None => s.push_str(&format!(" {:>11} {:>10}\n", "-", "-")),
    }
    s
}

/// A progress bar that appears only once a run has taken a second, and only on a terminal.
struct Bar {
    bar: ProgressBar,
    started: Instant,
    shown: AtomicBool,
}

impl Bar {
    fn new() -> Self {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} patterns, {elapsed} (eta {eta})")
        {
            bar.set_style(style);
        }
        Self {
            bar,
            started: Instant::now(),
            shown: AtomicBool::new(false),
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    fn start(&self, total: u64) {
        self.bar.set_length(total);
    }

    fn advance(&self, done: u64) {
        self.bar.inc(done);
        if self.started.elapsed() > Duration::from_secs(1)
            && std::io::stderr().is_terminal()
            && !self.shown.swap(true, Ordering::Relaxed)
        {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }
}
