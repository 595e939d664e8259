//! The request timeout (`--request-timeout`): a request still running when it expires is answered
//! 503 (made a `timeout` problem by `error::problem_for_bare_errors`) and dropped, unless its
//! change has already been handed to the store. Such a change may be committed whatever the
//! request does, so the client waits for the real outcome instead of a 503 that would make it
//! retry a change that was applied.

use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::StatusCode;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::app::Committing;

/// The timeout layer; handlers that write find the [`Committing`] flag in the request's extensions.
pub async fn limit(State(timeout): State<Duration>, mut req: Request, next: Next) -> Response {
    let committing = Committing::default();
    req.extensions_mut().insert(committing.clone());
    let run = next.run(req);
    tokio::pin!(run);
    match tokio::time::timeout(timeout, &mut run).await {
        Ok(res) => res,
        Err(_) if committing.is_marked() => {
            tracing::warn!(
                "request timeout reached while its change commits: answering its outcome"
            );
            run.await
        }
        Err(_) => StatusCode::SERVICE_UNAVAILABLE.into_response(),
    }
}
