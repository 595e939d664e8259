-- Idempotency-Key (IETF httpapi draft): the first outcome of a request made with a key, kept so a
-- retry with the same key answers it again instead of applying the change twice. Written in the
-- same transaction as the change it answers. `scope` is the session id for a change set, or the
-- collection a create adds to (`/v1/sessions`, `/v1/frameworks`); `principal` is the API key's
-- name ('' when the server runs without keys), so clients never see each other's answers.
-- `session_id` is the session the answer is about (changed or created), so a deleted session's
-- keys go with it.

CREATE TABLE idempotency (
    scope       TEXT NOT NULL,
    principal   TEXT NOT NULL,
    key         TEXT NOT NULL,
    fingerprint TEXT NOT NULL,             -- hex SHA-256 of the request (method, route, headers, body)
    status      INTEGER NOT NULL,
    headers     TEXT NOT NULL,             -- JSON array of [name, value]
    body        BLOB NOT NULL,
    created_ms  INTEGER NOT NULL,
    session_id  TEXT,
    PRIMARY KEY (scope, principal, key)
) WITHOUT ROWID;

CREATE INDEX idempotency_by_age ON idempotency (created_ms);
CREATE INDEX idempotency_by_session ON idempotency (session_id) WHERE session_id IS NOT NULL;
