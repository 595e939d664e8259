-- Framework revisions (issue 24), as the SQLite migration 0011: every stored framework becomes its
-- revision 1; `frameworks.spec` stays the first revision's body and `frameworks.revision` names the
-- latest; every stored session runs on revision 1 until it is migrated.

CREATE TABLE framework_revisions (
    framework   TEXT NOT NULL REFERENCES frameworks (id),
    revision    BIGINT NOT NULL,
    spec        TEXT NOT NULL,
    tests       TEXT,
    actor       TEXT,
    note        TEXT,
    created_at  TEXT NOT NULL,
    PRIMARY KEY (framework, revision)
);

INSERT INTO framework_revisions (framework, revision, spec, created_at)
SELECT id, 1, spec, created_at FROM frameworks;

ALTER TABLE frameworks ADD COLUMN revision BIGINT NOT NULL DEFAULT 1;
ALTER TABLE sessions ADD COLUMN framework_revision BIGINT NOT NULL DEFAULT 1;

CREATE INDEX sessions_by_revision ON sessions (framework, framework_revision);
