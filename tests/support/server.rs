//! The test server every HTTP test module shares, so a change to how the server starts or how a
//! response is checked is made once.
//!
//! - [`Server`]: the real server (`mupqbaf::http::serve`) in this process on 127.0.0.1:0, on a
//!   real database ([`TestDb`], SQLite or PostgreSQL as the run says), started through a
//!   [`Builder`] (settings, a database the test keeps, a wrapped store, another client),
//!   restarted on the same database, stopped gracefully.
//! - [`Reply`]: a response read whole (status, headers, body as text and as JSON) and checked
//!   against the committed OpenAPI document (tests/support/openapi.rs).
//! - [`Process`]: the `mupqbaf serve` binary as a child process, for tests that signal or kill it
//!   or read its CPU time.

use std::fs::File;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use mupqbaf::app::store::SessionStore;
use mupqbaf::http::auth::KeyRing;
use mupqbaf::http::{AppState, Config};
use reqwest::header::HeaderMap;
use reqwest::{Client, Method, RequestBuilder, StatusCode};
use serde::Serialize;
use serde_json::Value;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

use crate::support::database::TestDb;
use crate::support::openapi;

/// Wraps the opened store before the server takes it (e.g. a store whose commits are slow).
type Wrap = Box<dyn FnOnce(Arc<dyn SessionStore>) -> Arc<dyn SessionStore>>;

/// Where a server's database lives.
enum Database {
    /// A fresh database the server owns; dropped (on PostgreSQL: dropped there too) with it.
    Owned(TestDb),
    /// A database the test keeps, e.g. a fixture's copy or one it restarts a server on by name.
    At(PathBuf),
}

impl Database {
    fn path(&self) -> &Path {
        match self {
            Database::Owned(db) => db.path(),
            Database::At(path) => path,
        }
    }
}

/// How a [`Server`] starts; [`Server::builder`] makes one with the defaults.
pub struct Builder {
    config: Config,
    database: Option<Database>,
    wrap: Option<Wrap>,
    client: Option<Client>,
}

impl Builder {
    /// The server's settings, changed from `Config::default()` by `change`. Its `database` is
    /// always the builder's ([`Builder::on`], [`Builder::at`], else a fresh one).
    pub fn config(mut self, change: impl FnOnce(Config) -> Config) -> Self {
        self.config = change(self.config);
        self
    }

    /// Runs on `db`, which the server then owns (a restart hands it on).
    pub fn on(mut self, db: TestDb) -> Self {
        self.database = Some(Database::Owned(db));
        self
    }

    /// Runs on the database `path` names, which the test keeps.
    pub fn at(mut self, path: &Path) -> Self {
        self.database = Some(Database::At(path.to_path_buf()));
        self
    }

    /// Opens the store itself and hands `wrap` the store to wrap before the server takes it.
    pub fn store(
        mut self,
        wrap: impl FnOnce(Arc<dyn SessionStore>) -> Arc<dyn SessionStore> + 'static,
    ) -> Self {
        self.wrap = Some(Box::new(wrap));
        self
    }

    /// Sends the requests of [`Server::get`] and the like with `client` (e.g. one that does not
    /// follow redirects).
    pub fn client(mut self, client: Client) -> Self {
        self.client = Some(client);
        self
    }

    pub async fn start(self) -> Server {
        let database = self
            .database
            .unwrap_or_else(|| Database::Owned(TestDb::new()));
        let config = Config {
            database: database.path().to_path_buf(),
            ..self.config
        };
        let state = match self.wrap {
            None => AppState::open(config.clone())
                .await
                .expect("the server starts"),
            Some(wrap) => {
                let settings = mupqbaf::store::PgSettings {
                    pool_size: 4,
                    ..Default::default()
                };
                let store = mupqbaf::store::open(&config.database, &settings)
                    .await
                    .expect("the store opens");
                AppState::with_store(wrap(store), config.clone())
                    .await
                    .expect("the server starts")
            }
        };
        let keys = state.keys().cloned();
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
            .await
            .expect("a loopback port");
        let addr = listener.local_addr().expect("the bound address");
        let (tx, rx) = oneshot::channel::<()>();
        let task = tokio::spawn(mupqbaf::http::serve(listener, state, async {
            let _ = rx.await;
        }));
        Server {
            base: format!("http://{addr}"),
            addr,
            client: self.client.unwrap_or_default(),
            config,
            keys,
            stop: Some(tx),
            task,
            database,
        }
    }
}

/// The real server in this process; dropping it starts a graceful shutdown.
pub struct Server {
    base: String,
    addr: SocketAddr,
    client: Client,
    /// What it was started with (for [`Server::restart`]).
    config: Config,
    /// The API keys in force, when `config.api_keys` names a file.
    keys: Option<KeyRing>,
    stop: Option<oneshot::Sender<()>>,
    task: JoinHandle<std::io::Result<()>>,
    /// Last, so a server dropped unstopped has been told to stop before its database goes.
    database: Database,
}

impl Server {
    /// A server with the default settings on a fresh database.
    pub async fn start() -> Self {
        Self::builder().start().await
    }

    pub fn builder() -> Builder {
        Builder {
            config: Config::default(),
            database: None,
            wrap: None,
            client: None,
        }
    }

    /// Stops the server and starts it again with the same settings on the same database.
    pub async fn restart(self) -> Self {
        let (config, client) = (self.config.clone(), self.client.clone());
        let database = self.stopped().await;
        Builder {
            config,
            database: Some(database),
            wrap: None,
            client: Some(client),
        }
        .start()
        .await
    }

    /// Asks the server to stop and returns at once; [`Server::stop`] then waits for it.
    pub fn begin_stop(&mut self) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
    }

    /// Graceful shutdown; returns once the server has closed the database.
    pub async fn stop(self) {
        self.stopped().await;
    }

    async fn stopped(mut self) -> Database {
        self.begin_stop();
        (&mut self.task)
            .await
            .expect("the server task ends")
            .expect("the server stops cleanly");
        self.database
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The client the helpers below send with, for requests they do not cover (a stream, a body
    /// that is not JSON).
    pub fn client(&self) -> &Client {
        &self.client
    }

    /// The API keys in force (a test reloads them as SIGHUP would).
    pub fn keys(&self) -> Option<&KeyRing> {
        self.keys.as_ref()
    }

    /// The database the server owns (not one given by [`Builder::at`]).
    pub fn db(&self) -> &TestDb {
        match &self.database {
            Database::Owned(db) => db,
            Database::At(path) => panic!("the test keeps the database {}", path.display()),
        }
    }

    /// A request to `path`, to finish and send with [`Reply::send`].
    pub fn request(&self, method: Method, path: &str) -> RequestBuilder {
        self.client.request(method, self.url(path))
    }

    pub async fn get(&self, path: &str) -> Reply {
        Reply::send(self.request(Method::GET, path)).await
    }

    pub async fn post(&self, path: &str, body: impl Serialize) -> Reply {
        Reply::send(self.request(Method::POST, path).json(&body)).await
    }

    pub async fn patch(&self, path: &str, body: impl Serialize) -> Reply {
        Reply::send(self.request(Method::PATCH, path).json(&body)).await
    }

    /// PATCH with `If-Match: if_match`.
    pub async fn patch_if(&self, path: &str, body: impl Serialize, if_match: &str) -> Reply {
        let req = self
            .request(Method::PATCH, path)
            .header("if-match", if_match);
        Reply::send(req.json(&body)).await
    }

    /// `method path` with a JSON body when given.
    pub async fn send(&self, method: Method, path: &str, body: Option<Value>) -> Reply {
        self.send_with(method, path, body, &[]).await
    }

    /// [`Server::send`] with request headers.
    pub async fn send_with(
        &self,
        method: Method,
        path: &str,
        body: Option<Value>,
        headers: &[(&str, &str)],
    ) -> Reply {
        let mut req = self.request(method, path);
        for (name, value) in headers {
            req = req.header(*name, *value);
        }
        if let Some(b) = body {
            req = req.json(&b);
        }
        Reply::send(req).await
    }
}

/// A response read whole, with what the committed OpenAPI document says of it.
pub struct Reply {
    pub status: StatusCode,
    pub headers: HeaderMap,
    /// The body as JSON; `Null` when it is not JSON.
    pub body: Value,
    pub text: String,
    conformance: Result<(), String>,
}

impl Reply {
    /// Sends the request and reads the reply, which must conform to the committed OpenAPI document
    /// (status documented for the operation, content type and body as its schema says).
    pub async fn send(req: RequestBuilder) -> Self {
        let reply = Self::read(req).await;
        if let Err(msg) = &reply.conformance {
            panic!("{msg}");
        }
        reply
    }

    /// Sends the request and reads the reply without failing on a mismatch with the document;
    /// [`Reply::conformance`] says whether it conforms.
    pub async fn read(req: RequestBuilder) -> Self {
        let (client, req) = req.build_split();
        let req = req.expect("the request builds");
        let method = req.method().clone();
        let sent = record::enabled().then(|| record::Sent::of(&req));
        let path = match req.url().query() {
            Some(q) => format!("{}?{q}", req.url().path()),
            None => req.url().path().to_string(),
        };
        let r = client.execute(req).await.expect("the server answers");
        let status = r.status();
        let headers = r.headers().clone();
        let content_type = headers
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        // A live stream never ends: its status and media type are the answer, and its body is
        // checked as the text it is (an SSE comment line stands for it).
        let text = if content_type.starts_with("text/event-stream") {
            ":\n\n".to_string()
        } else {
            r.text().await.expect("the body reads")
        };
        if let Some(sent) = sent {
            record::exchange(sent, status, &headers, &text);
        }
        let conformance = openapi::conformance(
            method.as_str(),
            &path,
            status.as_u16(),
            &content_type,
            &text,
        );
        Reply {
            status,
            headers,
            body: serde_json::from_str(&text).unwrap_or(Value::Null),
            text,
            conformance,
        }
    }

    /// `Err` lists how the reply differs from the document.
    pub fn conformance(&self) -> Result<(), String> {
        self.conformance.clone()
    }

    /// The header's value; empty when it is missing.
    pub fn header(&self, name: &str) -> &str {
        self.headers
            .get(name)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
    }

    pub fn etag(&self) -> Option<&str> {
        self.headers.get("etag").and_then(|v| v.to_str().ok())
    }

    /// `Idempotent-Replayed: true`: the answer is a remembered one.
    pub fn replayed(&self) -> bool {
        self.header("idempotent-replayed") == "true"
    }

    /// Asserts 200 and returns the JSON body.
    #[track_caller]
    pub fn ok(&self) -> &Value {
        assert_eq!(self.status, StatusCode::OK, "{}", self.text);
        &self.body
    }

    /// Asserts 200 with this content type and returns the body's text.
    #[track_caller]
    pub fn ok_text(&self, content_type: &str) -> &str {
        assert_eq!(self.status, StatusCode::OK, "{}", self.text);
        assert_eq!(self.header("content-type"), content_type);
        &self.text
    }

    /// Asserts a whole problem document with this status (RFC 9457 members, its content type, the
    /// request id as its `instance`) and returns it.
    #[track_caller]
    pub fn problem(&self, status: u16) -> &Value {
        assert_eq!(self.status.as_u16(), status, "{}", self.text);
        assert_eq!(self.header("content-type"), "application/problem+json");
        assert_eq!(self.body["status"], status);
        assert!(self.body["type"].as_str().unwrap().starts_with("https://"));
        assert!(!self.body["title"].as_str().unwrap().is_empty());
        assert!(!self.body["detail"].as_str().unwrap().is_empty());
        // Every problem names its occurrence: the request id the response header repeats.
        assert!(!self.header("x-request-id").is_empty());
        assert_eq!(self.body["instance"], self.header("x-request-id"));
        &self.body
    }

    /// [`Reply::problem`] naming the request's `field` (a JSON path or a parameter).
    #[track_caller]
    pub fn problem_at(&self, status: u16, field: &str) -> &Value {
        let body = self.problem(status);
        assert_eq!(body["field"], field, "{}", self.text);
        body
    }

    /// [`Reply::problem`] of the problem type `https://mupqbaf.org/problems/{slug}`.
    #[track_caller]
    pub fn problem_type(&self, status: u16, slug: &str) -> &Value {
        let body = self.problem(status);
        let kind = format!("https://mupqbaf.org/problems/{slug}");
        assert_eq!(body["type"], kind, "{}", self.text);
        body
    }
}

/// Generous for a loaded two-core CI machine; a normal start takes well under a second.
const PROCESS_STARTUP: Duration = Duration::from_secs(60);

/// Numbers the files of the processes this test binary starts, so none shares a port file or log.
static PROCESSES: AtomicUsize = AtomicUsize::new(0);

/// `mupqbaf serve` as a child process; killed (SIGKILL) when dropped.
pub struct Process {
    child: Child,
    base: String,
    log: PathBuf,
}

impl Process {
    /// Starts `mupqbaf serve --listen 127.0.0.1:0 --database db` with the `extra` flags, its port
    /// file and log (`RUST_LOG=warn`) in `dir`, and waits until `/readyz` answers 200.
    pub async fn start(dir: &Path, db: &Path, extra: &[&str]) -> Self {
        let n = PROCESSES.fetch_add(1, Ordering::Relaxed);
        let port_file = dir.join(format!("port-{n}"));
        let log = dir.join(format!("server-{n}.log"));
        let child = Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
            .arg("serve")
            .args(["--listen", "127.0.0.1:0", "--port-file"])
            .arg(&port_file)
            .arg("--database")
            .arg(db)
            .args(extra)
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(File::create(&log).expect("log file"))
            .spawn()
            .expect("the mupqbaf binary starts");
        let mut process = Process {
            child,
            base: String::new(),
            log,
        };
        let deadline = Instant::now() + PROCESS_STARTUP;
        // The port file is written once the socket is bound (not atomically: parse until whole).
        let addr = loop {
            if let Some(status) = process.try_wait() {
                panic!(
                    "the server exited ({status}) before listening:\n{}",
                    process.log_text()
                );
            }
            if let Ok(text) = std::fs::read_to_string(&port_file)
                && let Ok(addr) = text.trim().parse::<SocketAddr>()
            {
                break addr;
            }
            assert!(
                Instant::now() < deadline,
                "no port file after {PROCESS_STARTUP:?}:\n{}",
                process.log_text()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        };
        assert!(addr.ip().is_loopback(), "{addr}");
        process.base = format!("http://{addr}");
        let http = Client::new();
        loop {
            if let Ok(r) = http.get(process.url("/readyz")).send().await
                && r.status() == StatusCode::OK
            {
                break;
            }
            assert!(
                Instant::now() < deadline,
                "not ready after {PROCESS_STARTUP:?}:\n{}",
                process.log_text()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        process
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// CPU seconds the process has used (user + system), from `/proc/<pid>/stat` (Linux).
    pub fn cpu_seconds(&self) -> f64 {
        let stat =
            std::fs::read_to_string(format!("/proc/{}/stat", self.pid())).expect("/proc stat");
        // Fields after the command name, which is in parentheses and may hold spaces.
        let rest = &stat[stat.rfind(')').expect("comm") + 2..];
        let fields: Vec<&str> = rest.split_whitespace().collect();
        let ticks: f64 =
            fields[11].parse::<f64>().expect("utime") + fields[12].parse::<f64>().expect("stime");
        ticks / 100.0 // USER_HZ is 100 on Linux
    }

    /// The exit status once the process has exited.
    pub fn try_wait(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().expect("the child's status")
    }

    /// SIGKILL (`Child::kill`), and reaps the process.
    pub fn kill(&mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().expect("the killed server is reaped");
    }

    /// The last 4000 bytes of its log, for failure messages.
    pub fn log_text(&self) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let start = text.len().saturating_sub(4000);
        let start = (start..text.len())
            .find(|&i| text.is_char_boundary(i))
            .unwrap_or(0);
        text[start..].to_string()
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// With `MUPQBAF_HTTP_RECORD=<file>` set, every exchange [`Reply::read`] makes is appended to that
/// file as one JSON line (request method, URL, headers and body; response status, headers and
/// body), so that a second, independent validator checks them against the document too, headers
/// included (`.ci/openapi-core.sh`, with openapi-core). Several test processes may append to one
/// file: each line is written whole in one call on a file opened for appending.
mod record {
    use std::fs::{File, OpenOptions};
    use std::io::Write as _;
    use std::sync::{Mutex, OnceLock};

    use reqwest::header::HeaderMap;
    use reqwest::{Request, StatusCode};
    use serde_json::{Value, json};

    /// The variable naming the file.
    const VAR: &str = "MUPQBAF_HTTP_RECORD";

    fn file() -> &'static Option<Mutex<File>> {
        static FILE: OnceLock<Option<Mutex<File>>> = OnceLock::new();
        FILE.get_or_init(|| {
            let path = std::env::var_os(VAR)?;
            let f = OpenOptions::new()
                .create(true)
                .append(true)
                .open(&path)
                .unwrap_or_else(|e| {
                    panic!(
                        "{VAR}={} does not open: {e}",
                        std::path::Path::new(&path).display()
                    )
                });
            Some(Mutex::new(f))
        })
    }

    pub fn enabled() -> bool {
        file().is_some()
    }

    /// What was sent, taken before the request is consumed.
    pub struct Sent(Value);

    impl Sent {
        pub fn of(req: &Request) -> Self {
            let body = req
                .body()
                .and_then(|b| b.as_bytes())
                .map(|b| String::from_utf8_lossy(b).into_owned());
            Sent(json!({
                "method": req.method().as_str(),
                "url": req.url().as_str(),
                "request_headers": pairs(req.headers()),
                "request_body": body,
            }))
        }
    }

    fn pairs(headers: &HeaderMap) -> Vec<(String, String)> {
        headers
            .iter()
            .map(|(k, v)| {
                (
                    k.as_str().to_string(),
                    String::from_utf8_lossy(v.as_bytes()).into_owned(),
                )
            })
            .collect()
    }

    /// Appends one exchange. A live stream's body is not read (it never ends): `stream` says so,
    /// and its body is the SSE comment line that stands for it in [`super::Reply`].
    pub fn exchange(sent: Sent, status: StatusCode, headers: &HeaderMap, text: &str) {
        let Some(file) = file() else { return };
        let mut line = sent.0;
        let stream = headers
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .is_some_and(|c| c.starts_with("text/event-stream"));
        line["status"] = json!(status.as_u16());
        line["headers"] = json!(pairs(headers));
        line["body"] = json!(text);
        line["stream"] = json!(stream);
        let mut bytes = line.to_string().into_bytes();
        bytes.push(b'\n');
        let mut f = file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(&bytes)
            .unwrap_or_else(|e| panic!("{VAR}: an exchange does not write: {e}"));
    }
}
