//! Storage backends of [`crate::app::store::SessionStore`] and the machinery and stored format
//! they share. Each backend imports the trait, `commit` (group commit), `format` (the stored
//! documents) and `rows` (row decoding), never another backend.

mod commit;
#[cfg(test)]
mod contract;
pub mod format;
pub mod postgres;
mod rows;
pub mod sqlite;

use std::path::Path;
use std::sync::Arc;

use crate::app::store::SessionStore;
pub use crate::app::store::StoreError;
pub use postgres::{PgSettings, PgStore};
pub use sqlite::{MIGRATOR, SqliteStore};

/// Opens the backend `database` names: PostgreSQL for a `postgres://` URL, else a SQLite file
/// (`settings.pool_size` connections and `settings.max_sessions` either way).
pub async fn open(
    database: &Path,
    settings: &PgSettings,
) -> Result<Arc<dyn SessionStore>, StoreError> {
    match database.to_str() {
        Some(url) if postgres::is_postgres_url(url) => {
            Ok(Arc::new(PgStore::open(url, settings).await?))
        }
        _ => Ok(Arc::new(
            SqliteStore::open(database, settings.pool_size)
                .await?
                .max_sessions(settings.max_sessions),
        )),
    }
}

/// Whether adding `adding` sessions to the `held` there are (counted up to the limit at most)
/// would pass `limit`.
fn over_limit(held: i64, adding: usize, limit: u64) -> bool {
    let held = u64::try_from(held).unwrap_or(0);
    held.saturating_add(adding as u64) > limit
}

impl From<sqlx::Error> for StoreError {
    fn from(e: sqlx::Error) -> Self {
        // SQLITE_FULL (13): the disk, or `max_page_count`, is full; PostgreSQL's disk_full (53100).
        let full = e
            .as_database_error()
            .and_then(|d| d.code())
            .is_some_and(|c| c == "13" || c == "53100");
        if full {
            StoreError::Full(Box::new(e))
        } else {
            StoreError::Backend(Box::new(e))
        }
    }
}

impl From<sqlx::migrate::MigrateError> for StoreError {
    fn from(e: sqlx::migrate::MigrateError) -> Self {
        StoreError::Backend(Box::new(e))
    }
}
