//! The application service: one handle over the store, the clock, the caches, the workers and the
//! live notices, holding the rooms (frameworks, idempotency) and serving the use cases written in
//! `sessions`, `history` and `compute` (mini-redis's `Db`: a cheap handle with a small API).

use std::sync::Arc;
use std::time::Duration;

use super::cache::SessionCache;
use super::clock::{Clock, SystemClock};
use super::frameworks::Frameworks;
use super::idempotency::{DEFAULT_IDEMPOTENCY_TTL, Idempotency};
use super::live::{Live, Notice};
use super::sessions::SessionLimits;
use super::store::SessionStore;
use super::work::{WorkLimits, Workers};

/// Changes of one session take turns under one of this many write locks (by hash of the id).
const WRITE_STRIPES: usize = 1024;

/// The application service over one store.
pub struct Service {
    pub(super) store: Arc<dyn SessionStore>,
    pub(super) clock: Arc<dyn Clock>,
    /// The framework catalogue.
    pub(super) frameworks: Frameworks,
    pub(super) sessions: Arc<SessionCache>,
    /// Changes of one session in this process take turns (read, resolve, append), so they chain
    /// instead of racing for the same version; different sessions still share group commits.
    pub(super) writers: Vec<tokio::sync::Mutex<()>>,
    /// Where computations run (see [`super::work`]).
    pub(super) work: Workers,
    /// Notices of accepted changes, for live streams.
    pub(super) live: Live,
    /// Idempotency keys in flight and remembered responses.
    pub(super) idempotency: Arc<Idempotency>,
    /// Growth limits of sessions and the session cap (the rule chain's numbers).
    pub(super) limits: SessionLimits,
}

impl Service {
    /// `cache` = sessions kept compiled in memory (0 = none).
    pub fn new(store: Arc<dyn SessionStore>, cache: usize) -> Self {
        Self::with_clock(store, cache, Arc::new(SystemClock))
    }

    pub fn with_clock(store: Arc<dyn SessionStore>, cache: usize, clock: Arc<dyn Clock>) -> Self {
        let idempotency = Arc::new(Idempotency::new(
            store.clone(),
            clock.clone(),
            DEFAULT_IDEMPOTENCY_TTL,
        ));
        let live = Live::default();
        // Other processes' commits (a shared database) wake this process's streams too.
        let feed = live.sender();
        store.follow(Arc::new(move |id: &str, version| {
            let _ = feed.send(Notice {
                session_id: id.into(),
                version,
            });
        }));
        Self {
            frameworks: Frameworks::new(store.clone(), clock.clone(), idempotency.clone()),
            store,
            clock,
            sessions: Arc::new(SessionCache::new(cache)),
            writers: (0..WRITE_STRIPES)
                .map(|_| tokio::sync::Mutex::new(()))
                .collect(),
            work: Workers::new(WorkLimits::default()),
            live,
            idempotency,
            limits: SessionLimits::default(),
        }
    }

    /// Sets the growth limits of sessions and the session cap.
    pub fn with_session_limits(mut self, limits: SessionLimits) -> Self {
        self.limits = limits;
        self
    }

    /// The growth limits and the session cap in force.
    pub fn session_limits(&self) -> &SessionLimits {
        &self.limits
    }

    /// Sets how long responses stay remembered under their idempotency keys.
    pub fn with_idempotency_ttl(mut self, ttl: Duration) -> Self {
        self.idempotency = Arc::new(Idempotency::new(
            self.store.clone(),
            self.clock.clone(),
            ttl,
        ));
        self.frameworks = Frameworks::new(
            self.store.clone(),
            self.clock.clone(),
            self.idempotency.clone(),
        );
        self
    }

    /// Idempotency keys and remembered responses.
    pub fn idempotency(&self) -> &Idempotency {
        &self.idempotency
    }

    /// The framework catalogue.
    pub fn frameworks(&self) -> &Frameworks {
        &self.frameworks
    }

    /// Replaces the default heavy-work pool, queue and deadline.
    pub fn with_work_limits(mut self, limits: WorkLimits) -> Self {
        self.work = Workers::new(limits);
        self
    }

    /// Runs computations off the async workers, bounded (see [`super::work`]).
    pub fn workers(&self) -> &Workers {
        &self.work
    }

    /// Notices of accepted changes (see [`super::live`]).
    pub fn live(&self) -> &Live {
        &self.live
    }

    /// Bounds the session cache by estimated bytes (`--session-cache-bytes`) as well as by count.
    pub fn with_cache_bytes(mut self, bytes: usize) -> Self {
        self.sessions = Arc::new(SessionCache::with_budget(self.sessions.capacity(), bytes));
        self
    }

    /// Sessions cached and their estimated bytes (memoised results included).
    pub fn cache_usage(&self) -> (usize, usize) {
        (self.sessions.len(), self.sessions.bytes())
    }

    pub(super) fn writer(&self, id: &str) -> &tokio::sync::Mutex<()> {
        &self.writers[self.stripe(id)]
    }

    /// The stripe of `id`'s write lock.
    pub(super) fn stripe(&self, id: &str) -> usize {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        id.hash(&mut h);
        (h.finish() as usize) % self.writers.len()
    }

    pub fn store(&self) -> &dyn SessionStore {
        self.store.as_ref()
    }

    pub(super) fn decision_id() -> String {
        uuid::Uuid::now_v7().to_string()
    }
}
