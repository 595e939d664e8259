//! Cooperative interruption of long computations.
//!
//! A caller that may give up on a computation (a request that timed out, a client that went away, a
//! server shutting down) runs it under an [`Interrupt`] with [`Interrupt::run`]. The long loops of the
//! core (the RK4 solver, exact and sampled attributions, counterfactual searches, pattern
//! enumerations) ask [`interrupted`] now and then and, once it is true, stop early. Their results are
//! then meaningless, so [`Interrupt::run`] reports [`Interrupted`] instead of returning them.
//!
//! The token travels in a thread-local, so the core's signatures stay about the mathematics; code
//! that hands work to other threads (rayon) carries it over with [`current`] and [`Interrupt::scope`].
//! Asking is one relaxed atomic load, cheap enough for per-step checks.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared stop flag: set once, seen by every computation running under it (and under its
/// children).
#[derive(Clone, Debug, Default)]
pub struct Interrupt {
    flag: Arc<AtomicBool>,
    parent: Option<Arc<AtomicBool>>,
}

/// A computation was stopped before it finished; its partial result was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the computation was interrupted")]
pub struct Interrupted;

thread_local! {
    static CURRENT: RefCell<Option<Interrupt>> = const { RefCell::new(None) };
}

impl Interrupt {
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every computation under this token to stop.
    pub fn stop(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }

    pub fn is_stopped(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
            || self
                .parent
                .as_ref()
                .is_some_and(|p| p.load(Ordering::Relaxed))
    }

    /// A token of its own that is also stopped when this one is (one request's computation under
    /// the server's).
    pub fn child(&self) -> Interrupt {
        Interrupt {
            flag: Arc::new(AtomicBool::new(false)),
            parent: Some(self.flag.clone()),
        }
    }

    /// Runs `f` with this token as the current one on this thread (restoring the previous one after),
    /// without judging the result: for work handed to another thread inside a computation.
    pub fn scope<T>(&self, f: impl FnOnce() -> T) -> T {
        struct Restore(Option<Interrupt>);
        impl Drop for Restore {
            fn drop(&mut self) {
                let previous = self.0.take();
                CURRENT.with(|c| *c.borrow_mut() = previous);
            }
        }
        let previous = CURRENT.with(|c| c.borrow_mut().replace(self.clone()));
        let _restore = Restore(previous);
        f()
    }

    /// Runs `f` under this token; `Err(Interrupted)` when the token was stopped before `f` returned
    /// (its result may be cut short, so it is dropped).
    pub fn run<T>(&self, f: impl FnOnce() -> T) -> Result<T, Interrupted> {
        if self.is_stopped() {
            return Err(Interrupted);
        }
        let out = self.scope(f);
        if self.is_stopped() {
            Err(Interrupted)
        } else {
            Ok(out)
        }
    }
}

/// The token of the computation running on this thread, to carry into work on other threads.
pub fn current() -> Option<Interrupt> {
    CURRENT.with(|c| c.borrow().clone())
}

/// Runs `f` under `token` when there is one (the counterpart of [`current`] on a worker thread).
pub fn carry<T>(token: &Option<Interrupt>, f: impl FnOnce() -> T) -> T {
    match token {
        Some(t) => t.scope(f),
        None => f(),
    }
}

/// True once the computation running on this thread should stop. Outside [`Interrupt::run`],
/// always false.
#[inline]
pub fn interrupted() -> bool {
    CURRENT.with(|c| c.borrow().as_ref().is_some_and(Interrupt::is_stopped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outside_a_run_nothing_is_interrupted() {
        assert!(!interrupted());
        assert!(current().is_none());
    }

    #[test]
    fn a_stopped_token_is_seen_inside_and_reported_after() {
        let t = Interrupt::new();
        let r = t.run(|| {
            assert!(!interrupted());
            t.stop();
            interrupted()
        });
        assert_eq!(r, Err(Interrupted));
        assert!(!interrupted(), "the token does not leak past the run");
        let fresh = Interrupt::new();
        assert_eq!(fresh.run(|| 7), Ok(7));
    }

    #[test]
    fn the_token_crosses_threads_when_carried() {
        let t = Interrupt::new();
        let mut seen = false;
        let r = t.run(|| {
            let token = current();
            t.stop();
            seen = std::thread::spawn(move || carry(&token, interrupted))
                .join()
                .unwrap_or(false);
        });
        assert!(seen);
        assert_eq!(r, Err(Interrupted));
        let root = Interrupt::new();
        let (a, b) = (root.child(), root.child());
        a.stop();
        assert!(!root.is_stopped() && !b.is_stopped());
        root.stop();
        assert!(b.is_stopped());
    }
}
