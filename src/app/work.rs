//! Where CPU-bound computations run, and how long they may.
//!
//! Every computation runs off the async workers under a [`qbaf::interrupt::Interrupt`] token that is
//! stopped when its deadline passes, when its request is dropped (timed out, or the client went
//! away), or when the server shuts down; the core checks the token cooperatively, so a stopped
//! computation frees its core within milliseconds instead of running on for minutes.
//!
//! Work is sorted by [`Cost`]. *Light* work (a decision of a ward-sized framework) runs at once on
//! tokio's blocking pool. *Heavy* work (explanations of large graphs, counterfactuals, analyses,
//! long cyclic solves) is admitted through a bounded queue into a dedicated pool with one thread per
//! core, running at a lower scheduling priority so light requests keep their latency while heavy ones
//! saturate the machine. A full queue refuses at once ([`WorkError::Busy`] with a retry hint).
//!
//! [`qbaf::interrupt::Interrupt`]: crate::qbaf::interrupt::Interrupt

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use tokio::sync::{Semaphore, oneshot};

use crate::qbaf::interrupt::{Interrupt, Interrupted};

/// How expensive a computation may be, as estimated from its input's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cost {
    /// Bounded and small: runs at once, never queued.
    Light,
    /// Possibly long: admitted through the heavy-work queue.
    Heavy,
}

/// Sizes of the heavy-work pool and queue, and the deadline of every computation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkLimits {
    /// Heavy computations running at once (threads of the heavy pool).
    pub workers: usize,
    /// Heavy computations waiting for a worker; beyond it requests are refused with 503.
    pub queue: usize,
    /// A computation still running after this long is stopped.
    pub deadline: Duration,
    /// Estimate units (`explain::cost`) one core does per second: work estimated beyond
    /// `deadline` at this speed is refused at once (`app::compute::admit`).
    pub speed: u64,
}

impl Default for WorkLimits {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self {
            workers: cores,
            queue: 4 * cores,
            deadline: Duration::from_secs(30),
            speed: crate::explain::cost::UNITS_PER_SECOND,
        }
    }
}

/// Why a computation gave no result.
#[derive(Debug, thiserror::Error)]
pub enum WorkError {
    /// The heavy-work queue is full; retry after about `retry_after` seconds.
    #[error("the server is busy with {waiting} heavy computations")]
    Busy { retry_after: u64, waiting: usize },
    /// The computation passed its deadline (or the server is stopping) and was stopped.
    #[error("the computation took longer than {0:?} and was stopped")]
    TimedOut(Duration),
    /// The server is shutting down and stopped the computation.
    #[error("the server is shutting down")]
    ShuttingDown,
    /// The computation panicked (a bug).
    #[error("the computation failed")]
    Failed,
}

/// The heavy-work pool, its admission queue, the light-work pool, and the server-wide stop for
/// shutdown.
pub struct Workers {
    limits: WorkLimits,
    pool: Option<rayon::ThreadPool>,
    /// Light work: one thread per core, first in first out, a little below the request threads
    /// (nice +5): a flood of light requests queues here instead of outnumbering the threads that
    /// serve everything else (a blocking thread per request would: 500 runnable threads leave
    /// a PATCH a 1/250 share of a core).
    light: Option<rayon::ThreadPool>,
    running: Arc<Semaphore>,
    /// Heavy computations admitted (waiting or running).
    admitted: Arc<AtomicUsize>,
    /// Mean duration of recent heavy computations, in microseconds (for `Retry-After`).
    mean_us: Arc<AtomicU64>,
    server: Interrupt,
    stats: Arc<WorkStats>,
}

/// Counters for `/metrics`.
#[derive(Debug, Default)]
pub struct WorkStats {
    pub heavy_done: AtomicU64,
    pub refused: AtomicU64,
    /// Computations stopped before they finished: deadline, request dropped, shutdown.
    pub stopped: AtomicU64,
}

/// Stops an unfinished computation (and counts it) when its request goes away.
struct Unfinished<'a> {
    token: Interrupt,
    stats: &'a WorkStats,
    done: bool,
}

impl Drop for Unfinished<'_> {
    fn drop(&mut self) {
        if !self.done {
            self.token.stop();
            self.stats.stopped.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl Workers {
    pub fn new(limits: WorkLimits) -> Self {
        let workers = limits.workers.max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers)
            .thread_name(|i| format!("mupqbaf-heavy-{i}"))
            .start_handler(|_| lower_priority(HEAVY_NICE))
            .build()
            .map_err(|e| tracing::warn!(error = %e, "no heavy-work pool; heavy work runs on the blocking pool"))
            .ok();
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let light = rayon::ThreadPoolBuilder::new()
            .num_threads(cores)
            .thread_name(|i| format!("mupqbaf-light-{i}"))
            .start_handler(|_| lower_priority(LIGHT_NICE))
            .build()
            .map_err(|e| tracing::warn!(error = %e, "no light-work pool; light work runs on the blocking pool"))
            .ok();
        Self {
            limits: WorkLimits { workers, ..limits },
            pool,
            light,
            running: Arc::new(Semaphore::new(workers)),
            admitted: Arc::new(AtomicUsize::new(0)),
            mean_us: Arc::new(AtomicU64::new(0)),
            server: Interrupt::new(),
            stats: Arc::new(WorkStats::default()),
        }
    }

    pub fn limits(&self) -> WorkLimits {
        self.limits
    }

    pub fn stats(&self) -> &WorkStats {
        &self.stats
    }

    /// Heavy computations waiting or running.
    pub fn admitted(&self) -> usize {
        self.admitted.load(Ordering::Relaxed)
    }

    /// Stops every computation, running or queued (the shutdown grace period is over).
    pub fn stop_all(&self) {
        self.server.stop();
    }

    /// Runs `f` off the async workers under a fresh token, stopped at the deadline, when the
    /// returned future is dropped, or by [`Workers::stop_all`].
    pub async fn run<T: Send + 'static>(
        &self,
        cost: Cost,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, WorkError> {
        let token = self.server.child();
        let mut guard = Unfinished {
            token: token.clone(),
            stats: &self.stats,
            done: false,
        };
        let span = tracing::Span::current();
        let result = match cost {
            Cost::Light => self.light(token, span, f).await,
            Cost::Heavy => {
                let result = self.heavy(token, span, f).await;
                if result.is_ok() {
                    self.stats.heavy_done.fetch_add(1, Ordering::Relaxed);
                }
                result
            }
        };
        let result = match result {
            Err(WorkError::TimedOut(_)) if self.server.is_stopped() => Err(WorkError::ShuttingDown),
            other => other,
        };
        // Refused work never started, and finished work is done: neither counts as stopped.
        guard.done = matches!(result, Ok(_) | Err(WorkError::Busy { .. }));
        result
    }

    async fn light<T: Send + 'static>(
        &self,
        token: Interrupt,
        span: tracing::Span,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, WorkError> {
        let deadline = self.limits.deadline;
        let Some(pool) = &self.light else {
            let job = tokio::task::spawn_blocking(move || span.in_scope(|| token.run(f)));
            return match tokio::time::timeout(deadline, job).await {
                Ok(Ok(r)) => r.map_err(|_| WorkError::TimedOut(deadline)),
                Ok(Err(_)) => Err(WorkError::Failed),
                Err(_) => Err(WorkError::TimedOut(deadline)),
            };
        };
        let (tx, rx) = oneshot::channel();
        pool.spawn_fifo(move || {
            // Its request gave up (deadline, client gone, shutdown) while it queued: skip it.
            let out = if token.is_stopped() {
                Ok(Err(Interrupted))
            } else {
                // A panic (a bug) must not take the pool down: the request answers 500.
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    span.in_scope(|| token.run(f))
                }))
            };
            if let Ok(out) = out {
                let _ = tx.send(out);
            }
        });
        match tokio::time::timeout(deadline, rx).await {
            Ok(Ok(r)) => r.map_err(|_| WorkError::TimedOut(deadline)),
            Ok(Err(_)) => Err(WorkError::Failed),
            Err(_) => Err(WorkError::TimedOut(deadline)),
        }
    }

    async fn heavy<T: Send + 'static>(
        &self,
        token: Interrupt,
        span: tracing::Span,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, WorkError> {
        let capacity = self.limits.workers + self.limits.queue;
        let admitted = self.admitted.fetch_add(1, Ordering::AcqRel);
        let slot = Admitted(self.admitted.clone());
        if admitted >= capacity {
            drop(slot);
            self.stats.refused.fetch_add(1, Ordering::Relaxed);
            return Err(WorkError::Busy {
                retry_after: self.retry_after(admitted),
                waiting: admitted,
            });
        }
        let deadline = self.limits.deadline;
        let run = async {
            // The permit travels with the job: a stopped job holds its worker until it has really
            // returned, so cancelled work never oversubscribes the cores.
            let permit = self
                .running
                .clone()
                .acquire_owned()
                .await
                .map_err(|_| WorkError::Failed)?;
            let (tx, rx) = oneshot::channel();
            let mean = self.mean_us.clone();
            let job = move || {
                let started = Instant::now();
                // A panic (a bug) must not take the pool down: the request answers 500.
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    span.in_scope(|| token.run(f))
                }));
                record(&mean, started.elapsed());
                // Free the worker before answering, so a caller that sees the answer sees it free.
                drop(permit);
                drop(slot);
                if let Ok(out) = out {
                    let _ = tx.send(out);
                }
            };
            match &self.pool {
                Some(pool) => pool.spawn(job),
                None => drop(tokio::task::spawn_blocking(job)),
            }
            match rx.await {
                Ok(r) => r.map_err(|_| WorkError::TimedOut(deadline)),
                Err(_) => Err(WorkError::Failed),
            }
        };
        tokio::time::timeout(deadline, run)
            .await
            .unwrap_or(Err(WorkError::TimedOut(deadline)))
    }

    /// Seconds until a slot is likely free: the queue ahead drained at the recent pace.
    fn retry_after(&self, ahead: usize) -> u64 {
        let mean = Duration::from_micros(self.mean_us.load(Ordering::Relaxed));
        let wait = mean.mul_f64(ahead as f64 / self.limits.workers as f64);
        wait.as_secs()
            .clamp(1, self.limits.deadline.as_secs().max(1))
    }
}

/// Releases an admission slot when the job (or its refusal) is done.
struct Admitted(Arc<AtomicUsize>);

impl Drop for Admitted {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// A moving average (weight 1/8) of heavy computation durations.
fn record(mean_us: &AtomicU64, took: Duration) {
    let us = u64::try_from(took.as_micros()).unwrap_or(u64::MAX);
    let _ = mean_us.fetch_update(Ordering::Relaxed, Ordering::Relaxed, |m| {
        Some(if m == 0 { us } else { m - m / 8 + us / 8 })
    });
}

/// Heavy threads yield to the request-serving threads and to light work, so light requests keep
/// their latency while heavy ones use the idle cores; the threads serving live streams too.
pub const HEAVY_NICE: i32 = 10;
/// Light threads yield a little to the request-serving threads (see `Workers`' light pool).
const LIGHT_NICE: i32 = 5;

/// Lowers the calling thread's scheduling priority to `nice`.
pub fn lower_priority(nice: i32) {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority on the calling thread's own id has no memory effects.
    unsafe {
        let tid = libc::gettid();
        if libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, nice) != 0 {
            tracing::debug!(nice, "cannot lower a work thread's priority");
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = nice;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qbaf::interrupt::interrupted;

    fn spin_until_stopped() -> u64 {
        let mut n = 0u64;
        while !interrupted() {
            n += 1;
            std::hint::spin_loop();
        }
        n
    }

    #[tokio::test]
    async fn light_and_heavy_work_return_their_results() {
        let w = Workers::new(WorkLimits::default());
        assert_eq!(w.run(Cost::Light, || 2 + 2).await.unwrap(), 4);
        assert_eq!(w.run(Cost::Heavy, || "done").await.unwrap(), "done");
        assert_eq!(w.admitted(), 0);
        assert_eq!(w.stats().heavy_done.load(Ordering::Relaxed), 1);
    }

    #[tokio::test]
    async fn work_past_its_deadline_is_stopped_and_frees_its_worker() {
        let w = Workers::new(WorkLimits {
            workers: 1,
            queue: 0,
            deadline: Duration::from_millis(50),
            ..WorkLimits::default()
        });
        let err = w.run(Cost::Heavy, spin_until_stopped).await.unwrap_err();
        assert!(matches!(err, WorkError::TimedOut(_)), "{err:?}");
        // The stopped job gives its worker back; the next one runs.
        let mut freed = false;
        for _ in 0..100 {
            if w.admitted() == 0 {
                freed = true;
                break;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        assert!(freed);
        assert_eq!(w.run(Cost::Heavy, || 1).await.unwrap(), 1);
        let light = w.run(Cost::Light, spin_until_stopped).await.unwrap_err();
        assert!(matches!(light, WorkError::TimedOut(_)));
    }

    #[tokio::test]
    async fn a_full_queue_refuses_with_a_retry_hint_and_a_dropped_request_stops_its_work() {
        let w = Arc::new(Workers::new(WorkLimits {
            workers: 1,
            queue: 1,
            deadline: Duration::from_secs(30),
            ..WorkLimits::default()
        }));
        let running = tokio::spawn({
            let w = w.clone();
            async move { w.run(Cost::Heavy, spin_until_stopped).await }
        });
        let queued = tokio::spawn({
            let w = w.clone();
            async move { w.run(Cost::Heavy, || 0u64).await }
        });
        while w.admitted() < 2 {
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        match w.run(Cost::Heavy, || 0u64).await {
            Err(WorkError::Busy { retry_after, .. }) => assert!(retry_after >= 1),
            other => panic!("expected Busy, got {other:?}"),
        }
        assert_eq!(w.stats().refused.load(Ordering::Relaxed), 1);
        // Dropping the request (a client gone, a timeout layer) stops its computation.
        running.abort();
        assert_eq!(queued.await.unwrap().unwrap(), 0);
        assert_eq!(w.admitted(), 0);
    }

    #[tokio::test]
    async fn stop_all_ends_every_computation() {
        let w = Arc::new(Workers::new(WorkLimits {
            workers: 2,
            queue: 2,
            deadline: Duration::from_secs(30),
            ..WorkLimits::default()
        }));
        let jobs: Vec<_> = (0..3)
            .map(|_| {
                let w = w.clone();
                tokio::spawn(async move { w.run(Cost::Heavy, spin_until_stopped).await })
            })
            .collect();
        while w.admitted() < 3 {
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        w.stop_all();
        for j in jobs {
            assert!(matches!(j.await.unwrap(), Err(WorkError::ShuttingDown)));
        }
    }
}
