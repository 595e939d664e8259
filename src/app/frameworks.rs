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
