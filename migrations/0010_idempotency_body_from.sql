-- Idempotency records sized by the request (issue 22, item 3): a session's answer is no longer
-- stored with its key. `body_version` names the session version (of `session_id`) whose view
-- is the body; a replay rebuilds it from the log. Rows written before keep their body and a NULL
-- `body_version`, and replay as stored.
-- New rows keep the first 32 hex characters of the fingerprint, and a NULL `session_id` when
-- the session is the key's scope (a change's answer).
ALTER TABLE idempotency ADD COLUMN body_version INTEGER;

-- A keyed write then adds one row to one B-tree: the two indexes of 0004 each added a page to
-- every keyed commit. Answers about a session are deleted with it through the primary key when
-- the session is their scope (its changes), and through this partial index otherwise (its
-- creation), which only those rows enter. Expired rows are purged by an occasional scan instead
-- of through an index by age.
DROP INDEX idempotency_by_session;
DROP INDEX idempotency_by_age;
CREATE INDEX idempotency_about_session ON idempotency (session_id)
    WHERE session_id IS NOT NULL AND session_id <> scope;
