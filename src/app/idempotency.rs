//! Idempotency keys: a request made with `Idempotency-Key` claims the key while it runs, and its
//! outcome is remembered in the write's own transaction, so a retry answers the first outcome and
//! applies nothing (zero2prod's `idempotency` module, in the application's words).

use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::cache::Entry;
use super::clock::Clock;
use super::error::AppError;
use super::store::{IdempotencyKey, Remember, Remembered, SessionStore, StoredResponse};

/// How long a response stays remembered under its idempotency key, by default.
pub const DEFAULT_IDEMPOTENCY_TTL: Duration = Duration::from_secs(24 * 60 * 60);

/// Characters of a request's fingerprint kept in its record: 128 bits of its SHA-256 tell a
/// client's retry from another request of its own as surely, and every byte of a record is
/// written with each keyed change (issue 22, item 3).
const KEPT_FINGERPRINT: usize = 32;

/// The part of `fingerprint` a record keeps.
fn kept(fingerprint: &str) -> &str {
    fingerprint.get(..KEPT_FINGERPRINT).unwrap_or(fingerprint)
}

/// Whether a record's fingerprint is that of a request's (earlier releases kept all of it).
fn same_request(stored: &str, fingerprint: &str) -> bool {
    stored == kept(fingerprint) || stored == fingerprint
}

/// Set once a request's change has been handed to the store: from then on the change may be
/// committed whatever happens to the request, so the front end must wait for its real outcome
/// instead of abandoning it (a timeout answered then would be a lie).
#[derive(Clone, Debug, Default)]
pub struct Committing(Arc<AtomicBool>);

impl Committing {
    pub fn mark(&self) {
        self.0.store(true, Ordering::Release);
    }

    pub fn is_marked(&self) -> bool {
        self.0.load(Ordering::Acquire)
    }
}

/// A write made with an idempotency key: what the service needs to remember its response to
/// a `T` (a session [`Entry`], a framework record).
pub struct Idempotent<'a, T = Entry> {
    pub key: IdempotencyKey,
    /// Hex SHA-256 of the request; a retry must match it.
    pub fingerprint: String,
    /// The response to a successful outcome, rendered before the commit so it is stored with it.
    pub respond: &'a (dyn Fn(&T) -> StoredResponse + Send + Sync),
}

/// How a write is made (all optional).
pub struct Write<'a, T = Entry> {
    pub idempotent: Option<Idempotent<'a, T>>,
    /// Marked when the change is handed to the store.
    pub committing: Option<Committing>,
}

impl<T> Default for Write<'_, T> {
    fn default() -> Self {
        Self {
            idempotent: None,
            committing: None,
        }
    }
}

/// The outcome of a write.
#[derive(Debug)]
pub enum Outcome<T = Arc<Entry>> {
    Done(T),
    /// The key's response remembered by an earlier request with it (nothing was written).
    Replayed(Remembered),
}

/// How an idempotent request starts.
pub enum Begin<'a> {
    /// An earlier request with the key and the same fingerprint: answer its response.
    Replay(Remembered),
    /// The key is this request's until the claim is dropped.
    Claimed(Claim<'a>),
}

/// A key held by a request in flight (in this process); released on drop.
pub struct Claim<'a> {
    keys: &'a Mutex<HashSet<IdempotencyKey>>,
    key: IdempotencyKey,
}

impl Drop for Claim<'_> {
    fn drop(&mut self) {
        self.keys
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&self.key);
    }
}

/// The keys in flight in this process and the remembered responses in the store.
pub struct Idempotency {
    store: Arc<dyn SessionStore>,
    clock: Arc<dyn Clock>,
    /// How long responses stay remembered under their keys.
    ttl: Duration,
    /// Keys of requests in flight in this process.
    claimed: Mutex<HashSet<IdempotencyKey>>,
}

impl Idempotency {
    pub fn new(store: Arc<dyn SessionStore>, clock: Arc<dyn Clock>, ttl: Duration) -> Self {
        Self {
            store,
            clock,
            ttl,
            claimed: Mutex::new(HashSet::new()),
        }
    }

    /// How long responses stay remembered.
    pub fn ttl(&self) -> Duration {
        self.ttl
    }

    /// Records created before this instant (ms since the epoch) have expired.
    fn expired_before_ms(&self, now_ms: i64) -> i64 {
        let ttl = i64::try_from(self.ttl.as_millis()).unwrap_or(i64::MAX);
        now_ms.saturating_sub(ttl)
    }

    /// Starts a request made with an idempotency key: [`AppError::KeyInFlight`] while another
    /// request with it runs here, the remembered response when an earlier one with the same
    /// fingerprint succeeded, [`AppError::KeyReused`] when that one was another request, and a
    /// claim on the key otherwise.
    pub async fn begin(
        &self,
        key: &IdempotencyKey,
        fingerprint: &str,
    ) -> Result<Begin<'_>, AppError> {
        let claim = {
            let mut claimed = self.claimed.lock().unwrap_or_else(|e| e.into_inner());
            if !claimed.insert(key.clone()) {
                return Err(AppError::KeyInFlight);
            }
            Claim {
                keys: &self.claimed,
                key: key.clone(),
            }
        };
        match self.recall(key, fingerprint).await? {
            Some(record) => Ok(Begin::Replay(record)),
            None => Ok(Begin::Claimed(claim)),
        }
    }

    /// The live response remembered under `key`, if the request matches its fingerprint.
    pub(crate) async fn recall(
        &self,
        key: &IdempotencyKey,
        fingerprint: &str,
    ) -> Result<Option<Remembered>, AppError> {
        let before = self.expired_before_ms(self.clock.now().ms);
        match self.store.recall(key, before).await? {
            Some(r) if !same_request(&r.fingerprint, fingerprint) => Err(AppError::KeyReused),
            other => Ok(other),
        }
    }

    /// Marks the request as committing (from here on its write goes to the store and runs to its
    /// end) and makes the record to store with the outcome, which is about `session`.
    pub(crate) fn hand_over<T>(
        &self,
        write: &Write<'_, T>,
        value: &T,
        session: Option<&str>,
        now_ms: i64,
    ) -> Option<Remember> {
        if let Some(c) = &write.committing {
            c.mark();
        }
        write
            .idempotent
            .as_ref()
            .map(|i| self.remember(i, value, session, now_ms))
    }

    /// The record to store with a write's outcome.
    fn remember<T>(
        &self,
        idempotent: &Idempotent<'_, T>,
        entry: &T,
        session: Option<&str>,
        now_ms: i64,
    ) -> Remember {
        Remember {
            record: Remembered {
                key: idempotent.key.clone(),
                fingerprint: kept(&idempotent.fingerprint).to_string(),
                response: (idempotent.respond)(entry),
                created_ms: now_ms,
            },
            expired_before_ms: self.expired_before_ms(now_ms),
            session: session.map(str::to_string),
        }
    }

    /// The answer to a write whose key another request committed first.
    pub(crate) async fn replayed<T, D>(
        &self,
        idempotent: &Idempotent<'_, T>,
    ) -> Result<Outcome<D>, AppError> {
        match self
            .recall(&idempotent.key, &idempotent.fingerprint)
            .await?
        {
            Some(record) => Ok(Outcome::Replayed(record)),
            // It expired in between: the key is free, but this request was not applied.
            None => Err(AppError::KeyInFlight),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_keeps_128_bits_of_the_fingerprint_and_old_ones_all_of_it() {
        let a = "0123456789abcdef".repeat(4);
        let b = format!("{}{}", &a[..32], "f".repeat(32));
        assert_eq!(kept(&a).len(), 32);
        assert!(same_request(kept(&a), &a));
        // A record of an earlier release.
        assert!(same_request(&a, &a));
        assert!(!same_request(&a, &b));
        assert!(!same_request(kept(&a), &"f".repeat(64)));
        // Short fingerprints (tests) are kept whole.
        assert!(same_request(kept("fp"), "fp"));
        assert!(!same_request(kept("fp"), "fq"));
    }
}
