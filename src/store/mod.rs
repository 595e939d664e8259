//! Storage backends of [`crate::app::store::SessionStore`] and the stored format they share.

pub mod format;
pub mod sqlite;

pub use crate::app::store::StoreError;
pub use sqlite::{MIGRATOR, SqliteStore};
