//! The response views of the HTTP routes that are not a request's own shape: lists, summaries,
//! stream frames. Wire shapes only (every `ToSchema` type lives under `api`); handlers build them
//! from the application's values.

pub mod decisions;
pub mod erasures;
pub mod frameworks;
pub mod interactions;
pub mod migrations;
pub mod sessions;
pub mod stream;
