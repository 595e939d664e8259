//! Stateless work (evaluations, change explanations, analyses, pictures): the cost rule and the
//! fallbacks, written once over closures so that front ends pass their own functions in and no
//! handler decides where a computation runs or what replaces it when it is cut.

use std::future::Future;
use std::time::Duration;

use super::cache::Explain;
use super::error::AppError;
use super::rejection::{RejectKind, Rejection};
use super::session::Session;
use super::sessions::Service;
use super::work::{Cost, WorkError, WorkLimits, Workers};
use crate::explain::ExplainOptions;
use crate::explain::cost::{self as units, ExplainSize};
use crate::mup::{MupFramework, State};
use crate::qbaf::RelationKind;

/// A computation's cost estimated from its inputs before it runs (`explain::cost`), and what
/// the client can change when it is too much for the server's deadline.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub units: units::Cost,
    /// The request field or query parameter that asks for the work.
    pub field: &'static str,
    /// How to ask for less, in words a client can act on.
    pub remedy: &'static str,
}

impl Estimate {
    pub fn new(units: units::Cost, field: &'static str, remedy: &'static str) -> Self {
        Self {
            units,
            field,
            remedy,
        }
    }

    /// The same request with more work (e.g. drawing what was explained).
    pub fn plus(mut self, more: units::Cost) -> Self {
        self.units = self.units.plus(more);
        self
    }
}

/// What to ask for instead of a too costly explanation.
pub const EXPLAIN_REMEDY: &str = "ask for fewer topics, a larger target_std_error or fewer \
     samples, no counterfactuals, or explain=false";

/// Where work of `estimate` runs under `deadline`: within the light budget at once, within what
/// one core finishes before the deadline through the heavy-work queue, and beyond that nowhere:
/// it is refused at once (422 `limit-exceeded` naming `request_timeout`) instead of being cut
/// after the client has waited the whole deadline. The estimates are upper bounds that follow
/// the core's caps, so no number a client chooses makes light work long.
pub fn admit(estimate: &Estimate, limits: &WorkLimits) -> Result<Cost, Rejection> {
    if estimate.units.is_light() {
        return Ok(Cost::Light);
    }
    let deadline = limits.deadline;
    let seconds = deadline.as_secs_f64();
    let needs = estimate.units.0 as f64 / limits.speed.max(1) as f64;
    if needs <= seconds {
        return Ok(Cost::Heavy);
    }
    Err(Rejection::new(
        RejectKind::LimitExceeded,
        format!(
            "this request is estimated at {needs:.1} s of work on one core, more than the \
             server's limit request_timeout = {seconds} s allows: {}",
            estimate.remedy
        ),
    )
    .with_field(estimate.field)
    .with_limit(DEADLINE_LIMIT, deadline.as_secs()))
}

/// What explaining `session`'s decision as `explain` asks costs: the topics are its options,
/// the players its active relations (one evaluation and a walk per topic: linear).
pub fn explain_estimate(session: &Session, explain: Explain) -> Estimate {
    let f = session.framework();
    let units = match explain {
        Explain::None => units::pass(f.qbaf().len(), f.qbaf().relations().len()),
        Explain::Relations | Explain::WithCounterfactuals => {
            let size = ExplainSize::of_decision(
                f,
                &session.evaluate(),
                f.options(),
                explain == Explain::WithCounterfactuals,
            );
            units::explain(&size, &ExplainOptions::default())
        }
    };
    Estimate::new(units, "explain", EXPLAIN_REMEDY)
}

/// What explaining the change from `before` to `after` costs (sessions: what-if, an event's
/// explanation); [`change_estimate_of`] is the rule.
pub fn change_estimate(before: &Session, after: &Session) -> Estimate {
    change_estimate_of(
        (before.framework(), before.state()),
        (after.framework(), after.state()),
        "explain",
        "explain a smaller change, or ask with explain=false",
    )
}

/// What explaining the change between two frameworks in their states costs, for every path
/// (sessions, `POST /v1/evaluate/change`): both evaluations, and the search over what differs,
/// cut by its time budget. Its candidates are bounded by the arguments (by id) that are new, gone
/// or differ in activity or base score, and one per relation that is new, gone or touches one.
pub fn change_estimate_of(
    before: (&MupFramework, &State),
    after: (&MupFramework, &State),
    field: &'static str,
    remedy: &'static str,
) -> Estimate {
    use std::collections::{HashMap, HashSet};
    type Side<'a> = (&'a MupFramework, &'a State);
    let arguments = |(f, state): Side<'_>| -> HashMap<String, (f64, bool)> {
        let q = f.qbaf();
        let active = f.evaluate(state).active;
        (0..q.len())
            .map(|a| (q.id(a).to_string(), (state.base[a], active[a])))
            .collect()
    };
    let relations = |(f, _): Side<'_>| -> HashSet<(String, String, bool)> {
        let q = f.qbaf();
        q.relations()
            .iter()
            .map(|r| {
                let attack = r.kind == RelationKind::Attack;
                (q.id(r.from).to_string(), q.id(r.to).to_string(), attack)
            })
            .collect()
    };
    let (g, h) = (arguments(before), arguments(after));
    let differs: HashSet<&String> = g
        .iter()
        .filter(|(id, v)| h.get(*id) != Some(v))
        .chain(h.iter().filter(|(id, v)| g.get(*id) != Some(v)))
        .map(|(id, _)| id)
        .collect();
    let (rg, rh) = (relations(before), relations(after));
    let touched = rg
        .symmetric_difference(&rh)
        .chain(
            rh.iter()
                .filter(|r| differs.contains(&r.0) || differs.contains(&r.1)),
        )
        .count();
    let (n, m) = (g.len().max(h.len()), rg.len().max(rh.len()));
    let evaluations = units::pass(g.len(), rg.len()).plus(units::pass(h.len(), rh.len()));
    Estimate::new(
        evaluations.plus(units::change(n, m, differs.len() + touched)),
        field,
        remedy,
    )
}

/// Whether a computation failed in a way its fallback can stand in for: refused (the heavy-work
/// queue is full, or its estimate is beyond the deadline) or cut at its deadline.
pub fn is_cut(e: &AppError) -> bool {
    match e {
        AppError::Work(WorkError::Busy { .. } | WorkError::TimedOut(_)) => true,
        AppError::Rejected(r) => r.limit.as_ref().is_some_and(|l| l.name == DEADLINE_LIMIT),
        _ => false,
    }
}

/// The limit an estimate beyond the deadline is refused under: the `--request-timeout` flag.
pub const DEADLINE_LIMIT: &str = "request_timeout";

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

/// Runs `prepare` as light work (it builds what the estimate needs: linear in the input),
/// admits the estimate it returns ([`admit`]) and runs `job` on what it built at the admitted
/// cost: the cost of every request is known from its built input before its work starts.
pub async fn compute_estimated<P: Send + 'static, T: Send + 'static>(
    work: &Workers,
    prepare: impl FnOnce() -> Result<(P, Estimate), AppError> + Send + 'static,
    job: impl FnOnce(P) -> Result<T, AppError> + Send + 'static,
) -> Result<T, AppError> {
    let (built, estimate) = work.run(Cost::Light, prepare).await??;
    let cost = admit(&estimate, &work.limits())?;
    work.run(cost, move || job(built)).await?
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

    /// [`admit`] under this service's deadline.
    pub fn admit(&self, estimate: &Estimate) -> Result<Cost, AppError> {
        Ok(admit(estimate, &self.workers().limits())?)
    }

    /// [`compute_estimated`] on this service's workers.
    pub async fn compute_estimated<P: Send + 'static, T: Send + 'static>(
        &self,
        prepare: impl FnOnce() -> Result<(P, Estimate), AppError> + Send + 'static,
        job: impl FnOnce(P) -> Result<T, AppError> + Send + 'static,
    ) -> Result<T, AppError> {
        compute_estimated(self.workers(), prepare, job).await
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

    fn workers(deadline: Duration) -> Workers {
        Workers::new(WorkLimits {
            workers: 1,
            queue: 1,
            deadline,
            ..WorkLimits::default()
        })
    }

    #[test]
    fn the_cost_rule() {
        let at = |units| Estimate::new(units::Cost(units), "explain", EXPLAIN_REMEDY);
        let limits = WorkLimits {
            deadline: Duration::from_secs(30),
            ..WorkLimits::default()
        };
        assert_eq!(admit(&at(units::LIGHT.0), &limits), Ok(Cost::Light));
        assert_eq!(admit(&at(units::LIGHT.0 + 1), &limits), Ok(Cost::Heavy));
        let most = 30 * units::UNITS_PER_SECOND;
        assert_eq!(admit(&at(most), &limits), Ok(Cost::Heavy));
        let refused = admit(&at(most + 1), &limits).expect_err("beyond the deadline");
        assert_eq!(refused.kind, RejectKind::LimitExceeded);
        assert_eq!(refused.field.as_deref(), Some("explain"));
        let limit = refused.limit.expect("names the limit");
        assert_eq!((limit.name.as_str(), limit.value), ("request_timeout", 30));
        assert!(
            refused.detail.contains("explain=false"),
            "{}",
            refused.detail
        );
        // A machine twice as fast finishes it.
        let fast = WorkLimits {
            speed: 2 * units::UNITS_PER_SECOND,
            ..limits
        };
        assert_eq!(admit(&at(most + 1), &fast), Ok(Cost::Heavy));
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
