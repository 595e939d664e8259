//! The application layer shared by the HTTP API and the command line: request and response shapes
//! (serde + OpenAPI schemas), their validation into domain values, and problem documents.

pub mod analysis;
pub mod bag;
pub mod change;
pub mod dto;
pub mod evaluate;
pub mod evaluate_body;
pub mod framework;
pub mod impact;
pub mod interaction;
pub mod limits;
pub mod picture;
pub mod problem;
pub mod session;
pub mod strict;
pub mod suite;
pub mod unknowns;
pub mod views;
pub mod wire;

pub use problem::Problem;
