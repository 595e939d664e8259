//! A direct change of a session, applied (`PATCH`) or only tried (what-if), both through the one
//! rule chain ([`super::rules::direct`]).

use super::rules::{self, DirectChange};
use super::{Outcome, Precondition, Write};
use crate::app::compute::change_estimate;
use crate::app::error::AppError;
use crate::app::service::Service;
use crate::app::session::Session;

impl Service {
    /// Applies a direct change of the session `id` (a `PATCH`) through the rule chain
    /// ([`rules::direct`]), made as `write` says; `by` is the caller's name (the actor, with API
    /// keys on).
    pub async fn change(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        change: &dyn DirectChange,
        by: Option<&str>,
        write: Write<'_>,
    ) -> Result<Outcome, AppError> {
        let membership = self.membership(id).await?;
        let limits = self.limits;
        self.apply_with(
            id,
            precondition,
            |session| {
                rules::direct(session, change, membership.as_ref(), &limits).map(|r| r.by(by))
            },
            write,
        )
        .await
    }

    /// What a direct change of `id` would lead to, through the same rule chain as
    /// [`Service::change`], without writing anything: `render(current, next, version)` runs on a
    /// worker (light for ward-sized sessions, the heavy-work queue beyond, as an explained
    /// decision read).
    pub async fn what_if<R: Send + 'static>(
        &self,
        id: &str,
        precondition: Option<Precondition<'_>>,
        change: &dyn DirectChange,
        render: impl FnOnce(&Session, &Session, i64) -> R + Send + 'static,
    ) -> Result<R, AppError> {
        let entry = self.get(id).await?;
        let version = entry.meta.version;
        if let Some(allows) = precondition
            && !allows(version)
        {
            return Err(AppError::Stale { current: version });
        }
        let membership = self.membership(id).await?;
        let resolved = rules::direct(&entry.session, change, membership.as_ref(), &self.limits)?;
        let next = resolved.next;
        self.compute_estimated(
            move || {
                let estimate = change_estimate(&entry.session, &next);
                Ok(((entry, next), estimate))
            },
            move |(entry, next)| Ok(render(&entry.session, &next, version)),
        )
        .await
    }
}
