-- Labels and search. A session's labels (a small map of strings) are rows of `session_labels`,
-- written in the same transaction as the change that sets them, so the list can filter on them
-- through an index. Sessions of earlier databases have none.
-- The list also filters and orders on the current decision's status and selected option and on
-- the time of the latest change, and shows the current preference rows: each gets a column of
-- `sessions`, kept up to date by every change and filled here for the existing rows (from the
-- stored decision, `updated_at`, and the checkpoint with the preferences of the events after it).

CREATE TABLE session_labels (
    session_id  TEXT NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
    key         TEXT NOT NULL,
    value       TEXT NOT NULL,
    PRIMARY KEY (session_id, key)
) WITHOUT ROWID;

CREATE INDEX session_labels_by_value ON session_labels (key, value, session_id);

ALTER TABLE sessions ADD COLUMN status TEXT NOT NULL DEFAULT '';     -- "resolved" | "tie"
ALTER TABLE sessions ADD COLUMN selected TEXT;                       -- option id, or NULL
ALTER TABLE sessions ADD COLUMN updated_ms INTEGER NOT NULL DEFAULT 0;
ALTER TABLE sessions ADD COLUMN preferences TEXT NOT NULL DEFAULT '{}'; -- user -> option -> sign (JSON)

-- `updated_at` is RFC 3339 UTC with milliseconds; julianday's double is exact to ~0.05 ms here,
-- so rounding gives the millisecond.
UPDATE sessions
SET status = json_extract(decision, '$.status'),
    selected = json_extract(decision, '$.selected'),
    updated_ms = CAST(ROUND((julianday(updated_at) - 2440587.5) * 86400000.0) AS INTEGER);

-- An event's preferences are complete rows of the users it names, so merging them over the
-- checkpoint's rows in version order gives the current rows.
CREATE TEMP TABLE current_preferences AS
WITH RECURSIVE replay (session_id, version, preferences) AS (
    SELECT session_id, version, json_extract(snapshot, '$.preferences') FROM checkpoints
    UNION ALL
    SELECT r.session_id, e.version,
           CASE WHEN json_type(e.change, '$.preferences') = 'object'
                THEN json_patch(r.preferences, json_extract(e.change, '$.preferences'))
                ELSE r.preferences END
    FROM replay r JOIN events e ON e.session_id = r.session_id AND e.version = r.version + 1
)
SELECT r.session_id, r.preferences FROM replay r
JOIN sessions s ON s.id = r.session_id AND s.version = r.version;

UPDATE sessions
SET preferences = COALESCE(
    (SELECT preferences FROM current_preferences p WHERE p.session_id = sessions.id), '{}');

DROP TABLE current_preferences;

CREATE INDEX sessions_recently_updated ON sessions (updated_ms DESC, id DESC);
