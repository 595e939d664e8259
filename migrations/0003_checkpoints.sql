-- Checkpoints: a change set no longer rewrites the session's whole state. A session's state is
-- its checkpoint (the snapshot after `version` change sets, rewritten only now and then) with the
-- events after that version applied in order. Checkpoints have their own table so that a change,
-- which updates the session's row (version, decision), never rewrites one: SQLite rewrites a whole
-- row, overflow pages included, whenever the row's size changes.
-- Every snapshot written before this migration was current, so it becomes the checkpoint of its
-- version; `sessions.snapshot` is superseded (emptied; the column stays, as 0001 declares it).

CREATE TABLE checkpoints (
    session_id  TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
    version     INTEGER NOT NULL,
    snapshot    TEXT NOT NULL              -- session state after `version` change sets (JSON)
);

INSERT INTO checkpoints (session_id, version, snapshot)
SELECT id, version, snapshot FROM sessions;

UPDATE sessions SET snapshot = '';
