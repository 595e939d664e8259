-- Framework revisions (issue 24): a framework is a numbered list of immutable revisions. Every
-- framework stored before this migration becomes its revision 1, as it was; `frameworks.spec`
-- stays the first revision's body (it is never rewritten) and `frameworks.revision` names the
-- latest. A session runs on one revision (`sessions.framework_revision`) until it is migrated:
-- every session stored before this migration runs on revision 1.

CREATE TABLE framework_revisions (
    framework   TEXT NOT NULL REFERENCES frameworks (id),
    revision    INTEGER NOT NULL,
    spec        TEXT NOT NULL,             -- the framework of this revision (JSON, as frameworks.spec)
    tests       TEXT,                      -- the test cases it carries (JSON array), or NULL
    actor       TEXT,                      -- who made it (the API key's name, or the named actor)
    note        TEXT,                      -- a one-line note on why
    created_at  TEXT NOT NULL,
    PRIMARY KEY (framework, revision)
) WITHOUT ROWID;

INSERT INTO framework_revisions (framework, revision, spec, created_at)
SELECT id, 1, spec, created_at FROM frameworks;

ALTER TABLE frameworks ADD COLUMN revision INTEGER NOT NULL DEFAULT 1;
ALTER TABLE sessions ADD COLUMN framework_revision INTEGER NOT NULL DEFAULT 1;

CREATE INDEX sessions_by_revision ON sessions (framework, framework_revision);
