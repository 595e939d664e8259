//! What the application layer's use cases can fail with.

use super::rejection::Rejection;
use super::session::{ApplyError, CompileError};
use super::store::StoreError;

#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The request is refused; the rejection names the field and what is wrong.
    #[error("{0}")]
    Rejected(Rejection),
    #[error("no {what} with id {id:?}")]
    NotFound { what: &'static str, id: String },
    /// The precondition names another version than the current one.
    #[error("the session is at version {current}")]
    Stale { current: i64 },
    /// A framework with this id exists already.
    #[error("a framework with id {0:?} exists already")]
    Exists(String),
    /// Concurrent changes kept winning the race for this session or interaction (`what`).
    #[error("{what} {id} changed concurrently too often")]
    Contended { what: &'static str, id: String },
    #[error(transparent)]
    Store(StoreError),
    /// Stored data that no longer fits its framework.
    #[error("stored session {id} does not fit its framework")]
    Restore {
        id: String,
        #[source]
        source: ApplyError,
    },
    #[error("stored framework {id} does not compile")]
    Compile {
        id: String,
        #[source]
        source: CompileError,
    },
    /// A session refers to a framework the store does not have.
    #[error("framework {0} of a stored session is missing")]
    MissingFramework(String),
    /// A computation was refused (busy), stopped (deadline) or failed.
    #[error(transparent)]
    Work(#[from] super::work::WorkError),
    /// Another request with this idempotency key is still in flight.
    #[error("a request with this idempotency key is in flight")]
    KeyInFlight,
    /// The idempotency key was used for another request (another body, route or precondition).
    #[error("the idempotency key was used for another request")]
    KeyReused,
    /// A computation on the blocking pool panicked or was cancelled.
    #[error("background computation failed")]
    Task(#[source] tokio::task::JoinError),
}

impl From<Rejection> for AppError {
    fn from(r: Rejection) -> Self {
        AppError::Rejected(r)
    }
}

impl From<StoreError> for AppError {
    fn from(e: StoreError) -> Self {
        match e {
            // The session cap, enforced by the store in the creating transaction, is a refusal
            // like any other rule's.
            StoreError::SessionLimit { limit } => {
                AppError::Rejected(super::sessions::SessionLimits::too_many_sessions(limit))
            }
            other => AppError::Store(other),
        }
    }
}
