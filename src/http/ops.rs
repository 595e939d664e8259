//! Operations: liveness, readiness, Prometheus metrics and the OpenAPI document.

use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::error::{ApiError, AuthErrors, MethodError};
use crate::api::Problem;
use crate::app::store::StoreError;

/// Liveness: the process answers.
#[utoipa::path(get, operation_id = "healthz", path = "/healthz", tag = "operations",
    responses((status = 200, description = "The server is alive.", body = String, content_type = "text/plain; charset=utf-8"), MethodError))]
pub async fn healthz() -> &'static str {
    "ok\n"
}

/// Readiness: the database answers.
#[utoipa::path(get, operation_id = "readyz", path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "The database is reachable.", body = String, content_type = "text/plain; charset=utf-8"),
        // After MethodError, whose 503 (the connection limit) this one replaces and names.
        MethodError,
        (status = 503, description = "The database is not reachable, or the last write found its disk full (`not-ready`); or the server is at its connection limit (`too-many-connections`).", body = Problem, content_type = "application/problem+json")
    ))]
pub async fn readyz(State(state): State<AppState>) -> Result<&'static str, ApiError> {
    state.app().store().ping().await.map_err(|e| {
        tracing::warn!(error = %e, "readiness check failed");
        let detail = match e {
            StoreError::Full(_) => {
                "the database's disk is full: changes are refused until a write succeeds again"
            }
            _ => "the database is not reachable",
        };
        Problem::new(503, "not-ready", "Not ready", detail)
    })?;
    Ok("ready\n")
}

/// Prometheus metrics: `mupqbaf_http_requests_total`, `mupqbaf_http_request_duration_seconds`
/// (by method and route pattern), `mupqbaf_decisions_total` (by outcome), the heavy-work queue
/// (`mupqbaf_heavy_work_admitted`, `mupqbaf_heavy_work_completed_total`,
/// `mupqbaf_heavy_work_refused_total`, `mupqbaf_work_stopped_total`), and the connections:
/// `mupqbaf_http_connections_open`, `mupqbaf_http_connections_total`,
/// `mupqbaf_http_connections_refused_total` (by reason), `mupqbaf_http_connection_timeouts_total`
/// (by kind).
#[utoipa::path(get, operation_id = "metrics", path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus text exposition format 0.0.4.", body = String,
        content_type = "text/plain; version=0.0.4; charset=utf-8"), AuthErrors, MethodError))]
pub async fn metrics(State(state): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
        )],
        state.metrics().render() + &work_metrics(state.app().workers()),
    )
        .into_response()
}

fn work_metrics(w: &crate::app::work::Workers) -> String {
    use std::sync::atomic::Ordering::Relaxed;
    let s = w.stats();
    format!(
        "# HELP mupqbaf_heavy_work_admitted Heavy computations waiting or running now.\n\
         # TYPE mupqbaf_heavy_work_admitted gauge\n\
         mupqbaf_heavy_work_admitted {}\n\
         # HELP mupqbaf_heavy_work_completed_total Heavy computations that finished.\n\
         # TYPE mupqbaf_heavy_work_completed_total counter\n\
         mupqbaf_heavy_work_completed_total {}\n\
         # HELP mupqbaf_heavy_work_refused_total Heavy computations refused with 503 (queue full).\n\
         # TYPE mupqbaf_heavy_work_refused_total counter\n\
         mupqbaf_heavy_work_refused_total {}\n\
         # HELP mupqbaf_work_stopped_total Computations stopped before they finished (deadline, \
         client gone, shutdown).\n\
         # TYPE mupqbaf_work_stopped_total counter\n\
         mupqbaf_work_stopped_total {}\n",
        w.admitted(),
        s.heavy_done.load(Relaxed),
        s.refused.load(Relaxed),
        s.stopped.load(Relaxed),
    )
}

/// This OpenAPI 3.1 document (identical to the committed `openapi/openapi.json`). Interactive docs
/// are at `/docs`.
#[utoipa::path(get, operation_id = "openapi", path = "/openapi.json", tag = "operations",
    responses((status = 200, description = "The OpenAPI document.", body = Object), MethodError))]
pub async fn openapi(State(state): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        state.openapi_json().to_string(),
    )
        .into_response()
}
