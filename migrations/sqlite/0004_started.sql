-- Attempts are spent when a run starts (issue 21), not when it is claimed. A
-- claim takes a small batch; a worker marks each run `started` just before
-- executing it, which adds one to `spent`. `attempts` still counts claims: it
-- is the fencing token. A run ends `failed` once `spent` reaches the attempt
-- limit; a claim that lapses (lease expired, process gone) before its run
-- started spends nothing, and one that lapses after keeps it spent (the run
-- may be what killed the process: out of memory, an abort, a stack overflow),
-- so a run that kills every process that tries it still ends.
-- Rows from before: every claim counts as spent, running ones as started.
ALTER TABLE runs ADD COLUMN started INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN spent INTEGER NOT NULL DEFAULT 0;
UPDATE runs SET spent = attempts;
UPDATE runs SET started = 1 WHERE state = 'running';
