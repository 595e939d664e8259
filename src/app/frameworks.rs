//! The framework catalogue: stored framework definitions and their compiled templates (frameworks
//! never change once created, so a compiled one is kept for the process's life).

use std::collections::HashMap;
use std::sync::{Arc, RwLock};

use tracing::Instrument;

use super::clock::Clock;
use super::error::AppError;
use super::idempotency::{Idempotency, Outcome, Write};
use super::session::{FrameworkDef, Template};
use super::store::{FrameworkRecord, Insert, SessionStore};

/// The catalogue over one store.
pub struct Frameworks {
    store: Arc<dyn SessionStore>,
    clock: Arc<dyn Clock>,
    idempotency: Arc<Idempotency>,
    /// Compiled templates by id.
    templates: RwLock<HashMap<String, Arc<Template>>>,
}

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

    /// Stores a validated template; [`AppError::Exists`] when the id is taken.
    pub async fn create(&self, template: Template) -> Result<FrameworkRecord, AppError> {
        match self.create_with(template, Write::default()).await? {
            Outcome::Done(record) => Ok(record),
            // Only a write with an idempotency key can be a replay.
            Outcome::Replayed(_) => Err(AppError::KeyReused),
        }
    }

    /// [`Frameworks::create`], made as `write` says.
    pub async fn create_with(
        &self,
        template: Template,
        write: Write<'_, FrameworkRecord>,
    ) -> Result<Outcome<FrameworkRecord>, AppError> {
        let now = self.clock.now();
        let record = FrameworkRecord {
            def: template.def.clone(),
            builtin: false,
            created_at: now.text,
        };
        let remember = self.idempotency.hand_over(&write, &record, None, now.ms);
        let (store, stored) = (self.store.clone(), record.clone());
        let outcome = tokio::spawn(
            async move { store.insert_framework(&stored, remember.as_ref()).await }
                .instrument(tracing::Span::current()),
        )
        .await
        .map_err(AppError::Task)??;
        match (outcome, &write.idempotent) {
            (Insert::Done, _) => {
                self.write_templates()
                    .insert(template.def.id.clone(), Arc::new(template));
                Ok(Outcome::Done(record))
            }
            (Insert::Duplicate, Some(i)) => self.idempotency.replayed(i).await,
            (Insert::Exists | Insert::Duplicate, _) => Err(AppError::Exists(record.def.id)),
        }
    }

    /// The stored framework `id`.
    pub async fn get(&self, id: &str) -> Result<FrameworkRecord, AppError> {
        self.store
            .framework(id)
            .await?
            .ok_or_else(|| AppError::NotFound {
                what: "framework",
                id: id.to_string(),
            })
    }

    /// Frameworks by id after `after`.
    pub async fn list(
        &self,
        after: Option<&str>,
        limit: u32,
    ) -> Result<Vec<FrameworkRecord>, AppError> {
        Ok(self.store.frameworks(after, limit).await?)
    }

    /// The compiled framework `id`, or `None` when there is none.
    pub async fn template(&self, id: &str) -> Result<Option<Arc<Template>>, AppError> {
        if let Some(t) = self.read_templates().get(id) {
            return Ok(Some(t.clone()));
        }
        let Some(record) = self.store.framework(id).await? else {
            return Ok(None);
        };
        let template =
            Arc::new(
                Template::compile(record.def).map_err(|source| AppError::Compile {
                    id: id.to_string(),
                    source,
                })?,
            );
        self.write_templates()
            .insert(id.to_string(), template.clone());
        Ok(Some(template))
    }

    fn read_templates(&self) -> std::sync::RwLockReadGuard<'_, HashMap<String, Arc<Template>>> {
        self.templates.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write_templates(&self) -> std::sync::RwLockWriteGuard<'_, HashMap<String, Arc<Template>>> {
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
        let template = Template::compile(def("f")).unwrap();
        let record = frameworks.create(template.clone()).await.unwrap();
        assert!(!record.builtin);
        assert_eq!(frameworks.get("f").await.unwrap().def, def("f"));
        assert!(matches!(
            frameworks.create(template).await,
            Err(AppError::Exists(id)) if id == "f"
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
        let respond = |r: &FrameworkRecord| StoredResponse {
            status: 201,
            headers: vec![],
            body: r.def.id.clone().into_bytes(),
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
            .create_with(Template::compile(def("f")).unwrap(), write)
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
}
