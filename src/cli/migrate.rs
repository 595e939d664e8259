//! `mupqbaf migrate`: moves the stored sessions of a framework on one revision onto another, in
//! bounded batches (`Service::migrate_batch`, the core `POST /v1/frameworks/{id}/migrate` runs),
//! with progress on stderr. Each session moves as its own audited event; one that cannot be
//! carried stays where it is and is reported.

use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use mupqbaf::app::sessions::migrate::{BatchQuery, Migrator};
use mupqbaf::app::{AppError, Rejection, Service};

use super::impact::label_args;

/// `mupqbaf migrate`.
#[derive(Args, Debug)]
pub struct MigrateArgs {
    /// The framework whose sessions move.
    pub framework: String,
    /// The revision they run on.
    #[arg(long)]
    pub from: i64,
    /// The revision to move them onto.
    #[arg(long)]
    pub to: i64,
    /// The database (SQLite file or postgres:// URL).
    #[arg(long)]
    pub database: PathBuf,
    /// Only sessions with this label (`key=value`, repeatable: all must match).
    #[arg(long = "label", value_name = "KEY=VALUE")]
    pub labels: Vec<String>,
    /// Sessions per batch (each batch is read, then its sessions move one event each).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub batch: u32,
    /// Who asks, as recorded in each migration event.
    #[arg(long)]
    pub actor: Option<String>,
}

/// Runs batches until none remains; the report lists the sessions that could not move.
pub async fn run(args: &MigrateArgs, app: &Service) -> Result<(String, bool), Rejection> {
    let labels = label_args(&args.labels)?;
    let who = Migrator {
        actor: args.actor.clone(),
        on_behalf_of: None,
    };
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {pos} sessions moved, {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let (mut moved, mut refused) = (0u64, Vec::new());
    let mut after = None;
    loop {
        let batch = app
            .migrate_batch(
                BatchQuery {
                    framework: args.framework.clone(),
                    from: args.from,
                    to: args.to,
                    labels: labels.clone(),
                    after,
                    limit: args.batch,
                },
                &who,
            )
            .await
            .map_err(|e| match e {
                AppError::Rejected(r) => r,
                other => Rejection::new(
                    mupqbaf::app::RejectKind::UnreadableInput,
                    format!("the migration stopped: {other}"),
                ),
            })?;
        moved += batch.migrated.len() as u64;
        bar.inc(batch.migrated.len() as u64);
        refused.extend(batch.refused.into_iter().map(|(id, e)| (id, e.to_string())));
        bar.set_message(format!("{} refused", refused.len()));
        match batch.next {
            Some(next) => after = Some(next),
            None => break,
        }
    }
    bar.finish_and_clear();
    let mut out = format!(
        "{moved} session(s) of {} moved from revision {} to {}; {} refused\n",
        args.framework,
        args.from,
        args.to,
        refused.len()
    );
    for (id, why) in &refused {
        out.push_str(&format!("  refused {id}: {why}\n"));
    }
    Ok((out, refused.is_empty()))
}
