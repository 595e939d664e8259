//! A small Prometheus registry: request counts and latency histograms by method and route pattern
//! (the `MatchedPath`, so ids do not explode the label space), decisions by outcome, and the
//! connections the accept loop opened, refused and timed out.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use axum::extract::{MatchedPath, Request, State};
use axum::middleware::Next;
use axum::response::Response;

use crate::mup::DecisionStatus;

/// Histogram bucket upper bounds, in seconds.
const BUCKETS: [f64; 14] = [
    0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0,
];

#[derive(Default)]
struct Histogram {
    counts: [u64; BUCKETS.len()],
    sum: f64,
    count: u64,
}

#[derive(Default)]
struct Inner {
    requests: BTreeMap<(String, String, u16), u64>,
    latency: BTreeMap<(String, String), Histogram>,
    decisions: BTreeMap<&'static str, u64>,
}

/// What happened to a connection (`http::conn`); each a fixed label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnEvent {
    Opened,
    Closed,
    /// Beyond `--max-connections`: answered 503 and closed.
    Refused,
    /// `accept` failed (e.g. out of file descriptors).
    AcceptFailed,
    HeaderTimeout,
    IdleTimeout,
    /// The client stopped reading: a write stayed blocked for `--write-timeout`.
    WriteTimeout,
    /// Beyond `--max-connections-per-client` for its peer address or API key: answered 503.
    RefusedPerClient,
    /// An idle keep-alive (or still silent) connection closed to make room for a new one.
    Evicted,
}

/// Connection counters, updated without the registry's lock.
#[derive(Default)]
struct Connections {
    opened: AtomicU64,
    closed: AtomicU64,
    refused: AtomicU64,
    accept_failed: AtomicU64,
    header_timeout: AtomicU64,
    idle_timeout: AtomicU64,
    write_timeout: AtomicU64,
    refused_per_client: AtomicU64,
    evicted: AtomicU64,
}

/// The registry; cheap to update from every request (one short critical section).
#[derive(Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
    connections: Connections,
    /// Requests that presented an API key no entry matches.
    unknown_keys: AtomicU64,
}

impl Metrics {
    /// Counts one request with an unknown API key (its warning is rate-limited; the count is not).
    pub fn observe_unknown_key(&self) {
        self.unknown_keys.fetch_add(1, Ordering::Relaxed);
    }

    pub fn observe_request(&self, method: &str, route: &str, status: u16, seconds: f64) {
        let mut m = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        *m.requests
            .entry((method.to_string(), route.to_string(), status))
            .or_default() += 1;
        let h = m
            .latency
            .entry((method.to_string(), route.to_string()))
            .or_default();
        for (i, &bound) in BUCKETS.iter().enumerate() {
            if seconds <= bound {
                h.counts[i] += 1;
            }
        }
        h.sum += seconds;
        h.count += 1;
    }

    /// Counts one decision made (session created or changed, or a stateless evaluation).
    pub fn observe_decision(&self, status: DecisionStatus) {
        let outcome = match status {
            DecisionStatus::Resolved => "resolved",
            DecisionStatus::Tie => "tie",
        };
        let mut m = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        *m.decisions.entry(outcome).or_default() += 1;
    }

    /// Counts one connection event.
    pub fn observe_connection(&self, event: ConnEvent) {
        let c = &self.connections;
        let counter = match event {
            ConnEvent::Opened => &c.opened,
            ConnEvent::Closed => &c.closed,
            ConnEvent::Refused => &c.refused,
            ConnEvent::AcceptFailed => &c.accept_failed,
            ConnEvent::HeaderTimeout => &c.header_timeout,
            ConnEvent::IdleTimeout => &c.idle_timeout,
            ConnEvent::WriteTimeout => &c.write_timeout,
            ConnEvent::RefusedPerClient => &c.refused_per_client,
            ConnEvent::Evicted => &c.evicted,
        };
        counter.fetch_add(1, Ordering::Relaxed);
    }

    fn render_connections(&self, out: &mut String) {
        let c = &self.connections;
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        let (opened, closed) = (get(&c.opened), get(&c.closed));
        out.push_str("# HELP mupqbaf_http_connections_open HTTP connections open now.\n");
        out.push_str("# TYPE mupqbaf_http_connections_open gauge\n");
        let _ = writeln!(
            out,
            "mupqbaf_http_connections_open {}",
            opened.saturating_sub(closed)
        );
        out.push_str(
            "# HELP mupqbaf_http_connections_total HTTP connections accepted and served.\n",
        );
        out.push_str("# TYPE mupqbaf_http_connections_total counter\n");
        let _ = writeln!(out, "mupqbaf_http_connections_total {opened}");
        out.push_str(
            "# HELP mupqbaf_http_connections_refused_total Connections not served, by reason: \
             max_connections (answered 503 and closed), max_connections_per_client (the peer \
             address or API key holds its share; answered 503), accept_error (accept failed, \
             e.g. out of file descriptors).\n",
        );
        out.push_str("# TYPE mupqbaf_http_connections_refused_total counter\n");
        for (reason, n) in [
            ("max_connections", get(&c.refused)),
            ("max_connections_per_client", get(&c.refused_per_client)),
            ("accept_error", get(&c.accept_failed)),
        ] {
            let _ = writeln!(
                out,
                "mupqbaf_http_connections_refused_total{{reason=\"{reason}\"}} {n}"
            );
        }
        out.push_str(
            "# HELP mupqbaf_http_connection_timeouts_total Connections closed by a timeout, by \
             kind: header_read (--header-read-timeout), idle (--idle-timeout), write \
             (--write-timeout).\n",
        );
        out.push_str("# TYPE mupqbaf_http_connection_timeouts_total counter\n");
        for (kind, n) in [
            ("header_read", get(&c.header_timeout)),
            ("idle", get(&c.idle_timeout)),
            ("write", get(&c.write_timeout)),
        ] {
            let _ = writeln!(
                out,
                "mupqbaf_http_connection_timeouts_total{{kind=\"{kind}\"}} {n}"
            );
        }
        out.push_str(
            "# HELP mupqbaf_http_connections_evicted_total Idle keep-alive or silent connections \
             closed to make room for a new connection when the server was full.\n",
        );
        out.push_str("# TYPE mupqbaf_http_connections_evicted_total counter\n");
        let _ = writeln!(
            out,
            "mupqbaf_http_connections_evicted_total {}",
            get(&c.evicted)
        );
        out.push_str(
            "# HELP mupqbaf_http_unknown_api_keys_total Requests refused 401 because their API \
             key matches no entry (the log's warning about them is rate-limited).\n",
        );
        out.push_str("# TYPE mupqbaf_http_unknown_api_keys_total counter\n");
        let _ = writeln!(
            out,
            "mupqbaf_http_unknown_api_keys_total {}",
            get(&self.unknown_keys)
        );
    }

    /// The Prometheus text exposition format (version 0.0.4).
    pub fn render(&self) -> String {
        let m = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        let mut out = String::new();
        out.push_str("# HELP mupqbaf_http_requests_total HTTP requests by method, route pattern and status.\n");
        out.push_str("# TYPE mupqbaf_http_requests_total counter\n");
        for ((method, route, status), n) in &m.requests {
            let _ = writeln!(
                out,
                "mupqbaf_http_requests_total{{method=\"{method}\",route=\"{}\",status=\"{status}\"}} {n}",
                escape(route)
            );
        }
        out.push_str("# HELP mupqbaf_http_request_duration_seconds HTTP request latency by method and route pattern.\n");
        out.push_str("# TYPE mupqbaf_http_request_duration_seconds histogram\n");
        for ((method, route), h) in &m.latency {
            let labels = format!("method=\"{method}\",route=\"{}\"", escape(route));
            for (bound, n) in BUCKETS.iter().zip(h.counts) {
                let _ = writeln!(
                    out,
                    "mupqbaf_http_request_duration_seconds_bucket{{{labels},le=\"{bound}\"}} {n}"
                );
            }
            let _ = writeln!(
                out,
                "mupqbaf_http_request_duration_seconds_bucket{{{labels},le=\"+Inf\"}} {}",
                h.count
            );
            let _ = writeln!(
                out,
                "mupqbaf_http_request_duration_seconds_sum{{{labels}}} {}",
                h.sum
            );
            let _ = writeln!(
                out,
                "mupqbaf_http_request_duration_seconds_count{{{labels}}} {}",
                h.count
            );
        }
        out.push_str(
            "# HELP mupqbaf_decisions_total Decisions made, by outcome (resolved or tie).\n",
        );
        out.push_str("# TYPE mupqbaf_decisions_total counter\n");
        for outcome in ["resolved", "tie"] {
            let n = m.decisions.get(outcome).copied().unwrap_or(0);
            let _ = writeln!(out, "mupqbaf_decisions_total{{outcome=\"{outcome}\"}} {n}");
        }
        self.render_connections(&mut out);
        out
    }
}

fn escape(label: &str) -> String {
    label.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Middleware recording every request under its route pattern (`unmatched` for unknown routes).
pub async fn track(
    State(metrics): State<std::sync::Arc<Metrics>>,
    req: Request,
    next: Next,
) -> Response {
    let start = Instant::now();
    let method = method_label(req.method()).to_string();
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_string(), |p| p.as_str().to_string());
    let res = next.run(req).await;
    metrics.observe_request(
        &method,
        &route,
        res.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    res
}

/// The method as a label: the standard ones by name, anything made up as `other`, so clients
/// cannot grow the label space (and `/metrics`) without bound. Routes are bounded already: a
/// matched route pattern, or `unmatched`.
fn method_label(method: &axum::http::Method) -> &'static str {
    use axum::http::Method;
    match *method {
        Method::GET => "GET",
        Method::POST => "POST",
        Method::PATCH => "PATCH",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::HEAD => "HEAD",
        Method::OPTIONS => "OPTIONS",
        Method::TRACE => "TRACE",
        Method::CONNECT => "CONNECT",
        _ => "other",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn made_up_methods_share_one_label() {
        let m = |s: &str| method_label(&axum::http::Method::from_bytes(s.as_bytes()).unwrap());
        assert_eq!(m("GET"), "GET");
        assert_eq!(m("PATCH"), "PATCH");
        assert_eq!(m("FROBNICATE"), "other");
        assert_eq!(m("XYZZY1"), "other");
    }

    #[test]
    fn renders_cumulative_buckets() {
        let m = Metrics::default();
        m.observe_request("GET", "/healthz", 200, 0.0003);
        m.observe_request("GET", "/healthz", 200, 0.002);
        m.observe_decision(DecisionStatus::Tie);
        let text = m.render();
        assert!(text.contains(
            "mupqbaf_http_requests_total{method=\"GET\",route=\"/healthz\",status=\"200\"} 2"
        ));
        assert!(text.contains("route=\"/healthz\",le=\"0.0005\"} 1"));
        assert!(text.contains("route=\"/healthz\",le=\"0.0025\"} 2"));
        assert!(text.contains("route=\"/healthz\",le=\"+Inf\"} 2"));
        assert!(text.contains("mupqbaf_decisions_total{outcome=\"tie\"} 1"));
        assert!(text.contains("mupqbaf_decisions_total{outcome=\"resolved\"} 0"));
    }

    #[test]
    fn renders_connection_counters() {
        let m = Metrics::default();
        m.observe_connection(ConnEvent::Opened);
        m.observe_connection(ConnEvent::Opened);
        m.observe_connection(ConnEvent::Closed);
        m.observe_connection(ConnEvent::Refused);
        m.observe_connection(ConnEvent::IdleTimeout);
        m.observe_connection(ConnEvent::Evicted);
        m.observe_connection(ConnEvent::RefusedPerClient);
        m.observe_unknown_key();
        m.observe_unknown_key();
        let text = m.render();
        assert!(text.contains("mupqbaf_http_connections_evicted_total 1\n"));
        assert!(text.contains(
            "mupqbaf_http_connections_refused_total{reason=\"max_connections_per_client\"} 1"
        ));
        assert!(text.contains("mupqbaf_http_unknown_api_keys_total 2\n"));
        assert!(text.contains("mupqbaf_http_connections_open 1\n"));
        assert!(text.contains("mupqbaf_http_connections_total 2\n"));
        assert!(
            text.contains("mupqbaf_http_connections_refused_total{reason=\"max_connections\"} 1")
        );
        assert!(text.contains("mupqbaf_http_connections_refused_total{reason=\"accept_error\"} 0"));
        assert!(text.contains("mupqbaf_http_connection_timeouts_total{kind=\"idle\"} 1"));
        assert!(text.contains("mupqbaf_http_connection_timeouts_total{kind=\"header_read\"} 0"));
    }
}
