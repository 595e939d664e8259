//! The REST service (API.md): axum routes and OpenAPI generated together with utoipa-axum, problem
//! documents for every error, metrics, and the server's lifecycle. Handlers are thin: extract, call the
//! service layer or the store, map the result.

pub mod analysis;
pub mod auth;
pub mod bag;
pub mod change;
pub mod cli;
mod common;
pub mod conn;
pub mod contract;
pub mod decisions;
pub mod erasures;
pub mod error;
pub mod evaluate;
pub mod extract;
pub mod frameworks;
pub mod head;
pub mod idempotency;
pub mod impact;
pub mod interactions;
pub mod metrics;
pub mod migrate;
pub mod ops;
pub mod pictures;
pub mod request_id;
pub mod sessions;
pub mod stream;
pub mod timeout;
pub mod ui;

use std::future::Future;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderName, HeaderValue, Method, header};
use tokio::net::TcpListener;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::trace::{DefaultOnFailure, TraceLayer};
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;
use utoipa_swagger_ui::{Config as SwaggerConfig, SwaggerUi};

use crate::api::framework::builtin_frameworks;
use crate::app::session::FrameworkDef;
use crate::app::store::SessionStore;
use crate::app::work::WorkLimits;
use crate::app::{AppError, Service};
use metrics::Metrics;

/// Server settings (the `serve` flags).
#[derive(Clone, Debug)]
pub struct Config {
    /// SQLite file, created and migrated when missing, or a `postgres://` URL.
    pub database: PathBuf,
    /// Largest accepted request body, in bytes (larger → 413).
    pub body_limit: usize,
    /// Requests taking longer are answered with 503 (unless their change is committing).
    pub request_timeout: Duration,
    /// Browser origins allowed by CORS (`*` = any); empty = no CORS headers.
    pub cors_origins: Vec<String>,
    /// Most activation patterns a combinations or sweep analysis may enumerate.
    pub max_patterns: u64,
    /// Most grid points a sweep may have.
    pub max_points: usize,
    /// Sessions whose compiled state is kept in memory.
    pub session_cache: usize,
    /// Database connections in the pool (`--database-pool`).
    pub max_connections: u32,
    /// PostgreSQL: statements running longer are cancelled (`--database-statement-timeout`).
    pub database_statement_timeout: Option<Duration>,
    /// PostgreSQL: the TLS mode (`--database-tls`); `None` keeps the URL's `sslmode`.
    pub database_tls: Option<String>,
    /// API keys file (`--api-keys`); `None` runs the server open.
    pub api_keys: Option<PathBuf>,
    /// `--allow-no-keys`: a keys file with no keys (every request refused) is meant.
    pub allow_no_keys: bool,
    /// Heavy computations running at once (default: one per core).
    pub heavy_workers: usize,
    /// Heavy computations waiting for a worker before requests are refused with 503.
    pub heavy_queue: usize,
    /// After SIGTERM, how long in-flight requests may take before they are stopped.
    pub shutdown_grace: Duration,
    /// Open connections and their timeouts (`--max-connections`, `--header-read-timeout`,
    /// `--idle-timeout`).
    pub connections: conn::ConnLimits,
    /// Growth limits: framework, evaluation and session sizes (`--max-framework-arguments` ...).
    pub limits: crate::api::limits::Limits,
    /// Estimated bytes the session cache may hold (`--session-cache-bytes`), besides its count.
    pub session_cache_bytes: usize,
    /// How long a response stays remembered under its `Idempotency-Key`.
    pub idempotency_ttl: Duration,
    /// Live streams open at once (`--max-streams`); more are refused with 503.
    pub max_streams: usize,
    /// Estimate units one core of this machine does per second (`--work-speed`).
    pub work_speed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            database: PathBuf::from("mupqbaf.db"),
            body_limit: 2 * 1024 * 1024,
            request_timeout: Duration::from_secs(30),
            cors_origins: Vec::new(),
            max_patterns: 1 << 24,
            max_points: 1001,
            session_cache: 4096,
            max_connections: 8,
            database_statement_timeout: None,
            database_tls: None,
            api_keys: None,
            allow_no_keys: false,
            heavy_workers: WorkLimits::default().workers,
            heavy_queue: WorkLimits::default().queue,
            shutdown_grace: Duration::from_secs(10),
            connections: conn::ConnLimits::default(),
            limits: crate::api::limits::Limits::default(),
            session_cache_bytes: 256 * 1024 * 1024,
            idempotency_ttl: crate::app::idempotency::DEFAULT_IDEMPOTENCY_TTL,
            max_streams: 256,
            work_speed: crate::explain::cost::UNITS_PER_SECOND,
        }
    }
}

impl Config {
    /// The database settings beside its name.
    fn store_settings(&self) -> crate::store::PgSettings {
        crate::store::PgSettings {
            pool_size: self.max_connections,
            statement_timeout: self.database_statement_timeout,
            tls: self.database_tls.clone(),
            max_sessions: self.limits.max_sessions,
        }
    }
}

/// Everything the handlers share.
#[derive(Clone)]
pub struct AppState {
    inner: Arc<Inner>,
}

struct Inner {
    app: Service,
    keys: Option<auth::KeyRing>,
    config: Config,
    metrics: Arc<Metrics>,
    openapi_json: String,
    /// Permits for open live streams.
    streams: Arc<tokio::sync::Semaphore>,
    /// Set when the server starts shutting down: open streams end.
    stopping: tokio::sync::watch::Sender<bool>,
    /// The streams' shared log readers.
    hub: stream::Hub,
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error(transparent)]
    App(#[from] AppError),
    #[error(transparent)]
    Keys(#[from] auth::KeysError),
}

impl AppState {
    /// Opens the database (a SQLite file, created when missing, or a `postgres://` URL) and
    /// migrates it, and makes sure the built-in frameworks exist.
    pub async fn open(config: Config) -> Result<Self, StartError> {
        let store = crate::store::open(&config.database, &config.store_settings())
            .await
            .map_err(AppError::from)?;
        Self::with_store(store, config).await
    }

    /// Serves from an opened store (another backend, an in-memory database).
    pub async fn with_store(
        store: Arc<dyn SessionStore>,
        config: Config,
    ) -> Result<Self, StartError> {
        let keys = config
            .api_keys
            .as_deref()
            .map(|path| auth::KeyRing::open(path, config.allow_no_keys))
            .transpose()?;
        let app = Service::new(store, config.session_cache)
            .with_cache_bytes(config.session_cache_bytes)
            .with_idempotency_ttl(config.idempotency_ttl)
            .with_session_limits(config.limits.session_limits())
            .with_work_limits(WorkLimits {
                workers: config.heavy_workers,
                queue: config.heavy_queue,
                deadline: config.request_timeout,
                speed: config.work_speed,
            });
        let builtins: Vec<FrameworkDef> = builtin_frameworks().iter().map(Into::into).collect();
        app.frameworks().ensure(builtins).await?;
        let streams = Arc::new(tokio::sync::Semaphore::new(config.max_streams));
        Ok(Self {
            inner: Arc::new(Inner {
                app,
                keys,
                config,
                metrics: Arc::new(Metrics::default()),
                openapi_json: openapi_json(),
                streams,
                stopping: tokio::sync::watch::channel(false).0,
                hub: stream::Hub::default(),
            }),
        })
    }

    /// Permits for live streams (`--max-streams`).
    pub fn streams(&self) -> &Arc<tokio::sync::Semaphore> {
        &self.inner.streams
    }

    /// The streams' shared log readers (one per session or ward filter followed).
    pub fn hub(&self) -> &stream::Hub {
        &self.inner.hub
    }

    /// Changes to `true` when the server starts shutting down.
    pub fn stopping(&self) -> tokio::sync::watch::Receiver<bool> {
        self.inner.stopping.subscribe()
    }

    /// Ends every open stream (the server is shutting down).
    pub fn stop_streams(&self) {
        self.inner.stopping.send_replace(true);
    }

    /// The session service.
    pub fn app(&self) -> &Service {
        &self.inner.app
    }

    pub fn config(&self) -> &Config {
        &self.inner.config
    }

    /// The API keys in force, when the server runs with keys.
    pub fn keys(&self) -> Option<&auth::KeyRing> {
        self.inner.keys.as_ref()
    }

    pub fn metrics(&self) -> &Metrics {
        &self.inner.metrics
    }

    pub fn openapi_json(&self) -> &str {
        &self.inner.openapi_json
    }
}

#[derive(OpenApi)]
#[openapi(
    info(
        title = "mupqbaf",
        description = "Multi-user preference decisions with quantitative bipolar argumentation \
            (MUP-QBAF). Errors are RFC 9457 problem documents (`application/problem+json`) on every \
            route, including unknown routes (404) and methods a route does not support (405, with \
            `Allow`). Lists return `{\"items\": [...], \"next\": cursor | null}`; pass `next` back \
            as `cursor`.",
        license(name = "Apache-2.0", identifier = "Apache-2.0")
    ),
    tags(
        (name = "evaluate", description = "Stateless evaluation of a QBAF or MUP-QBAF."),
        (name = "frameworks", description = "MUP-QBAF templates."),
        (name = "sessions", description = "Interactions: a framework instance changed by change sets, with an event log."),
        (name = "interactions", description = "One robot deciding several features at once: a session per feature, shared observations applied to all of them atomically."),
        (name = "operations", description = "Health, readiness, metrics and this document.")
    ),
    // The data of the streams' SSE events, which no response body names.
    components(schemas(
        crate::api::Problem,
        crate::api::views::stream::StreamEvent,
        crate::api::views::stream::WardEvent,
        crate::api::views::stream::WardErasure,
        crate::api::views::interactions::InteractionStreamEvent
    ))
)]
struct ApiDoc;

/// The routes, with their OpenAPI description gathered from the handlers' annotations.
fn routes() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(ApiDoc::openapi())
        .routes(routes!(evaluate::evaluate))
        .routes(routes!(change::evaluate))
        .routes(routes!(change::event_explanation))
        .routes(routes!(change::what_if))
        .routes(routes!(frameworks::create, frameworks::list))
        .routes(routes!(frameworks::get))
        .routes(routes!(frameworks::revisions))
        .routes(routes!(frameworks::tests))
        .routes(routes!(migrate::migrate_framework))
        .routes(routes!(migrate::migrate_session))
        .routes(routes!(migrate::migrate_interaction))
        .routes(routes!(impact::impact))
        .routes(routes!(sessions::create, sessions::list))
        .routes(routes!(sessions::get, sessions::patch, sessions::delete))
        .routes(routes!(sessions::decision))
        .routes(routes!(sessions::events))
        .routes(routes!(bag::session_bag))
        .routes(routes!(stream::session_stream))
        .routes(routes!(stream::ward_stream))
        .routes(routes!(decisions::get))
        .routes(routes!(pictures::session_svg))
        .routes(routes!(pictures::session_dot))
        .routes(routes!(pictures::decision_svg))
        .routes(routes!(pictures::decision_dot))
        .routes(routes!(erasures::list))
        .routes(routes!(interactions::create, interactions::list))
        .routes(routes!(
            interactions::get,
            interactions::patch,
            interactions::delete
        ))
        .routes(routes!(interactions::events))
        .routes(routes!(interactions::stream))
        .routes(routes!(analysis::combinations))
        .routes(routes!(analysis::sweep))
        .routes(routes!(ops::healthz))
        .routes(routes!(ops::readyz))
        .routes(routes!(ops::metrics))
        .routes(routes!(ops::openapi))
}

/// The generated OpenAPI 3.1 document, with its global parts (`contract`) applied over every
/// route's operation: they exist only once the routes are gathered, so not as an `ApiDoc` modifier.
pub fn openapi() -> utoipa::openapi::OpenApi {
    let mut doc = routes().split_for_parts().1;
    utoipa::Modify::modify(&contract::Contract, &mut doc);
    doc
}

/// The OpenAPI document as committed in `openapi/openapi.json` (pretty, trailing newline).
/// The database as the log may show it (a PostgreSQL URL without its password).
pub(crate) fn redacted_database(database: &std::path::Path) -> String {
    crate::store::postgres::redacted(&database.to_string_lossy())
}

pub fn openapi_json() -> String {
    let mut s = serde_json::to_string_pretty(&openapi()).unwrap_or_default();
    s.push('\n');
    s
}

/// The whole application: routes, `/docs`, and the layers (problem documents for bare errors,
/// metrics, timeout, body limit, CORS, tracing).
pub fn app(state: AppState) -> Router {
    let config = state.config().clone();
    let (mut router, _) = routes().split_for_parts();
    if let Some(ring) = state.keys() {
        // After routing, so the layer sees the matched route; unknown routes stay plain 404s.
        router = router.route_layer(axum::middleware::from_fn_with_state(
            auth::Gate::new(ring.clone(), state.inner.metrics.clone()),
            auth::authenticate,
        ));
    }
    let docs: Router<AppState> = SwaggerUi::new("/docs")
        // No validator badge: it would send the document to an external service.
        .config(SwaggerConfig::from("/openapi.json").validator_url("none"))
        .into();
    router
        .merge(docs)
        // The viewer's pages, outside the key check (they hold no data; see `ui`).
        .merge(ui::router())
        .fallback(error::unknown_route)
        .layer(DefaultBodyLimit::max(config.body_limit))
        .layer(axum::middleware::from_fn_with_state(
            config.request_timeout,
            timeout::limit,
        ))
        // A panicking handler (a bug) answers 500, made a problem document by the next layer out.
        .layer(tower_http::catch_panic::CatchPanicLayer::new())
        .layer(axum::middleware::from_fn(error::problem_for_bare_errors))
        .layer(axum::middleware::from_fn(head::check))
        .layer(axum::middleware::from_fn_with_state(
            state.inner.metrics.clone(),
            metrics::track,
        ))
        .layer(tower::util::option_layer(cors(&config.cors_origins)))
        // 5xx answers at debug like every request line: a refusal under load (503 busy, too many
        // connections) must not turn into an error line per request; internal errors log
        // themselves (ApiError::Internal), refusals are counted in /metrics.
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(request_id::span)
                .on_failure(DefaultOnFailure::new().level(tracing::Level::DEBUG)),
        )
        .layer(axum::middleware::from_fn(request_id::assign))
        // Outermost, so every layer's 413 can name the limit.
        .layer(axum::Extension(extract::BodyLimit(config.body_limit)))
        .with_state(state)
}

/// CORS for the configured browser origins; none configured means no CORS layer at all.
fn cors(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let allow = if origins.iter().any(|o| o == "*") {
        AllowOrigin::any()
    } else {
        AllowOrigin::list(origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()))
    };
    CorsLayer::new()
        .allow_origin(allow)
        .allow_methods([
            Method::GET,
            Method::POST,
            Method::PATCH,
            Method::DELETE,
            Method::OPTIONS,
        ])
        .allow_headers([
            header::CONTENT_TYPE,
            header::IF_MATCH,
            header::ACCEPT,
            header::AUTHORIZATION,
            header::IF_NONE_MATCH,
            idempotency::IDEMPOTENCY_KEY,
            // Resuming a live stream (EventSource sends it on reconnect).
            HeaderName::from_static("last-event-id"),
            request_id::X_REQUEST_ID,
        ])
        .expose_headers([
            header::ETAG,
            header::LOCATION,
            HeaderName::from_static("x-decision-id"),
            idempotency::IDEMPOTENT_REPLAYED,
            header::RETRY_AFTER,
            request_id::X_REQUEST_ID,
        ])
        .max_age(Duration::from_secs(600))
        .into()
}

/// Serves until `shutdown` resolves, then stops accepting and lets in-flight requests finish
/// (`conn::run`: connection limits, timeouts, graceful shutdown of every open connection).
pub async fn serve(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let limits = state.config().connections.clone();
    let metrics = state.inner.metrics.clone();
    // Open streams end as soon as the shutdown starts, so draining does not wait for them.
    let streams = state.clone();
    let shutdown = async move {
        shutdown.await;
        streams.stop_streams();
    };
    let result = conn::run(listener, app(state.clone()), limits, metrics, shutdown).await;
    state.app().store().close().await;
    result
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM (`docker stop`, systemd).
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::error!(error = %e, "cannot listen for Ctrl-C");
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = term => {},
    }
    tracing::info!("shutting down: finishing in-flight requests");
}
