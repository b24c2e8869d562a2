-- Occupancy maps (issue 13), as migrations/sqlite/0003_maps.sql: immutable under
-- their id; the cells a byte string of width x height signed bytes.
CREATE TABLE maps (
    id          TEXT COLLATE "C" PRIMARY KEY NOT NULL,
    meta_json   TEXT NOT NULL,
    cells       BYTEA NOT NULL,
    created_at  TEXT COLLATE "C" NOT NULL
        DEFAULT to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"')
);
