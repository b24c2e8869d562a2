-- pathlab's store: worlds, experiments and their runs. The runs table is also the
-- job queue: a run is pending until a worker claims it (running), then done or
-- failed; cancelling an experiment marks its unfinished runs cancelled.

CREATE TABLE worlds (
    id          TEXT PRIMARY KEY NOT NULL,
    world_json  TEXT NOT NULL,
    created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE experiments (
    id           TEXT PRIMARY KEY NOT NULL,
    -- The request as accepted, with world ids and parameters in full.
    spec_json    TEXT NOT NULL,
    -- The worlds as they were at submission, so that runs never depend on later edits.
    worlds_json  TEXT NOT NULL,
    planned      INTEGER NOT NULL,
    done         INTEGER NOT NULL DEFAULT 0,
    failed       INTEGER NOT NULL DEFAULT 0,
    created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at   TEXT,
    finished_at  TEXT,
    cancelled_at TEXT
);

CREATE TABLE runs (
    id             INTEGER PRIMARY KEY,
    experiment_id  TEXT NOT NULL REFERENCES experiments(id),
    world          TEXT NOT NULL,
    planner        TEXT NOT NULL,
    run_index      INTEGER NOT NULL,
    -- pending | running | done | failed | cancelled
    state          TEXT NOT NULL DEFAULT 'pending',
    outcome        TEXT,
    -- The run record as JSON (without the trajectory, which is stored apart).
    record_json    TEXT,
    trajectory_json TEXT,
    error          TEXT,
    finished_at    TEXT,
    UNIQUE (experiment_id, world, planner, run_index)
);

CREATE INDEX runs_by_state ON runs (state, id);
CREATE INDEX runs_by_experiment ON runs (experiment_id, id);
