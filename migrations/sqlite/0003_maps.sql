-- Occupancy maps (issue 13): immutable under their id (the map's name), like
-- worlds. The cells are a blob of width x height signed bytes (two's complement,
-- as ROS serialises int8[]), row-major from cell (0, 0); the rest is JSON.
CREATE TABLE maps (
    id          TEXT PRIMARY KEY NOT NULL,
    -- {"resolution", "origin", "width", "height"}
    meta_json   TEXT NOT NULL,
    cells       BLOB NOT NULL,
    created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
