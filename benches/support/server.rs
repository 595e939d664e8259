//! The real server for the load benches: this profile's `mupqbaf serve` on a free loopback port with
//! a temporary SQLite file (or a given database), killed when dropped.

use std::net::SocketAddr;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct Server {
    child: Child,
    pub base: String,
    _dir: tempfile::TempDir,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Server {
    /// The server process's id (for reading its threads' CPU time).
    #[allow(dead_code)]
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

/// Starts the server and waits until it listens (its port file is written once it is bound).
#[allow(dead_code)]
pub async fn start() -> Server {
    start_on(None).await
}

/// [`start`] on `database` (a file or a `postgres://` URL) instead of a temporary file.
pub async fn start_on(database: Option<&std::path::Path>) -> Server {
    start_with(database, &[]).await
}

/// [`start_on`] with more `serve` flags.
pub async fn start_with(database: Option<&std::path::Path>, flags: &[&str]) -> Server {
    let dir = tempfile::tempdir().expect("tempdir");
    let port_file = dir.path().join("port");
    let file = dir.path().join("bench.db");
    // `MUPQBAF_BENCH_SERVER` runs another build of the server (a before/after comparison).
    let binary = std::env::var_os("MUPQBAF_BENCH_SERVER")
        .unwrap_or_else(|| env!("CARGO_BIN_EXE_mupqbaf").into());
    let child = Command::new(binary)
        .args(["serve", "--listen", "127.0.0.1:0", "--port-file"])
        .arg(&port_file)
        .arg("--database")
        .arg(database.unwrap_or(&file))
        .args(flags)
        .env("RUST_LOG", "error")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("mupqbaf serve starts");
    let deadline = Instant::now() + Duration::from_secs(60);
    let addr = loop {
        if let Ok(text) = std::fs::read_to_string(&port_file)
            && let Ok(addr) = text.trim().parse::<SocketAddr>()
        {
            break addr;
        }
        assert!(Instant::now() < deadline, "the server did not start");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert!(addr.ip().is_loopback());
    Server {
        child,
        base: format!("http://{addr}"),
        _dir: dir,
    }
}

/// The `p` quantile of sorted latencies (nearest rank).
#[allow(dead_code)]
pub fn pct(sorted: &[Duration], p: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    sorted[((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1]
}
