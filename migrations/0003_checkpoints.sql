-- Checkpoints: a change no longer rewrites the session's whole snapshot. `snapshot` is the state
-- after `snapshot_version` change sets (a checkpoint, rewritten only now and then); the state at
-- `version` is that snapshot with the events after `snapshot_version` applied in order. Every
-- snapshot written before this migration was current, so its checkpoint is its version.

ALTER TABLE sessions ADD COLUMN snapshot_version INTEGER NOT NULL DEFAULT 0;

UPDATE sessions SET snapshot_version = version;
