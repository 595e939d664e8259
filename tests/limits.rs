//! Connection and request-head limits against the real server (issue 10, items 4 and 7): slow
//! headers are cut off, idle keep-alive connections are closed, connections beyond
//! `--max-connections` are answered 503 and counted, SIGTERM lets an in-flight request finish, and
//! too-long URIs and too-large header sections are 414/431 problem documents. Raw sockets drive the
//! connection tests (reqwest would hide them); every HTTP answer is checked against the OpenAPI
//! document.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::{Duration, Instant};

use mupqbaf::api::limits::Limits;
use mupqbaf::http::Config;
use mupqbaf::http::conn::ConnLimits;
use serde_json::{Value, json};

use crate::support::openapi;
use crate::support::server::Server;

/// A server with these connection limits (tests/support/server.rs).
async fn start(connections: ConnLimits) -> Server {
    start_with(Config {
        connections,
        ..Config::default()
    })
    .await
}

/// A server with `config` on a fresh database.
async fn start_with(config: Config) -> Server {
    Server::builder().config(|_| config).start().await
}

/// One request on a fresh connection (`Connection: close`), checked against the document.
async fn call(server: &Server, method: &str, path: &str, extra_headers: &str) -> Answer {
    send(server, method, path, extra_headers, None).await
}

/// A JSON body sent with `method`.
async fn json(server: &Server, method: &str, path: &str, body: &Value) -> Answer {
    send(server, method, path, "", Some(body)).await
}

/// Writes the request by hand, so a test controls the connection (this file tests the server's
/// connection handling, which a client library would hide).
async fn send(
    server: &Server,
    method: &str,
    path: &str,
    extra_headers: &str,
    body: Option<&Value>,
) -> Answer {
    let addr = server.addr();
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let content = if body.is_empty() {
        String::new()
    } else {
        format!(
            "Content-Type: application/json\r\nContent-Length: {}\r\n",
            body.len()
        )
    };
    let request = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n{content}{extra_headers}\r\n{body}"
    );
    let (method, path) = (method.to_string(), path.to_string());
    tokio::task::spawn_blocking(move || {
        let mut s = connect(addr);
        s.write_all(request.as_bytes()).unwrap();
        let answer = read_answer(&mut s).expect("an answer");
        answer.conforms(&method, &path);
        answer
    })
    .await
    .unwrap()
}

/// A new frailty-repeat session's id (201 asserted).
async fn new_session(server: &Server) -> String {
    let body = json!({"framework": "frailty-repeat"});
    let created = json(server, "POST", "/v1/sessions", &body).await;
    assert_eq!(created.status, 201, "{created:?}");
    created.json()["id"].as_str().unwrap().to_string()
}

async fn metric(server: &Server, line_prefix: &str) -> u64 {
    let m = call(server, "GET", "/metrics", "").await;
    assert_eq!(m.status, 200);
    m.body
        .lines()
        .find_map(|l| l.strip_prefix(line_prefix))
        .unwrap_or_else(|| panic!("no {line_prefix} in /metrics:\n{}", m.body))
        .trim()
        .parse()
        .unwrap()
}

fn connect(addr: SocketAddr) -> TcpStream {
    let s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    s
}

#[derive(Debug)]
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: String,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or(Value::Null)
    }

    fn conforms(&self, method: &str, path: &str) {
        let path = path.split('?').next().unwrap_or(path);
        let content_type = self.header("content-type").unwrap_or("");
        openapi::assert_conforms(method, path, self.status, content_type, &self.body);
    }
}

/// Reads one response (head, then a `Content-Length` body); `None` when the server closed the
/// connection before a response.
fn read_answer(s: &mut TcpStream) -> Option<Answer> {
    let mut buf = Vec::new();
    let mut chunk = [0u8; 8192];
    let head_end = loop {
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        match s.read(&mut chunk) {
            Ok(0) | Err(_) => return None,
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
    };
    let head = String::from_utf8_lossy(&buf[..head_end]).to_string();
    let mut lines = head.split("\r\n");
    let status = lines.next()?.split_whitespace().nth(1)?.parse().ok()?;
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_string(), v.trim().to_string()))
        .collect();
    let length: usize = headers
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    while buf.len() < head_end + length {
        match s.read(&mut chunk) {
            Ok(0) | Err(_) => break,
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
    }
    let body = String::from_utf8_lossy(&buf[head_end..]).to_string();
    Some(Answer {
        status,
        headers,
        body,
    })
}

/// True when the server has closed the connection (EOF or reset) within `within`.
fn closed_within(s: &mut TcpStream, within: Duration) -> bool {
    s.set_read_timeout(Some(within)).unwrap();
    let mut b = [0u8; 64];
    match s.read(&mut b) {
        Ok(0) => true,
        Ok(_) => false,
        Err(e) => !matches!(
            e.kind(),
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
        ),
    }
}

fn limits(max: usize, header_secs: u64, idle_secs: u64) -> ConnLimits {
    ConnLimits {
        max_connections: max,
        header_read_timeout: Duration::from_secs(header_secs),
        idle_timeout: Duration::from_secs(idle_secs),
        ..ConnLimits::default()
    }
}

/// The status of the answer to `GET path` (its first line only: a stream's body never ends).
fn status_of(addr: SocketAddr, path: &str) -> u16 {
    let mut s = connect(addr);
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    s.write_all(format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").as_bytes())
        .unwrap();
    let mut line = Vec::new();
    let mut b = [0u8; 1];
    while !line.ends_with(b"\r\n") && s.read(&mut b).unwrap_or(0) == 1 {
        line.push(b[0]);
    }
    let line = String::from_utf8_lossy(&line).to_string();
    line.split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stream_whose_client_stops_reading_is_closed_and_its_slot_freed() {
    let server = start_with(Config {
        connections: ConnLimits {
            write_timeout: Duration::from_secs(1),
            ..ConnLimits::default()
        },
        max_streams: 1,
        ..Config::default()
    })
    .await;
    // A session with a log of ~300 KB: 60 changes of 16 labels of 250 characters each.
    let id = new_session(&server).await;
    for n in 0..60 {
        let labels: serde_json::Map<String, Value> = (0..16)
            .map(|k| (format!("k{k}"), json!(format!("{n:03}{}", "x".repeat(247)))))
            .collect();
        let r = json(
            &server,
            "PATCH",
            &format!("/v1/sessions/{id}"),
            &json!({"labels": labels}),
        )
        .await;
        assert_eq!(r.status, 200, "{r:?}");
    }
    // A client with a tiny receive window asks for the whole log and reads nothing.
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(2048).unwrap();
    let mut sleeper = socket.connect(server.addr()).await.unwrap();
    let request =
        format!("GET /v1/sessions/{id}/stream?after_version=0 HTTP/1.1\r\nHost: x\r\n\r\n");
    tokio::io::AsyncWriteExt::write_all(&mut sleeper, request.as_bytes())
        .await
        .unwrap();
    // Its status line, and no more: the stream holds the slot from here on.
    let mut line = Vec::new();
    while !line.ends_with(b"\r\n") {
        let mut b = [0u8; 1];
        tokio::io::AsyncReadExt::read_exact(&mut sleeper, &mut b)
            .await
            .unwrap();
        line.push(b[0]);
    }
    assert!(line.starts_with(b"HTTP/1.1 200"), "{line:?}");
    let addr = server.addr();
    let path = format!("/v1/sessions/{id}/stream");
    // The one stream slot is taken, until the blocked write times out and the server lets go.
    let start = Instant::now();
    let mut statuses = Vec::new();
    let freed = loop {
        let p = path.clone();
        let status = tokio::task::spawn_blocking(move || status_of(addr, &p))
            .await
            .unwrap();
        statuses.push(status);
        if status == 200 {
            break start.elapsed();
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "never freed: {statuses:?}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(statuses[0], 503, "the slot was free at once: {statuses:?}");
    assert!(freed >= Duration::from_millis(900), "freed after {freed:?}");
    assert_eq!(
        metric(
            &server,
            "mupqbaf_http_connection_timeouts_total{kind=\"write\"}"
        )
        .await,
        1
    );
    drop(sleeper);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_headers_are_cut_off_at_the_header_read_timeout() {
    let server = start(limits(64, 1, 30)).await;
    let addr = server.addr();
    let cut = tokio::task::spawn_blocking(move || {
        let mut s = connect(addr);
        let start = Instant::now();
        // One byte every 100 ms: the head would take ~6 s, well past the 1 s limit.
        let head = b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaa\r\n\r\n";
        for b in head {
            if s.write_all(&[*b]).is_err() {
                break;
            }
            if closed_within(&mut s, Duration::from_millis(100)) {
                break;
            }
        }
        start.elapsed()
    })
    .await
    .unwrap();
    assert!(
        cut >= Duration::from_millis(900) && cut < Duration::from_secs(4),
        "cut after {cut:?}"
    );
    // A connection that sends nothing at all is closed by the same timeout.
    let silent = tokio::task::spawn_blocking(move || {
        let mut s = connect(addr);
        let start = Instant::now();
        assert!(closed_within(&mut s, Duration::from_secs(5)));
        start.elapsed()
    })
    .await
    .unwrap();
    assert!(silent >= Duration::from_millis(900), "{silent:?}");
    assert_eq!(
        metric(
            &server,
            "mupqbaf_http_connection_timeouts_total{kind=\"header_read\"}"
        )
        .await,
        2
    );
    // The server still answers.
    assert_eq!(call(&server, "GET", "/healthz", "").await.status, 200);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_idle_keep_alive_connection_is_closed_after_the_idle_timeout() {
    let server = start(limits(64, 10, 1)).await;
    let addr = server.addr();
    let idle_for = tokio::task::spawn_blocking(move || {
        let mut s = connect(addr);
        // Requests 600 ms apart keep the connection open past the 1 s idle timeout: idleness is
        // counted from the last response, not from the connection's start.
        for _ in 0..3 {
            s.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
                .unwrap();
            let a = read_answer(&mut s).expect("answered on the kept-alive connection");
            assert_eq!(a.status, 200);
            a.conforms("GET", "/healthz");
            std::thread::sleep(Duration::from_millis(600));
        }
        let start = Instant::now();
        assert!(closed_within(&mut s, Duration::from_secs(5)), "not closed");
        start.elapsed() + Duration::from_millis(600)
    })
    .await
    .unwrap();
    assert!(
        idle_for >= Duration::from_millis(900) && idle_for < Duration::from_secs(3),
        "closed after {idle_for:?} idle"
    );
    assert_eq!(
        metric(
            &server,
            "mupqbaf_http_connection_timeouts_total{kind=\"idle\"}"
        )
        .await,
        1
    );
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn connections_beyond_the_limit_are_answered_503_and_counted() {
    let server = start(limits(8, 30, 30)).await;
    let addr = server.addr();
    // Eight connections mid-request (half a head sent): busy, so none is closed for the ninth
    // (idle ones would be: `a_client_holding_2000_idle_sockets...` in tests/hostile.rs).
    let mut idle: Vec<TcpStream> = (0..8)
        .map(|_| {
            let mut s = connect(addr);
            s.write_all(b"GET /healthz HTTP/1.1\r\n").unwrap();
            s
        })
        .collect();
    // Let the server accept all eight before the ninth arrives.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let refused = call(&server, "GET", "/healthz", "").await;
    assert_eq!(refused.status, 503, "{refused:?}");
    assert_eq!(refused.header("connection"), Some("close"));
    assert_eq!(refused.header("retry-after"), Some("1"));
    let p = refused.json();
    assert_eq!(
        p["type"],
        "https://mupqbaf.org/problems/too-many-connections"
    );
    assert!(p["detail"].as_str().unwrap().contains("--max-connections"));
    // One idle client leaves: the next request is served, and the refusal was counted.
    drop(idle.pop());
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert_eq!(call(&server, "GET", "/healthz", "").await.status, 200);
    assert_eq!(
        metric(
            &server,
            "mupqbaf_http_connections_refused_total{reason=\"max_connections\"}"
        )
        .await,
        1
    );
    assert_eq!(metric(&server, "mupqbaf_http_connections_open").await, 8);
    drop(idle);
    server.stop().await;
}

#[tokio::test]
async fn a_long_uri_is_a_414_and_large_headers_a_431_problem() {
    let server = start(ConnLimits::default()).await;
    let q = "a".repeat(mupqbaf::http::head::MAX_URI_BYTES);
    let long = call(&server, "GET", &format!("/healthz?q={q}"), "").await;
    assert_eq!(long.status, 414, "{long:?}");
    let p = long.json();
    assert_eq!(p["type"], "https://mupqbaf.org/problems/uri-too-long");
    assert_eq!(p["limit"]["name"], "max_uri_bytes");
    assert_eq!(p["limit"]["value"], 8192);
    assert!(p["instance"].is_string(), "{p}");
    // Just under the limit is served.
    let under = "a".repeat(mupqbaf::http::head::MAX_URI_BYTES - "/healthz?q=".len());
    let ok = call(&server, "GET", &format!("/healthz?q={under}"), "").await;
    assert_eq!(ok.status, 200);

    // 17 KiB of headers: above the 16 KiB limit, far below hyper's 64 KiB buffer.
    let big = format!("X-Big: {}\r\n", "b".repeat(17 * 1024));
    let large = call(&server, "GET", "/v1/frameworks", &big).await;
    assert_eq!(large.status, 431, "{large:?}");
    let p = large.json();
    assert_eq!(p["type"], "https://mupqbaf.org/problems/headers-too-large");
    assert_eq!(p["limit"]["name"], "max_header_bytes");
    assert!(p["detail"].as_str().unwrap().contains("16384"));

    let many: String = (0..120).map(|i| format!("X-H{i}: v\r\n")).collect();
    let counted = call(&server, "GET", "/healthz", &many).await;
    assert_eq!(counted.status, 431, "{counted:?}");
    assert_eq!(counted.json()["limit"]["name"], "max_header_fields");
    server.stop().await;
}

/// SIGTERM with a request in flight (its body half sent): the request is answered, the listener
/// closes, and the process exits 0.
#[cfg(unix)]
#[test]
fn sigterm_lets_an_in_flight_request_finish() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let port_file = dir.path().join("port");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .arg("serve")
        .args(["--listen", "127.0.0.1:0", "--port-file"])
        .arg(&port_file)
        .arg("--database")
        .arg(dir.path().join("db.sqlite"))
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let addr = wait_for_port(&port_file);
    let body = br#"{"arguments":[{"id":"a","base_score":0.5},{"id":"b","base_score":0.25}],"relations":[{"type":"attack","from":"b","to":"a"}]}"#;
    let mut s = connect(addr);
    write!(
        s,
        "POST /v1/evaluate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    )
    .unwrap();
    s.write_all(&body[..20]).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    std::thread::sleep(Duration::from_millis(300));
    // Stopped accepting: a new connection is refused.
    assert!(TcpStream::connect(addr).is_err(), "still accepting");
    s.write_all(&body[20..]).unwrap();
    let a = read_answer(&mut s).expect("the in-flight request is answered");
    assert_eq!(a.status, 200, "{a:?}");
    a.conforms("POST", "/v1/evaluate");
    assert!(a.json()["strengths"]["a"].is_number());
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the server did not exit");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{status}");
}

fn wait_for_port(path: &Path) -> SocketAddr {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if let Ok(text) = std::fs::read_to_string(path)
            && let Ok(addr) = text.trim().parse()
        {
            return addr;
        }
        assert!(Instant::now() < deadline, "no port file");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Small limits, so the tests stay small.
fn small_limits() -> Config {
    Config {
        limits: Limits {
            max_framework_arguments: 4,
            max_framework_relations: 3,
            max_evaluate_arguments: 3,
            max_evaluate_relations: 2,
            max_session_added_arguments: 3,
            max_session_added_relations: 3,
            max_topics: 2,
            max_sessions: None,
        },
        ..Config::default()
    }
}

#[tokio::test]
async fn sessions_beyond_max_sessions_are_refused_until_one_is_deleted() {
    let mut config = small_limits();
    config.limits.max_sessions = Some(2);
    let server = start_with(config).await;
    let body = json!({"framework": "frailty-repeat"});
    let first = json(&server, "POST", "/v1/sessions", &body).await;
    assert_eq!(first.status, 201, "{first:?}");
    assert_eq!(
        json(&server, "POST", "/v1/sessions", &body).await.status,
        201
    );
    let refused = json(&server, "POST", "/v1/sessions", &body).await;
    assert_eq!(refused.status, 422, "{refused:?}");
    let p = refused.json();
    assert_eq!(
        p["type"], "https://mupqbaf.org/problems/limit-exceeded",
        "{p}"
    );
    assert_eq!(p["limit"]["name"], "max_sessions", "{p}");
    assert_eq!(p["limit"]["value"], 2, "{p}");
    let listed = call(&server, "GET", "/v1/sessions", "").await;
    assert_eq!(listed.json()["items"].as_array().map(Vec::len), Some(2));
    let path = format!("/v1/sessions/{}", first.json()["id"].as_str().unwrap());
    assert_eq!(call(&server, "DELETE", &path, "").await.status, 204);
    assert_eq!(
        json(&server, "POST", "/v1/sessions", &body).await.status,
        201
    );
    server.stop().await;
}

/// Asserts a 422 `limit-exceeded` naming `field` and the limit `name` = `value`.
fn assert_limit(a: &Answer, field: &str, name: &str, value: u64) {
    assert_eq!(a.status, 422, "{a:?}");
    let p = a.json();
    assert_eq!(
        p["type"], "https://mupqbaf.org/problems/limit-exceeded",
        "{p}"
    );
    assert_eq!(p["field"], field, "{p}");
    assert_eq!(p["limit"]["name"], name, "{p}");
    assert_eq!(p["limit"]["value"], value, "{p}");
}

fn framework(id: &str, arguments: usize, relations: usize) -> Value {
    let args: Vec<Value> = (0..arguments)
        .map(|i| json!({"id": format!("A{i}")}))
        .collect();
    let rels: Vec<Value> = (0..relations)
        .map(|i| json!({"type": "support", "from": format!("A{i}"), "to": "yes"}))
        .collect();
    json!({"id": id, "name": "Limits", "options": [{"id": "yes"}, {"id": "no"}],
           "arguments": args, "relations": rels})
}

#[tokio::test]
async fn a_framework_beyond_a_limit_is_refused_and_not_created() {
    let server = start_with(small_limits()).await;
    // 2 options + 2 arguments = 4, 2 relations: at the limits, accepted.
    let ok = json(&server, "POST", "/v1/frameworks", &framework("fits", 2, 2)).await;
    assert_eq!(ok.status, 201, "{ok:?}");
    let big = json(
        &server,
        "POST",
        "/v1/frameworks",
        &framework("too-many", 3, 2),
    )
    .await;
    assert_limit(&big, "arguments", "max_framework_arguments", 4);
    let missing = call(&server, "GET", "/v1/frameworks/too-many", "").await;
    assert_eq!(missing.status, 404);
    let mut rels = framework("too-many-relations", 2, 2);
    rels["relations"].as_array_mut().unwrap().extend([
        json!({"type": "attack", "from": "A0", "to": "no"}),
        json!({"type": "attack", "from": "A1", "to": "no"}),
    ]);
    let r = json(&server, "POST", "/v1/frameworks", &rels).await;
    assert_limit(&r, "relations", "max_framework_relations", 3);

    // Lengths are fixed limits: a 100,000-character name, a long label and description.
    let mut named = framework("long-name", 1, 1);
    named["name"] = json!("n".repeat(100_000));
    let a = json(&server, "POST", "/v1/frameworks", &named).await;
    assert_limit(&a, "name", "max_name_chars", 256);
    let mut labelled = framework("long-label", 1, 1);
    labelled["arguments"][0]["label"] = json!("l".repeat(257));
    let a = json(&server, "POST", "/v1/frameworks", &labelled).await;
    assert_limit(&a, "arguments[0].label", "max_name_chars", 256);
    assert_eq!(a.json()["argument"], "A0");
    let mut described = framework("long-description", 1, 1);
    described["description"] = json!("d".repeat(4097));
    let a = json(&server, "POST", "/v1/frameworks", &described).await;
    assert_limit(&a, "description", "max_description_chars", 4096);
    let list = call(&server, "GET", "/v1/frameworks", "").await.json();
    let mut ids: Vec<String> = list["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["id"].as_str().map(String::from))
        .collect();
    ids.sort();
    // The built-ins and the one that fits.
    assert_eq!(ids, ["fits", "frailty-repeat", "robot-speed"]);
    server.stop().await;
}

#[tokio::test]
async fn an_evaluation_beyond_a_limit_is_refused() {
    let server = start_with(small_limits()).await;
    let args =
        |n: usize| -> Vec<Value> { (0..n).map(|i| json!({"id": format!("a{i}")})).collect() };
    let ok = json(
        &server,
        "POST",
        "/v1/evaluate",
        &json!({"arguments": args(3),
            "relations": [{"type": "attack", "from": "a1", "to": "a0"}]}),
    )
    .await;
    assert_eq!(ok.status, 200, "{ok:?}");
    let a = json(
        &server,
        "POST",
        "/v1/evaluate",
        &json!({"arguments": args(4)}),
    )
    .await;
    assert_limit(&a, "arguments", "max_evaluate_arguments", 3);
    let a = json(
        &server,
        "POST",
        "/v1/evaluate",
        &json!({"arguments": args(3), "relations": [
            {"type": "attack", "from": "a1", "to": "a0"},
            {"type": "attack", "from": "a2", "to": "a0"},
            {"type": "support", "from": "a2", "to": "a1"}]}),
    )
    .await;
    assert_limit(&a, "relations", "max_evaluate_relations", 2);
    let a = json(
        &server,
        "POST",
        "/v1/evaluate",
        &json!({"arguments": args(3), "explain": true,
            "topics": ["a0", "a1", "a2"]}),
    )
    .await;
    assert_limit(&a, "topics", "max_topics", 2);
    server.stop().await;
}

#[tokio::test]
async fn a_session_may_add_only_so_much_over_all_its_change_sets() {
    let server = start_with(small_limits()).await;
    let path = format!("/v1/sessions/{}", new_session(&server,).await);
    let add = |ids: &[&str]| -> Value {
        let args: Vec<Value> = ids
            .iter()
            .map(|i| json!({"id": i, "owner": "caregiver"}))
            .collect();
        let rels: Vec<Value> = ids
            .iter()
            .map(|i| json!({"type": "attack", "from": i, "to": "CR2"}))
            .collect();
        json!({"add_arguments": args, "add_relations": rels})
    };
    let first = json(&server, "PATCH", &path, &add(&["X1", "X2"])).await;
    assert_eq!(first.status, 200, "{first:?}");
    // Two more would make four added arguments in total, above 3.
    let second = json(&server, "PATCH", &path, &add(&["X3", "X4"])).await;
    assert_limit(&second, "add_arguments", "max_session_added_arguments", 3);
    let mut relations_only = add(&[]);
    relations_only["add_relations"] = json!([
        {"type": "support", "from": "X1", "to": "CR3"},
        {"type": "support", "from": "X2", "to": "CR3"}]);
    let third = json(&server, "PATCH", &path, &relations_only).await;
    assert_limit(&third, "add_relations", "max_session_added_relations", 3);
    // Nothing changed: still version 2 with two added arguments.
    let now = call(&server, "GET", &path, "").await;
    assert_eq!(now.header("etag"), Some("\"2\""));
    let one_more = json(&server, "PATCH", &path, &add(&["X3"])).await;
    assert_eq!(one_more.status, 200, "{one_more:?}");
    server.stop().await;
}
