-- Leases and fair scheduling (issue 10). A claimed run carries its lease: the
-- claiming process (lease_owner) and when the lease ends (lease_expires, ms since
-- the Unix epoch, by the database's clock). attempts counts claims and is the
-- fencing token: a result is stored only with the attempt that claimed it.
-- Experiments are served by priority, then least recently claimed first
-- (claim_seq), which is round-robin among equals.

ALTER TABLE experiments ADD COLUMN priority INTEGER NOT NULL DEFAULT 0;
ALTER TABLE experiments ADD COLUMN claim_seq INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN attempts INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN lease_owner TEXT;
ALTER TABLE runs ADD COLUMN lease_expires INTEGER;

DROP INDEX runs_by_state;
CREATE INDEX runs_queue ON runs (experiment_id, state, id);
CREATE INDEX runs_leases ON runs (state, lease_expires);
CREATE INDEX runs_by_state ON runs (state);
CREATE INDEX experiments_open ON experiments (priority DESC, claim_seq, created_at, id)
    WHERE cancelled_at IS NULL AND finished_at IS NULL;
CREATE INDEX experiments_claim_seq ON experiments (claim_seq);

-- One row, rewritten by the readiness probe: a write that fails while the disk
-- is full and succeeds once it is not.
CREATE TABLE probe (
    id  INTEGER PRIMARY KEY NOT NULL,
    at  TEXT NOT NULL
);
