//! The framework catalogue: stored framework revisions and their compiled templates. A revision
//! never changes once stored, so a compiled one is kept for the process's life; a framework
//! changes by a new revision ([`Frameworks::publish`]).

use std::collections::HashMap;
use std::sync::{Arc, RwLock};

use tracing::Instrument;

use super::clock::Clock;
use super::error::AppError;
use super::idempotency::{Idempotency, Outcome, Write};
use super::rejection::Rejection;
use super::session::{FrameworkDef, Template};
use super::store::{FrameworkRecord, Insert, SessionStore};

/// The catalogue over one store.
pub struct Frameworks {
    store: Arc<dyn SessionStore>,
    clock: Arc<dyn Clock>,
    idempotency: Arc<Idempotency>,
    /// Compiled templates by id and revision.
    templates: RwLock<HashMap<(String, i64), Arc<Template>>>,
}

/// A framework body to publish: a new framework (its revision 1) or a new revision of one.
pub struct Candidate {
    pub template: Template,
    /// The test cases it carries (JSON as given), already run and passed by the caller.
    pub tests: Option<String>,
    pub actor: Option<String>,
    pub note: Option<String>,
}

/// What [`Frameworks::publish`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Published {
    pub record: FrameworkRecord,
    /// False when the body was the latest revision's already: nothing was written.
    pub created: bool,
}

/// Whether a precondition (`If-Match`) allows revising a framework at its latest revision
/// (`None`: there is none).
pub type Precondition<'a> = &'a (dyn Fn(Option<i64>) -> bool + Send + Sync);

/// How many times a revision without a precondition is made again after another revision of
/// the same framework won the race for its number.
const REVISION_RETRIES: usize = 8;

impl Frameworks {
    pub fn new(
        store: Arc<dyn SessionStore>,
        clock: Arc<dyn Clock>,
        idempotency: Arc<Idempotency>,
    ) -> Self {
        Self {
            store,
            clock,
            idempotency,
            templates: RwLock::new(HashMap::new()),
        }
    }

    /// Makes sure the built-in frameworks exist (on every start).
    pub async fn ensure(&self, defs: Vec<FrameworkDef>) -> Result<(), AppError> {
        let created_at = self.clock.now().text;
        let records: Vec<FrameworkRecord> = defs
            .into_iter()
            .map(|def| FrameworkRecord {
                def,
                builtin: true,
                created_at: created_at.clone(),
                revision: 1,
                tests: None,
                actor: None,
                note: None,
            })
            .collect();
        self.store.ensure_frameworks(&records).await?;
        // A database where a client made a framework under a built-in's id before it shipped
        // keeps the client's (stored data is never rewritten): say so once at start.
        for record in &records {
            let id = &record.def.id;
            if let Some(stored) = self.store.framework(id).await?
                && !stored.builtin
            {
                tracing::warn!(
                    framework = %id,
                    "a framework created through the API holds the id of a built-in; it is kept, \
                     and the built-in is not installed"
                );
            }
        }
        Ok(())
    }

    /// Publishes `candidate`: the first revision of a new framework, or the next revision of
    /// an existing one; nothing when its body (framework and tests) is the latest revision's.
    /// `precondition` (If-Match) is asked about the latest revision: [`AppError::Stale`] when it
    /// refuses. Without one, a revision that loses the race for its number to another is
    /// numbered again.
    pub async fn publish(
        &self,
        candidate: Candidate,
        precondition: Option<Precondition<'_>>,
        write: Write<'_, Published>,
    ) -> Result<Outcome<Published>, AppError> {
        let id = candidate.template.def.id.clone();
        for _ in 0..REVISION_RETRIES {
            let latest = self.store.framework(&id).await?;
            let at = latest.as_ref().map(|l| l.revision);
            if let Some(allows) = precondition
                && !allows(at)
            {
                return Err(AppError::Stale {
                    current: at.unwrap_or(0),
                });
            }
            if let Some(latest) = latest.as_ref()
                && latest.def == candidate.template.def
                && latest.tests == candidate.tests
            {
                return Ok(Outcome::Done(Published {
                    record: latest.clone(),
                    created: false,
                }));
            }
            let now = self.clock.now();
            let revision = at.map_or(1, |r| r + 1);
            let record = FrameworkRecord {
                def: candidate.template.def.clone(),
                builtin: latest.as_ref().is_some_and(|l| l.builtin),
                created_at: now.text,
                revision,
                tests: candidate.tests.clone(),
                actor: candidate.actor.clone(),
                note: candidate.note.clone(),
            };
            let published = Published {
                record: record.clone(),
                created: true,
            };
            let remember = self.idempotency.hand_over(&write, &published, None, now.ms);
            let store = self.store.clone();
            let outcome = tokio::spawn(
                async move { store.insert_framework(&record, remember.as_ref()).await }
                    .instrument(tracing::Span::current()),
            )
            .await
            .map_err(AppError::Task)??;
            match (outcome, &write.idempotent) {
                (Insert::Done, _) => {
                    let template = candidate.template.clone().at_revision(revision);
                    self.write_templates()
                        .insert((id.clone(), revision), Arc::new(template));
                    return Ok(Outcome::Done(published));
                }
                (Insert::Duplicate, Some(i)) => return self.idempotency.replayed(i).await,
                (Insert::Exists | Insert::Duplicate, _) => return Err(AppError::Exists(id)),
                (Insert::Stale { current }, _) if precondition.is_some() => {
                    return Err(AppError::Stale { current });
                }
                // Another revision took the number: number this one again.
                (Insert::Stale { .. }, _) => continue,
            }
        }
        Err(AppError::Contended {
            what: "framework",
            id,
        })
    }

    /// The latest revision of framework `id`.
    pub async fn get(&self, id: &str) -> Result<FrameworkRecord, AppError> {
        self.store
            .framework(id)
            .await?
            .ok_or_else(|| AppError::NotFound {
                what: "framework",
                id: id.to_string(),
            })
    }

    /// Revision `revision` of framework `id`; not found names the revision.
    pub async fn get_at(&self, id: &str, revision: i64) -> Result<FrameworkRecord, AppError> {
        match self.store.framework_at(id, revision).await? {
            Some(record) => Ok(record),
            None => {
                // Which of the two is missing: the framework, or only that revision.
                let latest = self.get(id).await?;
                Err(AppError::Rejected(Rejection::invalid(
                    "revision",
                    format!(
                        "framework {id:?} has revisions 1 to {}, not {revision}",
                        latest.revision
                    ),
                )))
            }
        }
    }

    /// Framework `id`'s revisions after `after`, in order (not found when there is none).
    pub async fn revisions(
        &self,
        id: &str,
        after: i64,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, AppError> {
        let records = self.store.framework_revisions(id, after, limit).await?;
        if records.is_empty() {
            // An empty page past the end, or no such framework.
            self.get(id).await?;
        }
        Ok(records)
    }

    /// Frameworks by id after `after`.
    pub async fn list(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, AppError> {
        Ok(self.store.frameworks(after, limit).await?)
    }

    /// The compiled latest revision of framework `id`, or `None` when there is none. The
    /// latest is asked of the store each time (another process may have revised it); its
    /// compiled template is kept.
    pub async fn template(&self, id: &str) -> Result<Option<Arc<Template>>, AppError> {
        let Some(record) = self.store.framework(id).await? else {
            return Ok(None);
        };
        self.compiled(record).map(Some)
    }

    /// The compiled revision `revision` of framework `id`, which a stored session names.
    pub async fn template_at(&self, id: &str, revision: i64) -> Result<Arc<Template>, AppError> {
        let key = (id.to_string(), revision);
        if let Some(t) = self.read_templates().get(&key) {
            return Ok(t.clone());
        }
        let record = self
            .store
            .framework_at(id, revision)
            .await?
            .ok_or_else(|| AppError::MissingFramework(format!("{id} revision {revision}")))?;
        self.compiled(record)
    }

    /// `record`'s compiled template, compiled once.
    fn compiled(&self, record: FrameworkRecord) -> Result<Arc<Template>, AppError> {
        let key = (record.def.id.clone(), record.revision);
        if let Some(t) = self.read_templates().get(&key) {
            return Ok(t.clone());
        }
        let template = Template::compile(record.def)
            .map_err(|source| AppError::Compile {
                id: key.0.clone(),
                source,
            })?
            .at_revision(key.1);
        let template = Arc::new(template);
        self.write_templates().insert(key, template.clone());
        Ok(template)
    }

    fn read_templates(
        &self,
    ) -> std::sync::RwLockReadGuard<'_, HashMap<(String, i64), Arc<Template>>> {
        self.templates.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write_templates(
        &self,
    ) -> std::sync::RwLockWriteGuard<'_, HashMap<(String, i64), Arc<Template>>> {
        self.templates.write().unwrap_or_else(|e| e.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::clock::SystemClock;
    use crate::app::idempotency::{Begin, DEFAULT_IDEMPOTENCY_TTL, Idempotent};
    use crate::app::session::{ArgumentDef, RelationDef, UserDef};
    use crate::app::store::{IdempotencyKey, StoredResponse};
    use crate::qbaf::RelationKind;

    fn def(id: &str) -> FrameworkDef {
        let arg = |id: &str, owner: &str| ArgumentDef {
            id: id.into(),
            base_score: Some(0.5),
            owner: Some(owner.into()),
            ..ArgumentDef::default()
        };
        FrameworkDef {
            id: id.into(),
            name: id.into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![arg("o1", "option"), arg("o2", "option")],
            users: vec![UserDef {
                id: "u".into(),
                label: None,
            }],
            arguments: vec![arg("a", "u")],
            relations: vec![RelationDef {
                kind: RelationKind::Support,
                from: "a".into(),
                to: "o1".into(),
            }],
        }
    }

    fn candidate(def: FrameworkDef) -> Candidate {
        Candidate {
            template: Template::compile(def).unwrap(),
            tests: None,
            actor: Some("ann".into()),
            note: None,
        }
    }

    async fn publish(
        frameworks: &Frameworks,
        def: FrameworkDef,
        precondition: Option<Precondition<'_>>,
    ) -> Result<Published, AppError> {
        match frameworks
            .publish(candidate(def), precondition, Write::default())
            .await?
        {
            Outcome::Done(p) => Ok(p),
            Outcome::Replayed(_) => panic!("no key, no replay"),
        }
    }

    async fn rooms() -> (Arc<Idempotency>, Frameworks) {
        let store: Arc<dyn SessionStore> = Arc::new(
            crate::store::sqlite::SqliteStore::open_url("sqlite::memory:")
                .await
                .unwrap(),
        );
        let clock: Arc<dyn Clock> = Arc::new(SystemClock);
        let idempotency = Arc::new(Idempotency::new(
            store.clone(),
            clock.clone(),
            DEFAULT_IDEMPOTENCY_TTL,
        ));
        let frameworks = Frameworks::new(store, clock, idempotency.clone());
        (idempotency, frameworks)
    }

    #[tokio::test]
    async fn a_framework_is_stored_once_and_compiled_once() {
        let (_, frameworks) = rooms().await;
        let new = |latest: Option<i64>| latest.is_none();
        let published = publish(&frameworks, def("f"), Some(&new)).await.unwrap();
        assert!(published.created && !published.record.builtin);
        assert_eq!(published.record.revision, 1);
        assert_eq!(frameworks.get("f").await.unwrap().def, def("f"));
        // "Only a new one" finds one.
        assert!(matches!(
            publish(&frameworks, def("f"), Some(&new)).await,
            Err(AppError::Stale { current: 1 })
        ));
        let first = frameworks.template("f").await.unwrap().unwrap();
        let again = frameworks.template("f").await.unwrap().unwrap();
        assert!(Arc::ptr_eq(&first, &again), "compiled once, then kept");
        assert!(frameworks.template("nope").await.unwrap().is_none());
        assert!(matches!(
            frameworks.get("nope").await,
            Err(AppError::NotFound {
                what: "framework",
                ..
            })
        ));
        // Built-ins are installed once; a second start changes nothing.
        frameworks.ensure(vec![def("b")]).await.unwrap();
        frameworks.ensure(vec![def("b")]).await.unwrap();
        let listed: Vec<String> = frameworks
            .list(None, 10)
            .await
            .unwrap()
            .into_iter()
            .map(|r| r.def.id)
            .collect();
        assert_eq!(listed, ["b", "f"]);
    }

    #[tokio::test]
    async fn a_keyed_creation_is_answered_again_and_its_key_is_not_reused() {
        let (idempotency, frameworks) = rooms().await;
        let key = IdempotencyKey {
            scope: "/v1/frameworks".into(),
            principal: String::new(),
            key: "k1".into(),
        };
        let respond = |p: &Published| StoredResponse {
            status: 201,
            headers: vec![],
            body: p.record.def.id.clone().into_bytes(),
            body_from: None,
        };
        let claim = match idempotency.begin(&key, "fp").await.unwrap() {
            Begin::Claimed(c) => c,
            Begin::Replay(_) => panic!("nothing remembered yet"),
        };
        // While the first request runs, its key is taken.
        assert!(matches!(
            idempotency.begin(&key, "fp").await,
            Err(AppError::KeyInFlight)
        ));
        let write = Write {
            idempotent: Some(Idempotent {
                key: key.clone(),
                fingerprint: "fp".into(),
                respond: &respond,
            }),
            committing: None,
        };
        let done = frameworks
            .publish(candidate(def("f")), None, write)
            .await
            .unwrap();
        assert!(matches!(done, Outcome::Done(_)));
        drop(claim);
        match idempotency.begin(&key, "fp").await.unwrap() {
            Begin::Replay(r) => assert_eq!(r.response.body, b"f"),
            Begin::Claimed(_) => panic!("the response is remembered"),
        }
        assert!(matches!(
            idempotency.begin(&key, "another body").await,
            Err(AppError::KeyReused)
        ));
    }

    #[tokio::test]
    async fn revisions_are_numbered_kept_and_made_only_by_a_new_body() {
        let (_, frameworks) = rooms().await;
        publish(&frameworks, def("f"), None).await.unwrap();
        // The same body again is no revision.
        let same = publish(&frameworks, def("f"), None).await.unwrap();
        assert!(!same.created);
        assert_eq!(same.record.revision, 1);
        let mut second = def("f");
        second.arguments[0].base_score = Some(0.9);
        // A precondition on an old revision refuses, and writes nothing.
        let at = |n: i64| move |latest: Option<i64>| latest == Some(n);
        assert!(matches!(
            publish(&frameworks, second.clone(), Some(&at(2))).await,
            Err(AppError::Stale { current: 1 })
        ));
        let made = publish(&frameworks, second.clone(), Some(&at(1)))
            .await
            .unwrap();
        assert!(made.created);
        assert_eq!(made.record.revision, 2);
        assert_eq!(made.record.actor.as_deref(), Some("ann"));
        assert_eq!(frameworks.get("f").await.unwrap().def, second);
        assert_eq!(frameworks.get_at("f", 1).await.unwrap().def, def("f"));
        assert!(matches!(
            frameworks.get_at("f", 3).await,
            Err(AppError::Rejected(r)) if r.field.as_deref() == Some("revision")
        ));
        let numbers: Vec<i64> = frameworks
            .revisions("f", 0, 10)
            .await
            .unwrap()
            .iter()
            .map(|r| r.revision)
            .collect();
        assert_eq!(numbers, [1, 2]);
        // Each revision compiles to its own template.
        let one = frameworks.template_at("f", 1).await.unwrap();
        let two = frameworks.template("f").await.unwrap().unwrap();
        assert_eq!((one.revision, two.revision), (1, 2));
        assert_eq!(one.def, def("f"));
    }
}
