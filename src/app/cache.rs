//! Live sessions kept compiled in memory, with derived results memoised per version. The store is
//! the source of truth: an entry is only a copy of one version. Updates never move an entry back
//! to an older version, and a fill that raced a deletion is dropped, so the cache cannot resurrect
//! a deleted session or serve a version older than one it has served.
//!
//! The cache is bounded by a count and by an estimated byte budget: an entry weighs its session's
//! [`Session::estimated_bytes`], and as much again for each memoised result (a rendered decision or
//! explanation grows with the same graph). Inserting evicts entries until both bounds hold; an
//! entry heavier than the whole budget is not cached.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::session::{Session, SessionDecision, SessionMeta};

/// Which explanation a decision read asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Explain {
    None,
    /// Relation Attribution Explanations of the options.
    Relations,
    /// RAE plus counterfactuals.
    WithCounterfactuals,
}

type Memo = HashMap<(Explain, TypeId), Arc<dyn Any + Send + Sync>>;

/// What the events after a session's last stored checkpoint add up to (they are replayed when
/// the session is loaded).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SinceCheckpoint {
    pub events: u32,
    /// The sum of their [`Change::weight`](super::session::Change::weight)s.
    pub weight: u64,
}

/// A session at one version, ready to serve.
pub struct Entry {
    pub meta: SessionMeta,
    pub session: Arc<Session>,
    /// The decision recorded for this version.
    pub decision: SessionDecision,
    /// The events stored after the last checkpoint, up to this version.
    pub since: SinceCheckpoint,
    /// The session's estimated bytes, and the weight of each memoised result.
    weight: usize,
    memo: Mutex<Memoised>,
}

/// The memoised results, and the cache total to charge them to while the entry is cached.
#[derive(Default)]
struct Memoised {
    results: Memo,
    account: Option<Arc<AtomicUsize>>,
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry")
            .field("meta", &self.meta)
            .field("decision", &self.decision)
            .finish_non_exhaustive()
    }
}

impl Entry {
    pub fn new(meta: SessionMeta, session: Arc<Session>, decision: SessionDecision) -> Self {
        Self {
            weight: session.estimated_bytes(),
            meta,
            session,
            decision,
            since: SinceCheckpoint::default(),
            memo: Mutex::new(Memoised::default()),
        }
    }

    pub fn with_since(mut self, since: SinceCheckpoint) -> Self {
        self.since = since;
        self
    }

    /// Estimated bytes: the session and its memoised results.
    pub fn bytes(&self) -> usize {
        let memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        self.weight * (1 + memo.results.len())
    }

    /// Starts (`Some`) or stops charging this entry's bytes to a cache's total; returns its bytes.
    fn account(&self, account: Option<Arc<AtomicUsize>>) -> usize {
        let mut memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        memo.account = account;
        self.weight * (1 + memo.results.len())
    }

    /// A result derived from this version, memoised by (explain, result type): results are
    /// deterministic functions of the version, so each is computed once.
    pub(super) fn memo<R: Send + Sync + 'static>(&self, explain: Explain) -> Option<Arc<R>> {
        let memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        memo.results
            .get(&(explain, TypeId::of::<R>()))
            .cloned()
            .and_then(|v| v.downcast::<R>().ok())
    }

    pub(super) fn remember<R: Send + Sync + 'static>(&self, explain: Explain, value: Arc<R>) {
        let mut memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        let fresh = memo
            .results
            .insert((explain, TypeId::of::<R>()), value)
            .is_none();
        if fresh && let Some(total) = &memo.account {
            total.fetch_add(self.weight, Ordering::Relaxed);
        }
    }
}

/// Sessions by id; at most `capacity` entries (0 disables caching) and about `budget` bytes.
pub struct SessionCache {
    capacity: usize,
    budget: usize,
    /// Estimated bytes of the cached entries (memoised results included).
    total: Arc<AtomicUsize>,
    entries: Mutex<HashMap<String, Arc<Entry>>>,
    /// Bumped by every removal: a fill that started before one may describe a deleted session.
    removals: AtomicU64,
}

/// Taken before reading the store for a fill; [`SessionCache::fill`] drops the entry when a
/// removal happened in between.
#[derive(Clone, Copy, Debug)]
pub struct FillTicket(u64);

impl SessionCache {
    pub fn new(capacity: usize) -> Self {
        Self::with_budget(capacity, usize::MAX)
    }

    /// A cache bounded by `capacity` entries and an estimated `budget` of bytes.
    pub fn with_budget(capacity: usize, budget: usize) -> Self {
        Self {
            capacity,
            budget,
            total: Arc::new(AtomicUsize::new(0)),
            entries: Mutex::new(HashMap::new()),
            removals: AtomicU64::new(0),
        }
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn get(&self, id: &str) -> Option<Arc<Entry>> {
        self.lock().get(id).cloned()
    }

    pub fn ticket(&self) -> FillTicket {
        FillTicket(self.removals.load(Ordering::Acquire))
    }

    /// Stores an entry read from the store, unless a removal happened since `ticket`.
    pub fn fill(&self, ticket: FillTicket, entry: Arc<Entry>) {
        let mut entries = self.lock();
        if self.removals.load(Ordering::Acquire) == ticket.0 {
            self.insert(&mut entries, entry);
        }
    }

    /// Stores an entry this process has just written.
    pub fn put(&self, entry: Arc<Entry>) {
        let mut entries = self.lock();
        self.insert(&mut entries, entry);
    }

    pub fn remove(&self, id: &str) {
        let mut entries = self.lock();
        self.removals.fetch_add(1, Ordering::AcqRel);
        if let Some(old) = entries.remove(id) {
            self.release(&old);
        }
    }

    /// Estimated bytes held now.
    pub fn bytes(&self) -> usize {
        self.total.load(Ordering::Relaxed)
    }

    pub fn len(&self) -> usize {
        self.lock().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn release(&self, entry: &Entry) {
        let bytes = entry.account(None);
        self.total.fetch_sub(bytes, Ordering::Relaxed);
    }

    fn insert(&self, entries: &mut HashMap<String, Arc<Entry>>, entry: Arc<Entry>) {
        if self.capacity == 0 {
            return;
        }
        if let Some(old) = entries.get(&entry.meta.id)
            && old.meta.version >= entry.meta.version
        {
            return;
        }
        if let Some(old) = entries.remove(&entry.meta.id) {
            self.release(&old);
        }
        let bytes = entry.bytes();
        if bytes > self.budget {
            // Heavier than the whole budget: served from the store each time instead.
            return;
        }
        // Evict arbitrary entries (they refill on use) until both bounds hold.
        while !entries.is_empty()
            && (entries.len() >= self.capacity
                || self.total.load(Ordering::Relaxed).saturating_add(bytes) > self.budget)
        {
            let Some(victim) = entries.keys().next().cloned() else {
                break;
            };
            if let Some(old) = entries.remove(&victim) {
                self.release(&old);
            }
        }
        let charged = entry.account(Some(self.total.clone()));
        self.total.fetch_add(charged, Ordering::Relaxed);
        entries.insert(entry.meta.id.clone(), entry);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<Entry>>> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner())
    }
}
