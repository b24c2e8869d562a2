-- pathlab's store on PostgreSQL: the same tables as migrations/sqlite (0001 and
-- 0002 together), the same text in every column. Timestamps are text in the
-- store's one form (YYYY-MM-DDTHH:MM:SS.mmmZ, UTC), compared bytewise (COLLATE
-- "C"), so that records and cursors are identical on both backends.

CREATE TABLE worlds (
    id          TEXT COLLATE "C" PRIMARY KEY NOT NULL,
    world_json  TEXT NOT NULL,
    created_at  TEXT COLLATE "C" NOT NULL
        DEFAULT to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"')
);

CREATE TABLE experiments (
    id           TEXT COLLATE "C" PRIMARY KEY NOT NULL,
    spec_json    TEXT NOT NULL,
    worlds_json  TEXT NOT NULL,
    planned      BIGINT NOT NULL,
    done         BIGINT NOT NULL DEFAULT 0,
    failed       BIGINT NOT NULL DEFAULT 0,
    created_at   TEXT COLLATE "C" NOT NULL
        DEFAULT to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"'),
    started_at   TEXT COLLATE "C",
    finished_at  TEXT COLLATE "C",
    cancelled_at TEXT COLLATE "C",
    priority     BIGINT NOT NULL DEFAULT 0,
    claim_seq    BIGINT NOT NULL DEFAULT 0
);

CREATE TABLE runs (
    id              BIGSERIAL PRIMARY KEY,
    experiment_id   TEXT COLLATE "C" NOT NULL REFERENCES experiments(id),
    world           TEXT COLLATE "C" NOT NULL,
    planner         TEXT COLLATE "C" NOT NULL,
    run_index       BIGINT NOT NULL,
    state           TEXT NOT NULL DEFAULT 'pending',
    outcome         TEXT,
    record_json     TEXT,
    trajectory_json TEXT,
    error           TEXT,
    finished_at     TEXT COLLATE "C",
    attempts        BIGINT NOT NULL DEFAULT 0,
    lease_owner     TEXT,
    lease_expires   BIGINT,
    UNIQUE (experiment_id, world, planner, run_index)
);

CREATE INDEX runs_by_experiment ON runs (experiment_id, id);
CREATE INDEX runs_queue ON runs (experiment_id, state, id);
CREATE INDEX runs_leases ON runs (state, lease_expires);
CREATE INDEX runs_by_state ON runs (state);
CREATE INDEX experiments_open ON experiments (priority DESC, claim_seq, created_at, id)
    WHERE cancelled_at IS NULL AND finished_at IS NULL;
CREATE INDEX experiments_claim_seq ON experiments (claim_seq);

CREATE TABLE probe (
    id  BIGINT PRIMARY KEY NOT NULL,
    at  TEXT NOT NULL
);
