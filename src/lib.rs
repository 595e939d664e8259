//! mupqbaf: multi-user preference decisions with Quantitative Bipolar Argumentation Frameworks
//! (MUP-QBAF). The domain core (`qbaf`, `mup`) is pure Rust with no HTTP or database types; the
//! `api` layer is the edge: wire types, their validation into domain values, and problem
//! documents; `app` holds the session use cases over the `store` seam (docs/ARCHITECTURE.md).

pub mod analysis;
pub mod api;
pub mod app;
pub mod explain;
pub mod http;
pub mod mup;
pub mod picture;
pub mod qbaf;
pub mod store;

pub use http::app;
