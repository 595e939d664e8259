//! `mupqbaf impact OLD NEW`: what a framework revision would change, offline. OLD and NEW are
//! framework files (JSON as `POST /v1/frameworks` takes); with `--database`, `ID@REV` of a
//! stored framework (NEW may also be a file: a candidate against it). Prints the pattern table
//! and, with a database, the stored sessions whose decision would change. The same core as
//! `POST /v1/frameworks/{id}/impact` (`app::impact`).

use std::path::PathBuf;
use std::sync::Arc;

use mupqbaf::api::change::explain_what_if;
use mupqbaf::api::framework::FrameworkSpec;
use mupqbaf::api::impact::{ImpactView, PatternImpactView, PatternOutcomeView, SessionImpactView};
use mupqbaf::api::session::resolve_labels;
use mupqbaf::app::impact::{ImpactQuery, patterns};
use mupqbaf::app::session::Template;
use mupqbaf::app::store::SessionFilter;
use mupqbaf::app::{AppError, RejectKind, Rejection, Service};

/// Sessions read per page from the database.
const PAGE: u32 = 1000;

#[derive(clap::Args, Debug)]
pub struct ImpactArgs {
    /// The framework the sessions run on: a framework file, or with --database `ID@REV`.
    pub old: String,
    /// The framework compared with: a framework file, or with --database `ID@REV`.
    pub new: String,
    /// A database (SQLite file or postgres:// URL) whose sessions of OLD are looked at.
    #[arg(long)]
    pub database: Option<PathBuf>,
    /// Only sessions with this label (`key=value`, repeatable: all must match).
    #[arg(long = "label", value_name = "KEY=VALUE")]
    pub labels: Vec<String>,
    /// Print the report as JSON (the HTTP report's shape) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// A framework file's template; problems name `OLD`/`NEW` and the file's field.
fn read_file(path: &str, side: &str) -> Result<Template, Rejection> {
    let body = std::fs::read(path).map_err(|e| {
        Rejection::new(RejectKind::UnreadableInput, format!("{path}: {e}")).with_field(side)
    })?;
    let spec: FrameworkSpec =
        mupqbaf::api::strict::parse_body(&body).map_err(|r| in_side(r, side))?;
    spec.template().map_err(|r| in_side(r, side))
}

fn in_side(mut r: Rejection, side: &str) -> Rejection {
    r.field = Some(match r.field.take() {
        Some(f) => format!("{side}.{f}"),
        None => side.to_string(),
    });
    r
}

/// Without a database: the pattern table of two framework files.
pub fn offline(args: &ImpactArgs) -> Result<String, Rejection> {
    if !args.labels.is_empty() {
        return Err(Rejection::invalid(
            "--label",
            "--label filters stored sessions: give --database",
        ));
    }
    let old = read_file(&args.old, "OLD")?;
    let new = read_file(&args.new, "NEW")?;
    let p = PatternImpactView::from(&patterns(&old, &new)?);
    if args.json {
        return Ok(pretty(&serde_json::json!({ "patterns": p })));
    }
    Ok(pattern_table(&p))
}

/// `ID@REV`: the id and the revision.
fn parse_ref(text: &str, side: &str) -> Result<(String, u64), Rejection> {
    let bad = || {
        Rejection::invalid(
            side,
            format!(
                "{side} is ID@REV with --database (e.g. frailty-repeat@1), or a framework file, not {text:?}"
            ),
        )
    };
    let (id, rev) = text.rsplit_once('@').ok_or_else(bad)?;
    let rev = rev.parse::<u64>().map_err(|_| bad())?;
    Ok((id.to_string(), rev))
}

/// Revision `rev` of the stored framework `id`; a problem naming `side` when there is none.
async fn stored(app: &Service, id: &str, rev: u64, side: &str) -> Result<Arc<Template>, Rejection> {
    let latest = app
        .frameworks()
        .template(id)
        .await
        .map_err(app_problem)?
        .ok_or_else(|| Rejection::invalid(side, format!("no framework {id:?} in the database")))?;
    let missing = || {
        Rejection::invalid(
            side,
            format!(
                "framework {id:?} has no revision {rev}: its revisions are 1 to {}",
                latest.revision
            ),
        )
    };
    let n = i64::try_from(rev).map_err(|_| missing())?;
    if n == latest.revision {
        return Ok(latest);
    }
    match app.frameworks().template_at(id, n).await {
        Ok(t) => Ok(t),
        Err(AppError::MissingFramework(_) | AppError::NotFound { .. }) => Err(missing()),
        Err(e) => Err(app_problem(e)),
    }
}

/// The latest revision of `id`.
async fn stored_latest(app: &Service, id: &str) -> Result<i64, Rejection> {
    let t = app.frameworks().template(id).await.map_err(app_problem)?;
    t.map(|t| t.revision)
        .ok_or_else(|| Rejection::invalid("OLD", format!("no framework {id:?} in the database")))
}

fn app_problem(e: AppError) -> Rejection {
    match e {
        AppError::Rejected(r) => r,
        other => Rejection::new(RejectKind::UnreadableInput, other.to_string()),
    }
}

/// `--label KEY=VALUE` selectors, each checked as a label is (problems name `--label`).
pub fn label_args(selectors: &[String]) -> Result<Vec<(String, String)>, Rejection> {
    let mut labels = Vec::new();
    for selector in selectors {
        let (key, value) = selector.split_once('=').ok_or_else(|| {
            Rejection::invalid("--label", format!("a label is KEY=VALUE, not {selector:?}"))
        })?;
        let change = std::collections::BTreeMap::from([(key.to_string(), Some(value.to_string()))]);
        resolve_labels(&Default::default(), &change)
            .map_err(|p| Rejection::invalid("--label", p.detail))?;
        labels.push((key.to_string(), value.to_string()));
    }
    Ok(labels)
}

/// With a database: every stored session of OLD (with the labels) carried onto NEW, a page at a
/// time, then the pattern table.
pub async fn with_database(args: &ImpactArgs, app: &Service) -> Result<String, Rejection> {
    let labels = label_args(&args.labels)?;
    let (id, from_rev) = parse_ref(&args.old, "OLD")?;
    let from = stored(app, &id, from_rev, "OLD").await?;
    let (to, to_rev) = if std::path::Path::new(&args.new).is_file() {
        let t = read_file(&args.new, "NEW")?;
        if t.id() != id {
            return Err(Rejection::invalid(
                "NEW.id",
                format!("the candidate's id is {:?}, not {id:?}", t.id()),
            ));
        }
        // The candidate is what the next revision would be.
        let latest = stored_latest(app, &id).await?;
        (Arc::new(t.at_revision(latest + 1)), None)
    } else {
        let (new_id, rev) = parse_ref(&args.new, "NEW")?;
        if new_id != id {
            return Err(Rejection::invalid(
                "NEW",
                format!("NEW is a revision of {id:?}, not of {new_id:?}"),
            ));
        }
        (stored(app, &id, rev, "NEW").await?, Some(rev))
    };
    let mut sessions = Vec::new();
    let mut pattern_impact = None;
    let mut after = None;
    loop {
        let query = ImpactQuery {
            from: from.clone(),
            to: to.clone(),
            filter: SessionFilter {
                labels: labels.clone(),
                ..SessionFilter::default()
            },
            after: after.take(),
            limit: PAGE,
            patterns: pattern_impact.is_none(),
        };
        let page = app
            .impact(query, explain_what_if)
            .await
            .map_err(app_problem)?;
        if page.patterns.is_some() {
            pattern_impact = page.patterns;
        }
        sessions.extend(page.sessions);
        match page.next {
            Some(next) => after = Some(next),
            None => break,
        }
    }
    let view = ImpactView::new(
        &id,
        (from_rev, to_rev),
        sessions,
        pattern_impact.as_ref(),
        None,
    );
    if args.json {
        return Ok(pretty(&view));
    }
    let mut out = String::new();
    if let Some(p) = &view.patterns {
        out.push_str(&pattern_table(p));
        out.push('\n');
    }
    out.push_str(&session_table(&view));
    Ok(out)
}

fn pretty<T: serde::Serialize>(value: &T) -> String {
    format!(
        "{}\n",
        serde_json::to_string_pretty(value).unwrap_or_default()
    )
}

fn outcome(o: &PatternOutcomeView) -> String {
    match &o.selected {
        Some(id) => id.clone(),
        None => format!("tie({})", o.tied.join(",")),
    }
}

/// The pattern impact for people: the counts, the transitions and the smallest changes.
fn pattern_table(p: &PatternImpactView) -> String {
    let share = if p.patterns == 0 {
        0.0
    } else {
        100.0 * p.changed as f64 / p.patterns as f64
    };
    let mut out = format!(
        "{} of {} patterns of {} observations change decision ({share:.2}%)\n",
        p.changed,
        p.patterns,
        p.observations.len()
    );
    if !p.ignored.is_empty() {
        out.push_str(&format!(
            "not enumerated (no path to an option): {}\n",
            p.ignored.join(", ")
        ));
    }
    out.push_str(&format!(
        "\n{:<24} {:<24} {:>12}\n",
        "before", "after", "patterns"
    ));
    for t in &p.transitions {
        let mark = if t.before == t.after { "" } else { "  changes" };
        out.push_str(&format!(
            "{:<24} {:<24} {:>12}{mark}\n",
            outcome(&t.before),
            outcome(&t.after),
            t.patterns
        ));
    }
    if !p.smallest.is_empty() {
        out.push_str(
            "\nsmallest changing patterns (the observations active, every other inactive):\n",
        );
        for c in &p.smallest {
            let active = if c.active.is_empty() {
                "(none)".to_string()
            } else {
                c.active.join(", ")
            };
            out.push_str(&format!(
                "  {active}: {} -> {}\n",
                outcome(&c.before),
                outcome(&c.after)
            ));
        }
    }
    out
}

fn decision(d: &mupqbaf::api::wire::Decision) -> String {
    match &d.selected {
        Some(id) => id.clone(),
        None => format!("tie({})", d.tied.join(",")),
    }
}

/// The sessions whose decision would change, and those that cannot be carried.
fn session_table(v: &ImpactView) -> String {
    let mut out = format!(
        "{} of {} sessions would change decision; {} cannot be carried\n",
        v.changed.len(),
        v.sessions.len(),
        v.not_carried.len()
    );
    let labels = |s: &SessionImpactView| {
        s.labels
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    for s in v.sessions.iter().filter(|s| s.decision_changed) {
        let after = s.after.as_ref().map(decision).unwrap_or_default();
        out.push_str(&format!(
            "  {} [{}] {} -> {}: {}\n",
            s.id,
            labels(s),
            decision(&s.before),
            after,
            s.sentence.as_deref().unwrap_or("")
        ));
    }
    for s in &v.sessions {
        if let Some(p) = &s.problem {
            out.push_str(&format!(
                "  {} [{}] cannot be carried ({}): {}\n",
                s.id,
                labels(s),
                p.field.as_deref().unwrap_or(""),
                p.detail
            ));
        }
    }
    out
}
