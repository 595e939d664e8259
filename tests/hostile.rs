//! Hostile clients (issue 22): one client holding thousands of sockets cannot fail another's
//! requests; peers and keys hold only their share; hyper's own refusals are problem documents;
//! streams share their log reads; a revoked key's streams end; every body is read strictly
//! (repeated keys, structs written as arrays); `HEAD` needs what `GET` needs.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use mupqbaf::http::conn::ConnLimits;
use mupqbaf::http::{AppState, Config};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpSocket, TcpStream};
use tokio::sync::oneshot;

/// A server on 127.0.0.1:0 in this process, with a temporary SQLite file.
struct Server {
    addr: SocketAddr,
    base: String,
    state: AppState,
    stop: Option<oneshot::Sender<()>>,
    task: tokio::task::JoinHandle<std::io::Result<()>>,
    _dir: tempfile::TempDir,
}

impl Server {
    async fn start(connections: ConnLimits) -> Self {
        Self::start_with(
            Config {
                connections,
                ..Config::default()
            },
            tempfile::tempdir().unwrap(),
        )
        .await
    }

    async fn start_with(config: Config, dir: tempfile::TempDir) -> Self {
        let config = Config {
            database: dir.path().join("hostile.db"),
            ..config
        };
        let state = AppState::open(config).await.expect("database opens");
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let (tx, rx) = oneshot::channel::<()>();
        let task = tokio::spawn(mupqbaf::http::serve(listener, state.clone(), async {
            let _ = rx.await;
        }));
        Server {
            addr,
            base: format!("http://{addr}"),
            state,
            stop: Some(tx),
            task,
            _dir: dir,
        }
    }

    async fn stop(mut self) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        let _ = tokio::time::timeout(Duration::from_secs(10), self.task).await;
    }
}

/// A connection to `addr` from the loopback address `from` (127.0.0.x: another peer).
async fn connect_from(from: [u8; 4], addr: SocketAddr) -> std::io::Result<TcpStream> {
    let socket = TcpSocket::new_v4()?;
    socket.bind(SocketAddr::from((from, 0)))?;
    socket.connect(addr).await
}

/// Sends a raw request and reads the answer's head and body (until `Connection: close` ends it
/// or the body's `Content-Length` has arrived); `(status, head, body)`.
async fn raw(stream: &mut TcpStream, request: &[u8]) -> (u16, String, String) {
    let _ = stream.write_all(request).await;
    let mut buf = Vec::new();
    let mut chunk = [0u8; 16 * 1024];
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let text = String::from_utf8_lossy(&buf).to_string();
        if let Some(end) = text.find("\r\n\r\n") {
            let head = text[..end].to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length: "))
                .and_then(|n| n.trim().parse::<usize>().ok());
            if length.is_some_and(|n| buf.len() >= end + 4 + n) {
                break;
            }
        }
        let left = deadline.saturating_duration_since(Instant::now());
        match tokio::time::timeout(left, stream.read(&mut chunk)).await {
            Ok(Ok(n)) if n > 0 => buf.extend_from_slice(&chunk[..n]),
            _ => break,
        }
    }
    let text = String::from_utf8_lossy(&buf).to_string();
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, head.to_string(), body.to_string())
}

const HEALTHZ: &[u8] = b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";

async fn metric(base: &str, name: &str, key: Option<&str>) -> u64 {
    let mut req = reqwest::Client::new().get(format!("{base}/metrics"));
    if let Some(k) = key {
        req = req.bearer_auth(k);
    }
    let text = req.send().await.unwrap().text().await.unwrap();
    text.lines()
        .find_map(|l| l.strip_prefix(name))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {text}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_holding_2000_idle_sockets_cannot_fail_another_clients_requests() {
    let server = Server::start(ConnLimits::default()).await;
    let addr = server.addr;
    // The hostile client: 2,000 sockets from eight loopback addresses, half of them after one
    // request (idle keep-alive), half silent; more than the server's 1,024 connections.
    let mut held = Vec::new();
    for i in 0..2000u32 {
        let from = [127, 0, 0, 2 + (i % 8) as u8];
        let Ok(mut s) = connect_from(from, addr).await else {
            continue;
        };
        if i % 2 == 0 {
            let _ = s.write_all(HEALTHZ).await;
            let mut b = [0u8; 1024];
            let _ = tokio::time::timeout(Duration::from_millis(200), s.read(&mut b)).await;
        }
        held.push(s);
    }
    // The other client: 100 requests, each on a new connection (each must be admitted).
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(0)
        .build()
        .unwrap();
    let mut statuses = Vec::new();
    for _ in 0..100 {
        let r = client
            .get(format!("{}/v1/frameworks", server.base))
            .send()
            .await;
        statuses.push(r.map(|r| r.status().as_u16()).unwrap_or(0));
    }
    let answered = statuses.iter().filter(|s| (200..300).contains(*s)).count();
    assert_eq!(answered, 100, "{statuses:?}");
    // The room was made by closing the hostile client's idle connections.
    assert!(
        metric(
            &server.base,
            "mupqbaf_http_connections_evicted_total ",
            None
        )
        .await
            >= 100
    );
    drop(held);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_peer_at_its_share_closes_its_own_idle_connections_then_is_refused_with_a_problem() {
    let server = Server::start(ConnLimits {
        max_connections_per_client: 4,
        ..ConnLimits::default()
    })
    .await;
    let addr = server.addr;
    let peer = [127, 0, 0, 20];
    // Four idle keep-alive connections: a fifth is served, closing the oldest.
    let mut idle = Vec::new();
    for _ in 0..4 {
        let mut s = connect_from(peer, addr).await.unwrap();
        assert_eq!(raw(&mut s, HEALTHZ).await.0, 200);
        idle.push(s);
    }
    let mut fifth = connect_from(peer, addr).await.unwrap();
    assert_eq!(raw(&mut fifth, HEALTHZ).await.0, 200);
    // One of the four idle ones was closed for it (generous timeouts: the machine may be busy).
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut closed = Vec::new();
    for (i, s) in idle.iter_mut().enumerate() {
        let mut b = [0u8; 16];
        let read = tokio::time::timeout(Duration::from_millis(500), s.read(&mut b)).await;
        if matches!(read, Ok(Ok(0)) | Ok(Err(_))) {
            closed.push(i);
        }
    }
    assert_eq!(closed.len(), 1, "closed: {closed:?}");
    assert_eq!(
        metric(
            &server.base,
            "mupqbaf_http_connections_evicted_total ",
            None
        )
        .await,
        1
    );
    drop(idle);
    drop(fifth);
    tokio::time::sleep(Duration::from_millis(200)).await;
    // Four connections mid-request (busy: never closed for another): the fifth is refused.
    let mut busy = Vec::new();
    for _ in 0..4 {
        let mut s = connect_from(peer, addr).await.unwrap();
        s.write_all(b"GET /healthz HTTP/1.1\r\n").await.unwrap();
        busy.push(s);
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let mut refused = connect_from(peer, addr).await.unwrap();
    let (status, head, body) = raw(&mut refused, HEALTHZ).await;
    assert_eq!(status, 503, "{head}");
    assert!(head.contains("application/problem+json"), "{head}");
    let p: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(
        p["type"],
        "https://mupqbaf.org/problems/too-many-connections"
    );
    assert!(
        p["detail"]
            .as_str()
            .unwrap()
            .contains("--max-connections-per-client")
    );
    // Another peer is served meanwhile.
    let mut other = connect_from([127, 0, 0, 21], addr).await.unwrap();
    assert_eq!(raw(&mut other, HEALTHZ).await.0, 200);
    let refusals = metric(
        &server.base,
        "mupqbaf_http_connections_refused_total{reason=\"max_connections_per_client\"} ",
        None,
    )
    .await;
    assert_eq!(refusals, 1);
    drop(busy);
    server.stop().await;
}

#[tokio::test]
async fn a_silent_connection_is_closed_at_the_first_request_timeout() {
    let server = Server::start(ConnLimits {
        first_request_timeout: Duration::from_secs(1),
        header_read_timeout: Duration::from_secs(30),
        ..ConnLimits::default()
    })
    .await;
    let mut s = TcpStream::connect(server.addr).await.unwrap();
    let start = Instant::now();
    let mut b = [0u8; 16];
    let read = tokio::time::timeout(Duration::from_secs(5), s.read(&mut b)).await;
    assert!(matches!(read, Ok(Ok(0)) | Ok(Err(_))), "{read:?}");
    let took = start.elapsed();
    assert!(
        took >= Duration::from_millis(900) && took < Duration::from_secs(3),
        "{took:?}"
    );
    server.stop().await;
}

#[tokio::test]
async fn heads_hyper_cannot_read_are_answered_with_problem_documents() {
    let server = Server::start(ConnLimits::default()).await;
    // A 70 KiB target: beyond hyper's read buffer.
    let target = format!("/healthz?q={}", "a".repeat(70 * 1024));
    let mut s = TcpStream::connect(server.addr).await.unwrap();
    let request = format!("GET {target} HTTP/1.1\r\nHost: x\r\n\r\n");
    let (status, head, body) = raw(&mut s, request.as_bytes()).await;
    assert!(status == 414 || status == 431, "{head}");
    assert!(head.contains("application/problem+json"), "{head}");
    let p: Value = serde_json::from_str(&body).unwrap_or_else(|_| panic!("{head}\n{body}"));
    assert_eq!(p["status"], status);
    // 250 header fields: beyond hyper's table.
    let fields: String = (0..250).map(|i| format!("X-F{i}: v\r\n")).collect();
    let mut s = TcpStream::connect(server.addr).await.unwrap();
    let request = format!("GET /healthz HTTP/1.1\r\nHost: x\r\n{fields}\r\n");
    let (status, head, body) = raw(&mut s, request.as_bytes()).await;
    assert_eq!(status, 431, "{head}");
    let p: Value = serde_json::from_str(&body).unwrap_or_else(|_| panic!("{head}\n{body}"));
    assert_eq!(p["type"], "https://mupqbaf.org/problems/headers-too-large");
    assert_eq!(p["limit"]["name"], "max_header_fields");
    // The server still serves.
    let mut s = TcpStream::connect(server.addr).await.unwrap();
    assert_eq!(raw(&mut s, HEALTHZ).await.0, 200);
    server.stop().await;
}

async fn send_raw(base: &str, method: &str, path: &str, body: &str) -> (u16, Value) {
    let r = reqwest::Client::new()
        .request(method.parse().unwrap(), format!("{base}{path}"))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or(Value::Null))
}

#[tokio::test]
async fn repeated_keys_and_structs_as_arrays_are_refused_in_every_body() {
    let server = Server::start(ConnLimits::default()).await;
    let base = &server.base;
    let (status, created) = send_raw(
        base,
        "POST",
        "/v1/sessions",
        r#"{"framework": "frailty-repeat"}"#,
    )
    .await;
    assert_eq!(status, 201, "{created}");
    let session = format!("/v1/sessions/{}", created["id"].as_str().unwrap());
    let cases = [
        (
            "POST",
            "/v1/sessions",
            r#"{"framework": "frailty-repeat", "labels": {"room": "3B", "room": "4A"}}"#,
            "labels.room",
        ),
        (
            "POST",
            "/v1/sessions",
            r#"{"framework": "frailty-repeat", "preferences": {"caregiver": {"r": "+", "r": "-"}}}"#,
            "preferences.caregiver.r",
        ),
        (
            "PATCH",
            session.as_str(),
            r#"{"activate": ["T3"], "actor": "a", "actor": "b"}"#,
            "actor",
        ),
        (
            "PATCH",
            session.as_str(),
            r#"{"base_scores": {"T3": 0.2, "T3": 0.9}}"#,
            "base_scores.T3",
        ),
        (
            "POST",
            "/v1/frameworks",
            r#"{"id": "dup", "id": "dup-2", "name": "Dup"}"#,
            "id",
        ),
        (
            "POST",
            "/v1/evaluate",
            r#"{"arguments": [{"id": "a", "id": "b"}]}"#,
            "arguments[0].id",
        ),
        (
            "POST",
            "/v1/interactions",
            r#"{"features": {"speed": {"framework": "robot-speed", "framework": "x"}}}"#,
            "features.speed.framework",
        ),
        // An argument written as an array, which serde reads as a struct's fields in order.
        (
            "POST",
            "/v1/evaluate",
            r#"{"arguments": [["a"]]}"#,
            "arguments[0]",
        ),
    ];
    for (method, path, body, field) in cases {
        let (status, p) = send_raw(base, method, path, body).await;
        assert_eq!(status, 422, "{method} {path} {body}: {p}");
        assert_eq!(p["field"], field, "{method} {path} {body}: {p}");
        assert_eq!(
            p["type"], "https://mupqbaf.org/problems/invalid-value",
            "{p}"
        );
    }
    // Nothing was created or changed by them.
    let (_, now) = send_raw(base, "GET", &session, "").await;
    assert_eq!(now["version"], 1, "{now}");
    server.stop().await;
}

fn keys_file(path: &std::path::Path, keys: &[(&str, &str, &str)]) {
    let list: Vec<Value> = keys
        .iter()
        .map(|(name, role, key)| {
            let digest: String = Sha256::digest(key.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            json!({"name": name, "role": role, "key_sha256": digest})
        })
        .collect();
    std::fs::write(path, serde_json::to_string(&list).unwrap()).unwrap();
}

async fn with_keys(keys: &[(&str, &str, &str)]) -> (Server, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keys.json");
    keys_file(&path, keys);
    let config = Config {
        api_keys: Some(path.clone()),
        ..Config::default()
    };
    (Server::start_with(config, dir).await, path)
}

/// A frailty-repeat session with `labels`, created with `key`; its id.
async fn create_session(base: &str, key: Option<&str>, labels: Value) -> String {
    let body = json!({"framework": "frailty-repeat", "labels": labels});
    create(&format!("{base}/v1/sessions"), key, body).await
}

/// POSTs `body` to the collection `url` with `key`; the created resource's id.
async fn create(url: &str, key: Option<&str>, body: Value) -> String {
    let mut req = reqwest::Client::new().post(url).json(&body);
    if let Some(k) = key {
        req = req.bearer_auth(k);
    }
    let created: Value = req.send().await.unwrap().json().await.unwrap();
    created["id"].as_str().expect("created").to_string()
}

const KEYS: [(&str, &str, &str); 3] = [
    ("robot-7", "robot", "robot-key"),
    ("nurse-ana", "clinician", "nurse-key"),
    ("ops", "admin", "admin-key"),
];

#[tokio::test]
async fn a_revoked_keys_stream_ends_within_a_second_of_the_reload() {
    let (server, path) = with_keys(&KEYS).await;
    let c = reqwest::Client::new();
    let id = create_session(&server.base, Some("robot-key"), json!({})).await;
    let mut nurse = c
        .get(format!("{}/v1/sessions/{id}/stream", server.base))
        .bearer_auth("nurse-key")
        .send()
        .await
        .unwrap();
    assert_eq!(nurse.status(), 200);
    let mut ops = c
        .get(format!("{}/v1/stream", server.base))
        .bearer_auth("admin-key")
        .send()
        .await
        .unwrap();
    assert_eq!(ops.status(), 200);
    // The nurse's key is removed; the others stay.
    keys_file(&path, &[KEYS[0], KEYS[2]]);
    let ring = server.state.keys().unwrap().clone();
    let reloaded = Instant::now();
    assert_eq!(ring.reload().unwrap(), 2);
    let mut text = String::new();
    let ended = tokio::time::timeout(Duration::from_secs(1), async {
        while let Ok(Some(chunk)) = nurse.chunk().await {
            text.push_str(&String::from_utf8_lossy(&chunk));
        }
    })
    .await;
    assert!(ended.is_ok(), "the stream did not end: {text:?}");
    assert!(reloaded.elapsed() < Duration::from_secs(1));
    assert!(text.contains("event: revoked"), "{text:?}");
    // The admin's stream is still open and still receives.
    c.patch(format!("{}/v1/sessions/{id}", server.base))
        .bearer_auth("robot-key")
        .json(&json!({"activate": ["T3"]}))
        .send()
        .await
        .unwrap();
    let got = tokio::time::timeout(Duration::from_secs(5), async {
        let mut seen = String::new();
        while !seen.contains("event: change") {
            match ops.chunk().await {
                Ok(Some(chunk)) => seen.push_str(&String::from_utf8_lossy(&chunk)),
                _ => break,
            }
        }
        seen
    })
    .await
    .unwrap();
    assert!(got.contains("event: change"), "{got}");
    // A reload to a file with no keys is refused; the keys in force stay.
    std::fs::write(&path, "[]").unwrap();
    assert!(ring.reload().is_err());
    let r = c
        .get(format!("{}/v1/sessions/{id}", server.base))
        .bearer_auth("robot-key")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    server.stop().await;
}

#[tokio::test]
async fn unknown_keys_are_counted_head_needs_what_get_needs_and_no_keys_needs_a_flag() {
    let (server, _) = with_keys(&KEYS).await;
    let c = reqwest::Client::new();
    for _ in 0..50 {
        let r = c
            .get(format!("{}/v1/frameworks", server.base))
            .bearer_auth("guess")
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 401);
    }
    let unknown = metric(
        &server.base,
        "mupqbaf_http_unknown_api_keys_total ",
        Some("admin-key"),
    )
    .await;
    assert_eq!(unknown, 50);
    let id = create_session(&server.base, Some("robot-key"), json!({})).await;
    for path in [
        format!("/v1/sessions/{id}"),
        format!("/v1/sessions/{id}/decision"),
    ] {
        let head = c
            .head(format!("{}{path}", server.base))
            .bearer_auth("robot-key")
            .send()
            .await
            .unwrap();
        let get = c
            .get(format!("{}{path}", server.base))
            .bearer_auth("robot-key")
            .send()
            .await
            .unwrap();
        assert_eq!(head.status(), get.status(), "{path}");
        assert_eq!(head.status(), 200, "{path}");
    }
    server.stop().await;
    // A keys file with no keys does not start the server, unless it is meant.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keys.json");
    std::fs::write(&path, "[]").unwrap();
    let config = |allow: bool| Config {
        api_keys: Some(path.clone()),
        allow_no_keys: allow,
        database: dir.path().join("none.db"),
        ..Config::default()
    };
    let refused = AppState::open(config(false)).await.err().expect("refused");
    assert!(refused.to_string().contains("--allow-no-keys"), "{refused}");
    assert!(AppState::open(config(true)).await.is_ok());
}

/// Reads SSE `change` events' `version`s from a stream until `n` arrived (or 10 s passed).
async fn versions(res: &mut reqwest::Response, n: usize) -> Vec<i64> {
    let mut seen = Vec::new();
    let mut buf = String::new();
    let _ = tokio::time::timeout(Duration::from_secs(10), async {
        while seen.len() < n {
            let Ok(Some(chunk)) = res.chunk().await else {
                break;
            };
            buf.push_str(&String::from_utf8_lossy(&chunk));
            while let Some(end) = buf.find("\n\n") {
                let block: String = buf.drain(..end + 2).collect();
                if !block.contains("event: change") {
                    continue;
                }
                let version = block
                    .lines()
                    .find_map(|l| l.strip_prefix("data: "))
                    .and_then(|d| serde_json::from_str::<Value>(d).ok())
                    .and_then(|d| d["version"].as_i64());
                seen.extend(version);
            }
        }
    })
    .await;
    seen
}

/// `n` changes to `url` (a session or an interaction), T3 on and off in turn, each accepted.
async fn toggle_t3(url: &str, key: Option<&str>, n: usize) {
    let c = reqwest::Client::new();
    for i in 0..n {
        let verb = if i % 2 == 0 { "activate" } else { "deactivate" };
        let mut req = c.patch(url).json(&json!({verb: ["T3"]}));
        if let Some(k) = key {
            req = req.bearer_auth(k);
        }
        assert_eq!(req.send().await.unwrap().status(), 200);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn streams_of_one_session_or_filter_share_one_log_reader() {
    let server = Server::start(ConnLimits::default()).await;
    let c = reqwest::Client::new();
    let id = create_session(&server.base, None, json!({"room": "3B"})).await;
    let mut streams = Vec::new();
    for _ in 0..40 {
        streams.push(
            c.get(format!("{}/v1/sessions/{id}/stream", server.base))
                .send()
                .await
                .unwrap(),
        );
    }
    // The same filters in another order are the same reader.
    for query in [
        "label=room=3B&framework=frailty-repeat",
        "framework=frailty-repeat&label=room=3B",
    ] {
        for _ in 0..20 {
            streams.push(
                c.get(format!("{}/v1/stream?{query}", server.base))
                    .send()
                    .await
                    .unwrap(),
            );
        }
    }
    assert!(streams.iter().all(|s| s.status() == 200));
    assert_eq!(server.state.hub().readers(), 2);
    toggle_t3(&format!("{}/v1/sessions/{id}", server.base), None, 6).await;
    // Every stream got every change once, in order.
    for s in &mut streams {
        assert_eq!(versions(s, 6).await, vec![2, 3, 4, 5, 6, 7]);
    }
    // A latecomer resuming from the middle gets the rest from its own read, then live ones.
    let mut late = c
        .get(format!("{}/v1/sessions/{id}/stream", server.base))
        .header("last-event-id", "4")
        .send()
        .await
        .unwrap();
    assert_eq!(versions(&mut late, 3).await, vec![5, 6, 7]);
    c.patch(format!("{}/v1/sessions/{id}", server.base))
        .json(&json!({"activate": ["T3"]}))
        .send()
        .await
        .unwrap();
    assert_eq!(versions(&mut late, 1).await, vec![8]);
    assert_eq!(server.state.hub().readers(), 2);
    server.stop().await;
}

/// Reads a stream to its end (or for 5 s); the text.
async fn rest_of(res: &mut reqwest::Response) -> String {
    let mut text = String::new();
    let _ = tokio::time::timeout(Duration::from_secs(5), async {
        while let Ok(Some(chunk)) = res.chunk().await {
            text.push_str(&String::from_utf8_lossy(&chunk));
        }
    })
    .await;
    text
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn streams_of_one_interaction_share_one_log_reader_and_end_as_before() {
    let (server, path) = with_keys(&KEYS).await;
    let c = reqwest::Client::new();
    let body = json!({"features": {
        "repeat": {"framework": "frailty-repeat"}, "speed": {"framework": "robot-speed"}},
        "active": ["CG4", "CGS1"]});
    let id = create(
        &format!("{}/v1/interactions", server.base),
        Some("robot-key"),
        body,
    )
    .await;
    let url = format!("{}/v1/interactions/{id}/stream", server.base);
    // 60 followers from now on (a clinician's) and 20 from the creation on (an admin's).
    let mut nurses = Vec::new();
    for _ in 0..60 {
        nurses.push(c.get(&url).bearer_auth("nurse-key").send().await.unwrap());
    }
    let mut admins = Vec::new();
    for _ in 0..20 {
        let r = c
            .get(format!("{url}?after_version=0"))
            .bearer_auth("admin-key");
        admins.push(r.send().await.unwrap());
    }
    assert!(nurses.iter().chain(&admins).all(|s| s.status() == 200));
    assert_eq!(server.state.hub().readers(), 1);
    let at = format!("{}/v1/interactions/{id}", server.base);
    toggle_t3(&at, Some("robot-key"), 6).await;
    // Every follower got every change once, in order, the resumed ones the creation too.
    for s in &mut nurses {
        assert_eq!(versions(s, 6).await, vec![2, 3, 4, 5, 6, 7]);
    }
    for s in &mut admins {
        assert_eq!(versions(s, 7).await, vec![1, 2, 3, 4, 5, 6, 7]);
    }
    // A latecomer resuming from the middle gets the rest from its own read.
    let mut late = c
        .get(&url)
        .bearer_auth("admin-key")
        .header("last-event-id", "4")
        .send()
        .await
        .unwrap();
    assert_eq!(versions(&mut late, 3).await, vec![5, 6, 7]);
    assert_eq!(server.state.hub().readers(), 1);
    // The clinician's key is removed: their streams end with `revoked` within a second.
    keys_file(&path, &[KEYS[0], KEYS[2]]);
    let ring = server.state.keys().unwrap().clone();
    assert_eq!(ring.reload().unwrap(), 2);
    let ended = tokio::time::timeout(Duration::from_secs(1), async {
        let mut texts = Vec::new();
        for s in &mut nurses {
            let mut text = String::new();
            while let Ok(Some(chunk)) = s.chunk().await {
                text.push_str(&String::from_utf8_lossy(&chunk));
            }
            texts.push(text);
        }
        texts
    })
    .await
    .expect("the revoked key's streams end within a second");
    assert!(
        ended.iter().all(|t| t.contains("event: revoked")),
        "{ended:?}"
    );
    // Erasing the interaction ends the others with `deleted` and where to resume; the reader
    // goes with them.
    let r = c
        .delete(format!("{}/v1/interactions/{id}", server.base))
        .bearer_auth("admin-key")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    admins.push(late);
    for s in &mut admins {
        let text = rest_of(s).await;
        let last = text.trim_end().rsplit("\n\n").next().unwrap_or_default();
        let data = last.strip_prefix("event: deleted\ndata: ");
        let data: Value = serde_json::from_str(data.unwrap_or_else(|| panic!("{text:?}"))).unwrap();
        assert_eq!(
            data,
            json!({"reason": "deleted", "last_version": 7}),
            "{text:?}"
        );
    }
    let deadline = Instant::now() + Duration::from_secs(5);
    while server.state.hub().readers() > 0 && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(server.state.hub().readers(), 0);
    server.stop().await;
}

/// Opens a session stream on a socket of its own and reads the answer's head (a 200).
async fn open_stream(addr: SocketAddr, id: &str) -> TcpStream {
    let mut s = TcpStream::connect(addr).await.unwrap();
    let request = format!("GET /v1/sessions/{id}/stream HTTP/1.1\r\nHost: x\r\n\r\n");
    s.write_all(request.as_bytes()).await.unwrap();
    let mut head = Vec::new();
    let mut b = [0u8; 1024];
    while !String::from_utf8_lossy(&head).contains("\r\n\r\n") {
        let read = tokio::time::timeout(Duration::from_secs(10), s.read(&mut b)).await;
        match read {
            Ok(Ok(n)) if n > 0 => head.extend_from_slice(&b[..n]),
            other => panic!(
                "no stream: {other:?} after {:?}",
                String::from_utf8_lossy(&head)
            ),
        }
    }
    assert!(
        head.starts_with(b"HTTP/1.1 200"),
        "{}",
        String::from_utf8_lossy(&head)
    );
    s
}

/// Whether the server has closed `s` (it reads the end, or an error, within 300 ms).
async fn closed(s: &mut TcpStream) -> bool {
    let mut b = [0u8; 16];
    let read = tokio::time::timeout(Duration::from_millis(300), s.read(&mut b)).await;
    matches!(read, Ok(Ok(0)) | Ok(Err(_)))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_live_stream_is_busy_so_a_full_server_closes_idle_connections_or_says_503() {
    let server = Server::start(ConnLimits {
        max_connections: 8,
        ..ConnLimits::default()
    })
    .await;
    let addr = server.addr;
    let id = create_session(&server.base, None, json!({})).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    // Six streams, then two keep-alive connections between requests: the server is full.
    let mut streams = Vec::new();
    for _ in 0..6 {
        streams.push(open_stream(addr, &id).await);
    }
    let mut idle = Vec::new();
    for _ in 0..2 {
        let mut s = TcpStream::connect(addr).await.unwrap();
        assert_eq!(raw(&mut s, HEALTHZ).await.0, 200);
        idle.push(s);
    }
    // Newcomers are served by closing the idle connections, not the streams, which are older.
    for _ in 0..2 {
        let mut s = TcpStream::connect(addr).await.unwrap();
        assert_eq!(raw(&mut s, HEALTHZ).await.0, 200);
        idle.push(s);
    }
    assert!(closed(&mut idle[0]).await && closed(&mut idle[1]).await);
    // Two more streams take the newcomers' places: every connection is a live stream now.
    for _ in 0..2 {
        streams.push(open_stream(addr, &id).await);
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let mut late = TcpStream::connect(addr).await.unwrap();
    let (status, head, body) = raw(&mut late, HEALTHZ).await;
    assert_eq!(status, 503, "{head}");
    let p: Value = serde_json::from_str(&body).unwrap_or_else(|_| panic!("{head}\n{body}"));
    assert_eq!(
        p["type"],
        "https://mupqbaf.org/problems/too-many-connections"
    );
    // One stream's client goes; its place serves a change, which every other stream receives.
    drop(streams.pop());
    let c = reqwest::Client::builder()
        .pool_max_idle_per_host(0)
        .build()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let r = c
            .patch(format!("{}/v1/sessions/{id}", server.base))
            .json(&json!({"activate": ["T3"]}))
            .send()
            .await;
        match r.map(|r| r.status().as_u16()) {
            Ok(200) => break,
            other => assert!(Instant::now() < deadline, "{other:?}"),
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    for s in &mut streams {
        let mut text = String::new();
        let mut b = [0u8; 4096];
        let got = tokio::time::timeout(Duration::from_secs(5), async {
            while !text.contains("event: change") {
                match s.read(&mut b).await {
                    Ok(n) if n > 0 => text.push_str(&String::from_utf8_lossy(&b[..n])),
                    _ => break,
                }
            }
        })
        .await;
        assert!(got.is_ok() && text.contains("event: change"), "{text:?}");
    }
    server.stop().await;
}

/// Under `ulimit -n 256` (128 connections after the descriptor reserve): with every connection
/// busy, new clients are told 503 in a problem document, not reset; with idle ones, served.
#[cfg(target_os = "linux")]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn under_a_low_open_file_limit_clients_are_told_503_not_reset() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let port_file = dir.path().join("port");
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(r#"ulimit -n 256 && exec "$0" serve --listen 127.0.0.1:0 --port-file "$1" --database "$2""#)
        .arg(env!("CARGO_BIN_EXE_mupqbaf"))
        .arg(&port_file)
        .arg(dir.path().join("db.sqlite"))
        .env("RUST_LOG", "error")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let addr: SocketAddr = loop {
        if let Ok(text) = std::fs::read_to_string(&port_file)
            && let Ok(addr) = text.trim().parse()
        {
            break addr;
        }
        assert!(Instant::now() < deadline, "the server did not start");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    // 400 connections from other peers, each mid-request (busy: not closed for anyone).
    let mut busy = Vec::new();
    for i in 0..400u32 {
        if let Ok(mut s) = connect_from([127, 0, 0, 30 + (i % 4) as u8], addr).await {
            let _ = s.write_all(b"GET /healthz HTTP/1.1\r\n").await;
            busy.push(s);
        }
    }
    // Let the refusals of those beyond the limit drain.
    tokio::time::sleep(Duration::from_secs(2)).await;
    for _ in 0..20 {
        let mut s = TcpStream::connect(addr).await.expect("accepted");
        let (status, head, body) = raw(&mut s, HEALTHZ).await;
        assert_eq!(status, 503, "{head}");
        let p: Value = serde_json::from_str(&body).unwrap_or_else(|_| panic!("{head}\n{body}"));
        assert_eq!(
            p["type"],
            "https://mupqbaf.org/problems/too-many-connections"
        );
    }
    drop(busy);
    tokio::time::sleep(Duration::from_millis(500)).await;
    // 200 idle keep-alive connections instead: new clients are served.
    let mut idle = Vec::new();
    for i in 0..200u32 {
        if let Ok(mut s) = connect_from([127, 0, 0, 30 + (i % 4) as u8], addr).await {
            let _ = raw(&mut s, HEALTHZ).await;
            idle.push(s);
        }
    }
    for _ in 0..20 {
        let mut s = TcpStream::connect(addr).await.expect("accepted");
        assert_eq!(raw(&mut s, HEALTHZ).await.0, 200);
    }
    drop(idle);
    let _ = child.kill();
    let _ = child.wait();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_key_holds_its_share_of_connections_from_any_address() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keys.json");
    keys_file(&path, &KEYS);
    let config = Config {
        api_keys: Some(path),
        connections: ConnLimits {
            max_connections_per_client: 3,
            ..ConnLimits::default()
        },
        ..Config::default()
    };
    let server = Server::start_with(config, dir).await;
    let addr = server.addr;
    let id = create_session(&server.base, Some("admin-key"), json!({})).await;
    // A change whose body never comes: the key layer has counted the connection, the handler
    // waits for the body, the connection is busy.
    let waiting = format!(
        "PATCH /v1/sessions/{id} HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer robot-key\r\n\
         Content-Type: application/json\r\nContent-Length: 100\r\n\r\n"
    );
    let read_as = |key: &str| {
        format!("GET /v1/sessions/{id} HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {key}\r\n\r\n")
    };
    // Three such requests of one key, each from another address (each peer far below its own
    // share): the key's share is full and busy.
    let mut busy = Vec::new();
    for i in 0..3 {
        let mut s = connect_from([127, 0, 0, 40 + i], addr).await.unwrap();
        s.write_all(waiting.as_bytes()).await.unwrap();
        busy.push(s);
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    // A fourth connection of the key, from a fresh address, is refused with a problem ...
    let mut fourth = connect_from([127, 0, 0, 50], addr).await.unwrap();
    let (status, head, body) = raw(&mut fourth, read_as("robot-key").as_bytes()).await;
    assert_eq!(status, 503, "{head}");
    let p: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(
        p["type"],
        "https://mupqbaf.org/problems/too-many-connections"
    );
    assert!(p["detail"].as_str().unwrap().contains("API key"), "{p}");
    // ... while another key is served from that same address.
    let mut other = connect_from([127, 0, 0, 50], addr).await.unwrap();
    assert_eq!(
        raw(&mut other, read_as("nurse-key").as_bytes()).await.0,
        200
    );
    let refusals = metric(
        &server.base,
        "mupqbaf_http_connections_refused_total{reason=\"max_connections_per_client\"} ",
        Some("admin-key"),
    )
    .await;
    assert_eq!(refusals, 1);
    drop(busy);
    tokio::time::sleep(Duration::from_millis(300)).await;

    // Three idle keep-alive connections of the key: a fourth is served, closing one of them.
    let mut idle = Vec::new();
    for i in 0..3 {
        let mut s = connect_from([127, 0, 0, 60 + i], addr).await.unwrap();
        assert_eq!(raw(&mut s, read_as("robot-key").as_bytes()).await.0, 200);
        idle.push(s);
    }
    let mut served = connect_from([127, 0, 0, 70], addr).await.unwrap();
    assert_eq!(
        raw(&mut served, read_as("robot-key").as_bytes()).await.0,
        200
    );
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut closed = 0;
    for s in &mut idle {
        let mut b = [0u8; 16];
        let read = tokio::time::timeout(Duration::from_millis(500), s.read(&mut b)).await;
        if matches!(read, Ok(Ok(0)) | Ok(Err(_))) {
            closed += 1;
        }
    }
    assert_eq!(closed, 1);
    server.stop().await;
}
