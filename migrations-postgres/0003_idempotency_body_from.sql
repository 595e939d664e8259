-- Idempotency records sized by the request, as SQLite migration 0010: `body_version` names the
-- session version (of `session_id`) whose view is the body, rebuilt from the log on replay; rows
-- written before keep their body and a NULL `body_version`.
ALTER TABLE idempotency ADD COLUMN body_version BIGINT;
