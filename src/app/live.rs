//! Live notices of accepted changes and erasures, for streams (`GET /v1/sessions/{id}/stream`,
//! `GET /v1/stream`, `GET /v1/interactions/{id}/stream`).
//!
//! A notice only says "session (or interaction) S reached version V"; the streams' shared reader
//! (`http::stream::Hub`) then reads the log from the last entry it read. The log stays the one
//! source of truth, so a stream can neither miss nor repeat an event, and resuming after a
//! disconnect (`Last-Event-ID`) is the same read. The channel is bounded: a subscriber that falls
//! more than [`CAPACITY`] notices behind is told so
//! ([`tokio::sync::broadcast::error::RecvError::Lagged`]) and reads the log again, rather than
//! anything buffering for it without limit.

use std::sync::Arc;

use tokio::sync::broadcast;

/// Notices kept for slow subscribers before they count as lagging.
pub const CAPACITY: usize = 4096;

/// Session `session_id` reached `version` (a creation is version 1).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Notice {
    pub session_id: Arc<str>,
    pub version: i64,
}

/// The notice feed of one server process.
#[derive(Debug)]
pub struct Live {
    tx: broadcast::Sender<Notice>,
}

impl Default for Live {
    fn default() -> Self {
        Self {
            tx: broadcast::channel(CAPACITY).0,
        }
    }
}

impl Live {
    /// Tells every subscriber that `session_id` is at `version` now (no-op without subscribers).
    pub fn publish(&self, session_id: &str, version: i64) {
        let _ = self.tx.send(Notice {
            session_id: session_id.into(),
            version,
        });
    }

    /// Tells every subscriber that `session_id` was erased: a notice past every version, so its
    /// streams read the log again and find it gone.
    pub fn publish_erased(&self, session_id: &str) {
        self.publish(session_id, i64::MAX);
    }

    /// Notices from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<Notice> {
        self.tx.subscribe()
    }

    /// A sender for tasks that outlive a borrow of the service (the commit task).
    pub(super) fn sender(&self) -> broadcast::Sender<Notice> {
        self.tx.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn subscribers_see_notices_published_after_they_subscribed() {
        let live = Live::default();
        live.publish("a", 1); // nobody listens: dropped
        let mut rx = live.subscribe();
        live.publish("a", 2);
        let n = rx.recv().await.unwrap();
        assert_eq!((&*n.session_id, n.version), ("a", 2));
    }
}
