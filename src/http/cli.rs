//! The `serve` and `healthcheck` subcommands (their flags live here so `main.rs` stays thin).

use std::io::{IsTerminal, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use super::{AppState, Config};

/// Log line format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    Human,
    Json,
}

/// How a PostgreSQL connection uses TLS (libpq's `sslmode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DatabaseTls {
    Disable,
    Prefer,
    Require,
    VerifyCa,
    VerifyFull,
}

/// `mupqbaf serve`.
#[derive(Clone, Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (port 0 picks a free one).
    #[arg(long, env = "MUPQBAF_LISTEN", default_value = "127.0.0.1:8080")]
    pub listen: String,
    /// SQLite database file (created and migrated on first start), or a PostgreSQL URL
    /// `postgres://user:password@host:port/db` that several replicas share (migrated by the first).
    #[arg(long, env = "MUPQBAF_DATABASE", default_value = "./mupqbaf.db")]
    pub database: PathBuf,
    /// Database connections in this process's pool.
    #[arg(long, env = "MUPQBAF_DATABASE_POOL", default_value_t = 8)]
    pub database_pool: u32,
    /// PostgreSQL: seconds a statement may run before the server cancels it (0 = no limit).
    #[arg(long, env = "MUPQBAF_DATABASE_STATEMENT_TIMEOUT", default_value_t = 30)]
    pub database_statement_timeout: u64,
    /// PostgreSQL: TLS mode (default: the URL's sslmode, else prefer).
    #[arg(long, env = "MUPQBAF_DATABASE_TLS", value_enum)]
    pub database_tls: Option<DatabaseTls>,
    /// Log format on stderr (filter with RUST_LOG, default `info`).
    #[arg(long, env = "MUPQBAF_LOG_FORMAT", value_enum, default_value = "human")]
    pub log_format: LogFormat,
    /// Seconds a request may take before it is answered with 503.
    #[arg(long, env = "MUPQBAF_REQUEST_TIMEOUT", default_value_t = 30)]
    pub request_timeout: u64,
    /// How fast one core of this machine works, in the units of the servers' cost estimates
    /// (a relation read or a strength recomputed; the default is the reference machine of
    /// BENCHMARKS.md). A request estimated beyond --request-timeout at this speed is refused at
    /// once with 422; lower it on a slower machine, raise it on a faster one.
    #[arg(long, env = "MUPQBAF_WORK_SPEED", default_value_t = crate::explain::cost::UNITS_PER_SECOND)]
    pub work_speed: u64,
    /// Largest request body in bytes (larger bodies get 413).
    #[arg(long, env = "MUPQBAF_BODY_LIMIT", default_value_t = 2 * 1024 * 1024)]
    pub body_limit: usize,
    /// Browser origin allowed by CORS, e.g. https://tablet.example.org (repeatable; `*` = any).
    #[arg(
        long = "cors-origin",
        env = "MUPQBAF_CORS_ORIGINS",
        value_delimiter = ','
    )]
    pub cors_origins: Vec<String>,
    /// Most activation patterns one combinations/sweep analysis may enumerate (larger requests get 422).
    #[arg(long, env = "MUPQBAF_MAX_PATTERNS", default_value_t = 1 << 24)]
    pub max_patterns: u64,
    /// Most grid points one sweep may have.
    #[arg(long, env = "MUPQBAF_MAX_POINTS", default_value_t = 1001)]
    pub max_points: usize,
    /// Sessions kept compiled in memory, with their decision responses (0 = read the database
    /// and recompute on every request).
    #[arg(long, env = "MUPQBAF_SESSION_CACHE", default_value_t = 4096)]
    pub session_cache: usize,
    /// Write the bound address to this file once listening (for scripts using port 0).
    #[arg(long)]
    pub port_file: Option<PathBuf>,
    /// API keys file: a JSON array of {"name", "role", "key_sha256"} (roles robot, clinician,
    /// admin; key_sha256 = hex SHA-256 of the key). Clients send `Authorization: Bearer <key>`.
    /// Re-read on SIGHUP. Without it the server runs open.
    #[arg(long, env = "MUPQBAF_API_KEYS")]
    pub api_keys: Option<PathBuf>,
    /// Accept a keys file holding no keys (`[]`), at start and on reload: every request that
    /// needs a key is then refused. Without this flag such a file is taken for a mistake: the
    /// server does not start, and a reload keeps the keys in force.
    #[arg(long, env = "MUPQBAF_ALLOW_NO_KEYS")]
    pub allow_no_keys: bool,
    /// Heavy computations (explanations of large graphs, counterfactuals, analyses, long cyclic
    /// solves) running at once; default one per core.
    #[arg(long, env = "MUPQBAF_HEAVY_WORKERS")]
    pub heavy_workers: Option<usize>,
    /// Heavy computations that may wait for a worker; beyond them requests get 503 with
    /// Retry-After. Default four per worker.
    #[arg(long, env = "MUPQBAF_HEAVY_QUEUE")]
    pub heavy_queue: Option<usize>,
    /// Seconds in-flight requests may take to finish after SIGTERM/SIGINT; then their
    /// computations are stopped and the process exits.
    #[arg(long, env = "MUPQBAF_SHUTDOWN_GRACE", default_value_t = 10)]
    pub shutdown_grace: u64,
    /// Seconds a successful response stays remembered under its Idempotency-Key (a retry with
    /// the key within this time answers it again instead of applying the change twice).
    #[arg(long, env = "MUPQBAF_IDEMPOTENCY_TTL", default_value_t = 24 * 60 * 60)]
    pub idempotency_ttl: u64,
    /// Live streams (GET /v1/sessions/{id}/stream) open at once; more get 503 with Retry-After.
    #[arg(long, env = "MUPQBAF_MAX_STREAMS", default_value_t = 256)]
    pub max_streams: usize,
    #[command(flatten)]
    pub connections: ConnArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// The growth limits of `serve` (docs/OPERATIONS.md "Limits"); exceeding one is a 422 naming it.
#[derive(Clone, Debug, clap::Args)]
pub struct LimitArgs {
    /// Most arguments (options included) in one framework.
    #[arg(
        long,
        env = "MUPQBAF_MAX_FRAMEWORK_ARGUMENTS",
        default_value_t = 10_000
    )]
    pub max_framework_arguments: usize,
    /// Most relations in one framework.
    #[arg(
        long,
        env = "MUPQBAF_MAX_FRAMEWORK_RELATIONS",
        default_value_t = 50_000
    )]
    pub max_framework_relations: usize,
    /// Most arguments in one POST /v1/evaluate.
    #[arg(long, env = "MUPQBAF_MAX_EVALUATE_ARGUMENTS", default_value_t = 10_000)]
    pub max_evaluate_arguments: usize,
    /// Most relations in one POST /v1/evaluate.
    #[arg(long, env = "MUPQBAF_MAX_EVALUATE_RELATIONS", default_value_t = 50_000)]
    pub max_evaluate_relations: usize,
    /// Most arguments one session may add (add_arguments), over all its change sets.
    #[arg(
        long,
        env = "MUPQBAF_MAX_SESSION_ADDED_ARGUMENTS",
        default_value_t = 1_000
    )]
    pub max_session_added_arguments: usize,
    /// Most relations one session may add (add_relations), over all its change sets.
    #[arg(
        long,
        env = "MUPQBAF_MAX_SESSION_ADDED_RELATIONS",
        default_value_t = 5_000
    )]
    pub max_session_added_relations: usize,
    /// Most explanation topics in one request.
    #[arg(long, env = "MUPQBAF_MAX_TOPICS", default_value_t = 64)]
    pub max_topics: usize,
    /// Most sessions the server keeps; creating one more is refused with 422 (no limit when
    /// absent).
    #[arg(long, env = "MUPQBAF_MAX_SESSIONS")]
    pub max_sessions: Option<u64>,
    /// Estimated bytes of compiled sessions kept in memory (with --session-cache as a count).
    #[arg(long, env = "MUPQBAF_SESSION_CACHE_BYTES", default_value_t = 256 * 1024 * 1024)]
    pub session_cache_bytes: usize,
}

impl LimitArgs {
    fn limits(&self) -> crate::api::limits::Limits {
        crate::api::limits::Limits {
            max_framework_arguments: self.max_framework_arguments,
            max_framework_relations: self.max_framework_relations,
            max_evaluate_arguments: self.max_evaluate_arguments,
            max_evaluate_relations: self.max_evaluate_relations,
            max_session_added_arguments: self.max_session_added_arguments,
            max_session_added_relations: self.max_session_added_relations,
            max_topics: self.max_topics,
            max_sessions: self.max_sessions,
        }
    }
}

/// The connection limits of `serve` (docs/OPERATIONS.md "Limits").
#[derive(Clone, Debug, clap::Args)]
pub struct ConnArgs {
    /// Most HTTP connections open at once; more are answered 503 and closed (lowered to the
    /// open-file limit, ulimit -n, less 128).
    #[arg(long, env = "MUPQBAF_MAX_CONNECTIONS", default_value_t = 1024)]
    pub max_connections: usize,
    /// Most connections one peer address, or one API key, may hold; beyond it the client's own
    /// idle connections are closed first, then new ones are answered 503.
    #[arg(
        long,
        env = "MUPQBAF_MAX_CONNECTIONS_PER_CLIENT",
        default_value_t = 256
    )]
    pub max_connections_per_client: usize,
    /// Seconds a new connection may take to send its first request's headers (at most
    /// --header-read-timeout); then it is closed. Silent sockets cannot hold slots for long.
    #[arg(long, env = "MUPQBAF_FIRST_REQUEST_TIMEOUT", default_value_t = 5)]
    pub first_request_timeout: u64,
    /// Seconds a client may take to send a request's headers (from connecting, or from a later
    /// request's first byte); then the connection is closed.
    #[arg(long, env = "MUPQBAF_HEADER_READ_TIMEOUT", default_value_t = 10)]
    pub header_read_timeout: u64,
    /// Seconds a keep-alive connection may stay idle between requests before it is closed.
    #[arg(long, env = "MUPQBAF_IDLE_TIMEOUT", default_value_t = 60)]
    pub idle_timeout: u64,
    /// Seconds a response write may stay blocked on a client that stopped reading (a live stream
    /// whose client sleeps); then the connection is closed and its stream slot freed.
    #[arg(long, env = "MUPQBAF_WRITE_TIMEOUT", default_value_t = 30)]
    pub write_timeout: u64,
}

impl ConnArgs {
    fn limits(&self) -> super::conn::ConnLimits {
        super::conn::ConnLimits {
            max_connections: self.max_connections.max(1),
            max_connections_per_client: self.max_connections_per_client.max(1),
            first_request_timeout: Duration::from_secs(self.first_request_timeout.max(1)),
            header_read_timeout: Duration::from_secs(self.header_read_timeout.max(1)),
            idle_timeout: Duration::from_secs(self.idle_timeout.max(1)),
            write_timeout: Duration::from_secs(self.write_timeout.max(1)),
        }
        .fitted_to_fd_limit()
    }
}

impl ServeArgs {
    fn config(&self) -> Config {
        let workers = self
            .heavy_workers
            .unwrap_or(Config::default().heavy_workers)
            .max(1);
        Config {
            heavy_workers: workers,
            heavy_queue: self.heavy_queue.unwrap_or(4 * workers),
            shutdown_grace: Duration::from_secs(self.shutdown_grace),
            database: self.database.clone(),
            max_connections: self.database_pool,
            database_statement_timeout: (self.database_statement_timeout > 0)
                .then(|| Duration::from_secs(self.database_statement_timeout)),
            database_tls: self.database_tls.map(|t| {
                let name = clap::ValueEnum::to_possible_value(&t).map(|v| v.get_name().to_string());
                name.unwrap_or_default()
            }),
            body_limit: self.body_limit,
            request_timeout: Duration::from_secs(self.request_timeout.max(1)),
            work_speed: self.work_speed.max(1),
            cors_origins: self.cors_origins.clone(),
            max_patterns: self.max_patterns,
            max_points: self.max_points,
            session_cache: self.session_cache,
            api_keys: self.api_keys.clone(),
            allow_no_keys: self.allow_no_keys,
            connections: self.connections.limits(),
            limits: self.limits.limits(),
            session_cache_bytes: self.limits.session_cache_bytes,
            idempotency_ttl: Duration::from_secs(self.idempotency_ttl),
            max_streams: self.max_streams,
        }
    }
}

fn init_logging(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    // Colours only on a terminal: log files and collectors get plain text.
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Human => builder.init(),
        LogFormat::Json => builder.json().init(),
    }
}

/// Runs the server until SIGINT/SIGTERM.
pub fn serve(args: &ServeArgs) -> ExitCode {
    init_logging(args.log_format);
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            tracing::error!(error = %e, "cannot start the async runtime");
            return ExitCode::FAILURE;
        }
    };
    let result = runtime.block_on(run(args));
    // Dropping a runtime waits for its blocking tasks without limit; stopped computations end
    // within milliseconds, and nothing else may hold the exit up.
    runtime.shutdown_timeout(Duration::from_secs(1));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(error = %e, "server failed");
            ExitCode::FAILURE
        }
    }
}

async fn run(args: &ServeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let config = args.config();
    let state = AppState::open(config.clone()).await?;
    let listener = tokio::net::TcpListener::bind(&args.listen).await?;
    let addr = listener.local_addr()?;
    if let Some(path) = &args.port_file {
        std::fs::write(path, addr.to_string())?;
    }
    let database = super::redacted_database(&config.database);
    tracing::info!(%addr, %database, "mupqbaf listening");
    match state.keys() {
        Some(ring) => {
            tracing::info!(
                keys = ring.current().len(),
                "API keys required (--api-keys)"
            );
            watch_keys(ring.clone());
        }
        None if !addr.ip().is_loopback() => tracing::warn!(
            %addr,
            "no --api-keys: anyone who can reach this address can change decisions and delete sessions"
        ),
        None => {}
    }
    serve_with_grace(listener, state, config.shutdown_grace).await?;
    tracing::info!("stopped");
    Ok(())
}

/// Serves until SIGINT/SIGTERM, then lets in-flight requests finish for up to `grace`; after it,
/// running and queued computations are stopped (their requests answer 503) and the server gives
/// connections two more seconds before it returns anyway.
async fn serve_with_grace(
    listener: tokio::net::TcpListener,
    state: AppState,
    grace: Duration,
) -> std::io::Result<()> {
    let (tx, rx) = tokio::sync::watch::channel(false);
    tokio::spawn(async move {
        super::shutdown_signal().await;
        let _ = tx.send(true);
    });
    let signalled = |mut rx: tokio::sync::watch::Receiver<bool>| async move {
        let _ = rx.wait_for(|stop| *stop).await;
    };
    let serving = super::serve(listener, state.clone(), signalled(rx.clone()));
    tokio::pin!(serving);
    tokio::select! {
        result = &mut serving => return result,
        () = async { signalled(rx).await; tokio::time::sleep(grace).await } => {}
    }
    let workers = state.app().workers();
    tracing::warn!(
        grace_s = grace.as_secs(),
        heavy = workers.admitted(),
        "shutdown grace period over: stopping in-flight computations"
    );
    workers.stop_all();
    match tokio::time::timeout(Duration::from_secs(2), &mut serving).await {
        Ok(result) => result,
        Err(_) => {
            tracing::warn!("connections still open after the grace period; exiting anyway");
            state.app().store().close().await;
            Ok(())
        }
    }
}

/// Re-reads the keys file on SIGHUP; a file that does not load leaves the keys in force.
fn watch_keys(ring: super::auth::KeyRing) {
    #[cfg(unix)]
    tokio::spawn(async move {
        use tokio::signal::unix::{SignalKind, signal};
        let Ok(mut hup) = signal(SignalKind::hangup()) else {
            tracing::error!("cannot listen for SIGHUP: API keys will not be reloaded");
            return;
        };
        while hup.recv().await.is_some() {
            match ring.reload() {
                Ok(n) => tracing::info!(keys = n, "API keys reloaded"),
                Err(e) => tracing::error!(
                    error = %super::error::error_chain(&e),
                    "API keys not reloaded; the previous keys stay in force"
                ),
            }
        }
    });
    #[cfg(not(unix))]
    let _ = ring;
}

/// `mupqbaf healthcheck`: GET /healthz on the server `MUPQBAF_LISTEN` names (a wildcard address
/// means this machine), exiting 0 on 200. Docker's HEALTHCHECK uses it, so the image needs no curl.
pub fn healthcheck(listen: &str) -> ExitCode {
    match probe(listen) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("unhealthy: {e}");
            ExitCode::FAILURE
        }
    }
}

fn probe(listen: &str) -> Result<(), String> {
    let mut addr: SocketAddr = listen
        .to_socket_addrs()
        .map_err(|e| format!("{listen}: {e}"))?
        .next()
        .ok_or_else(|| format!("{listen} resolves to nothing"))?;
    if addr.ip().is_unspecified() {
        addr.set_ip(if addr.is_ipv4() {
            std::net::Ipv4Addr::LOCALHOST.into()
        } else {
            std::net::Ipv6Addr::LOCALHOST.into()
        });
    }
    let timeout = Duration::from_secs(3);
    let mut stream = TcpStream::connect_timeout(&addr, timeout).map_err(|e| e.to_string())?;
    stream
        .set_read_timeout(Some(timeout))
        .map_err(|e| e.to_string())?;
    write!(
        stream,
        "GET /healthz HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    let mut response = String::new();
    stream
        .read_to_string(&mut response)
        .map_err(|e| e.to_string())?;
    let status = response.lines().next().unwrap_or("");
    if status.split_whitespace().nth(1) == Some("200") {
        Ok(())
    } else {
        Err(format!("GET /healthz answered {status:?}"))
    }
}
