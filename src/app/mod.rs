//! The application layer: the session use cases ([`sessions::Service`]) over a storage seam
//! ([`store::SessionStore`]), in domain types ([`session`]). It knows no HTTP and no SQL; the HTTP
//! handlers and the CLI call it, and `crate::store` implements its store.

pub mod cache;
pub mod clock;
pub mod compute;
pub mod describe;
pub mod error;
pub mod frameworks;
pub mod history;
pub mod idempotency;
pub mod impact;
pub mod live;
pub mod rejection;
pub mod revise;
pub mod revisions;
pub mod service;
pub mod session;
pub mod sessions;
pub mod store;
pub mod suite;
pub mod work;

pub use cache::{Entry, Explain};
pub use error::AppError;
pub use rejection::{RejectKind, Rejection};
pub use sessions::{
    Begin, Committing, DecisionResult, Idempotent, Outcome, Resolved, Service, Write,
};
