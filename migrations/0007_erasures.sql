-- Erasures: deleting a session removes its state and its whole event log (a person's data can
-- be removed), and leaves this record in the same transaction, so the audit trail shows that,
-- when and by whom a session was erased without keeping what it said. Only label *keys* are
-- kept (never their values, which may identify a person). Records are kept indefinitely.
-- (0006 is left free: the decision-id lookup needs no migration, since 0001 declared
-- `events.decision_id` UNIQUE, which gives it an index.)

CREATE TABLE erasures (
    seq          INTEGER PRIMARY KEY AUTOINCREMENT, -- the list's order and cursor, newest first
    session_id   TEXT NOT NULL,
    framework    TEXT NOT NULL,
    label_keys   TEXT NOT NULL,            -- JSON array of the session's label keys
    events       INTEGER NOT NULL,         -- how many events were erased with it
    actor        TEXT,                     -- the API key's name, or the actor the request named
    on_behalf_of TEXT,                     -- with API keys on, the actor the request named
    erased_at    TEXT NOT NULL             -- RFC 3339, UTC
);
