//! Stateless work (evaluations, change explanations, analyses, pictures): the cost rule and the
//! fallbacks, written once over closures so that front ends pass their own functions in and no
//! handler decides where a computation runs or what replaces it when it is cut.

use std::future::Future;
use std::time::Duration;

use super::cache::Explain;
use super::error::AppError;
use super::rejection::Rejection;
use super::sessions::Service;
use super::work::{Cost, WorkError, Workers};

/// Explanations of sessions with at most this many relations are light work (the frailty
/// framework has 30; its explained decision takes about 0.1 ms).
pub const LIGHT_EXPLAIN_RELATIONS: usize = 64;

/// What explaining a framework of `relations` relations as `explain` asks costs.
pub fn explain_cost(explain: Explain, relations: usize) -> Cost {
    if explain == Explain::None || relations <= LIGHT_EXPLAIN_RELATIONS {
        Cost::Light
    } else {
        Cost::Heavy
    }
}

/// Heavy when any part is.
pub fn combined(costs: impl IntoIterator<Item = Cost>) -> Cost {
    if costs.into_iter().any(|c| c == Cost::Heavy) {
        Cost::Heavy
    } else {
        Cost::Light
    }
}

/// Whether a computation failed in a way its fallback can stand in for: refused (the heavy-work
/// queue is full) or cut at its deadline.
pub fn is_cut(e: &AppError) -> bool {
    matches!(
        e,
        AppError::Work(WorkError::Busy { .. } | WorkError::TimedOut(_))
    )
}

/// The result of [`Service::with_fallback`]: the full answer, or the fallback's.
#[derive(Debug)]
pub enum Fallback<T> {
    Full(T),
    Plain(T),
}

impl<T> Fallback<T> {
    pub fn into_inner(self) -> T {
        match self {
            Fallback::Full(t) | Fallback::Plain(t) => t,
        }
    }

    pub fn is_full(&self) -> bool {
        matches!(self, Fallback::Full(_))
    }
}

/// Runs `job` off the async workers at `cost` (light at once, heavy through the admission
/// queue), stopped at the deadline or when the caller goes away.
pub async fn compute<T: Send + 'static>(
    work: &Workers,
    cost: Cost,
    job: impl FnOnce() -> Result<T, Rejection> + Send + 'static,
) -> Result<T, AppError> {
    Ok(work.run(cost, job).await??)
}

/// How long a full answer is waited for before its fallback is drawn: half the deadline, so the
/// fallback still has time of its own.
pub fn fallback_wait(work: &Workers) -> Duration {
    work.limits().deadline / 2
}

/// Runs `full`; when it is refused or not done within [`fallback_wait`], runs `plain` instead (a
/// picture without its explanation's colours). Other errors pass.
pub async fn with_fallback<T, F, P>(
    work: &Workers,
    full: F,
    plain: impl FnOnce() -> P,
) -> Result<Fallback<T>, AppError>
where
    F: Future<Output = Result<T, AppError>>,
    P: Future<Output = Result<T, AppError>>,
{
    match tokio::time::timeout(fallback_wait(work), full).await {
        Ok(Ok(t)) => Ok(Fallback::Full(t)),
        Ok(Err(e)) if !is_cut(&e) => Err(e),
        _ => Ok(Fallback::Plain(plain().await?)),
    }
}

impl Service {
    /// [`compute`] on this service's workers.
    pub async fn compute<T: Send + 'static>(
        &self,
        cost: Cost,
        job: impl FnOnce() -> Result<T, Rejection> + Send + 'static,
    ) -> Result<T, AppError> {
        compute(self.workers(), cost, job).await
    }

    /// [`with_fallback`] on this service's workers.
    pub async fn with_fallback<T, F, P>(
        &self,
        full: F,
        plain: impl FnOnce() -> P,
    ) -> Result<Fallback<T>, AppError>
    where
        F: Future<Output = Result<T, AppError>>,
        P: Future<Output = Result<T, AppError>>,
    {
        with_fallback(self.workers(), full, plain).await
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::work::WorkLimits;

    fn workers(deadline: Duration) -> Workers {
        Workers::new(WorkLimits {
            workers: 1,
            queue: 1,
            deadline,
        })
    }

    #[test]
    fn the_cost_rule() {
        assert_eq!(explain_cost(Explain::None, 10_000), Cost::Light);
        assert_eq!(
            explain_cost(Explain::Relations, LIGHT_EXPLAIN_RELATIONS),
            Cost::Light
        );
        assert_eq!(
            explain_cost(Explain::Relations, LIGHT_EXPLAIN_RELATIONS + 1),
            Cost::Heavy
        );
        assert_eq!(combined([Cost::Light, Cost::Light]), Cost::Light);
        assert_eq!(combined([Cost::Light, Cost::Heavy]), Cost::Heavy);
    }

    #[tokio::test]
    async fn a_rejection_of_the_job_is_the_answer() {
        let w = workers(Duration::from_secs(5));
        let r = compute(&w, Cost::Light, || -> Result<(), Rejection> {
            Err(Rejection::invalid("x", "no"))
        })
        .await;
        assert!(matches!(r, Err(AppError::Rejected(p)) if p.field.as_deref() == Some("x")));
    }

    #[tokio::test]
    async fn a_full_answer_too_slow_falls_back_to_the_plain_one() {
        let w = workers(Duration::from_millis(100));
        let slow = compute(&w, Cost::Heavy, || {
            std::thread::sleep(Duration::from_millis(400));
            Ok(1)
        });
        let r = with_fallback(&w, slow, || compute(&w, Cost::Light, || Ok(2)))
            .await
            .unwrap();
        assert!(!r.is_full());
        assert_eq!(r.into_inner(), 2);
        let quick = compute(&w, Cost::Light, || Ok(3));
        let r = with_fallback(&w, quick, || compute(&w, Cost::Light, || Ok(4)))
            .await
            .unwrap();
        assert!(r.is_full());
        // Another failure is not hidden behind the fallback.
        let wrong = compute(&w, Cost::Light, || -> Result<i32, Rejection> {
            Err(Rejection::invalid("y", "no"))
        });
        let r = with_fallback(&w, wrong, || compute(&w, Cost::Light, || Ok(5))).await;
        assert!(matches!(r, Err(AppError::Rejected(_))));
    }
}
