-- The readiness probe adds a row of this size (and drops the one before), so
-- that it needs new space as a run's result does: an update in place of a
-- small row succeeds on a full disk.
ALTER TABLE probe ADD COLUMN payload BYTEA;
