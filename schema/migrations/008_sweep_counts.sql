-- A sweep's jobs counted per state as they change (issue 33), so a sweep's summary, its event
-- and its ETA read a handful of rows instead of counting 10^5 jobs at every heartbeat. The
-- triggers run inside the statement that changes the job, so a count is always in the same
-- transaction as the change it counts; a job, never moved to another sweep, only changes
-- state, reused and estimated_s. A test compares these with a full count after a
-- chaos run (scripts/chaos.py) and after the store's own changes (tests/test_store.cpp).
CREATE TABLE sweep_counts (
  sweep_id    INTEGER NOT NULL REFERENCES sweeps (id),
  state       TEXT    NOT NULL,
  jobs        INTEGER NOT NULL DEFAULT 0,
  reused      INTEGER NOT NULL DEFAULT 0,
  estimated   INTEGER NOT NULL DEFAULT 0,  -- jobs with an estimated_s
  estimated_s REAL    NOT NULL DEFAULT 0,  -- its sum (the ETA's work left)
  PRIMARY KEY (sweep_id, state)
) WITHOUT ROWID;

INSERT INTO sweep_counts (sweep_id, state, jobs, reused, estimated, estimated_s)
  SELECT sweep_id, state, COUNT(*), SUM(reused), COUNT(estimated_s), COALESCE(SUM(estimated_s), 0)
  FROM jobs GROUP BY sweep_id, state;

-- A sweep's jobs are inserted by one statement of the store (Store::insert_jobs_in), which
-- recounts the sweep once after inserting them, in the same transaction: a trigger per row
-- doubled the time to submit 10^5 jobs.

CREATE TRIGGER sweep_counts_update AFTER UPDATE OF state, reused, estimated_s ON jobs
  WHEN OLD.state IS NOT NEW.state OR OLD.reused IS NOT NEW.reused OR OLD.estimated_s IS NOT NEW.estimated_s
BEGIN
  UPDATE sweep_counts SET jobs = jobs - 1, reused = reused - OLD.reused,
                          estimated = estimated - (OLD.estimated_s IS NOT NULL),
                          estimated_s = estimated_s - COALESCE(OLD.estimated_s, 0)
    WHERE sweep_id = OLD.sweep_id AND state = OLD.state;
  INSERT OR IGNORE INTO sweep_counts (sweep_id, state) VALUES (NEW.sweep_id, NEW.state);
  UPDATE sweep_counts SET jobs = jobs + 1, reused = reused + NEW.reused,
                          estimated = estimated + (NEW.estimated_s IS NOT NULL),
                          estimated_s = estimated_s + COALESCE(NEW.estimated_s, 0)
    WHERE sweep_id = NEW.sweep_id AND state = NEW.state;
END;

CREATE TRIGGER sweep_counts_delete AFTER DELETE ON jobs BEGIN
  UPDATE sweep_counts SET jobs = jobs - 1, reused = reused - OLD.reused,
                          estimated = estimated - (OLD.estimated_s IS NOT NULL),
                          estimated_s = estimated_s - COALESCE(OLD.estimated_s, 0)
    WHERE sweep_id = OLD.sweep_id AND state = OLD.state;
END;

-- The ETA's longest job left: MAX(estimated_s) of a sweep's queued or running jobs, an index
-- seek per state. A sweep's job pages in id order, and its done jobs in the order of the
-- results' pages (the point, then the job), without sorting the sweep at every page.
CREATE INDEX jobs_by_sweep_estimate ON jobs (sweep_id, state, estimated_s);
CREATE INDEX jobs_by_sweep_id ON jobs (sweep_id);
CREATE INDEX jobs_by_sweep_point ON jobs (sweep_id, state, pressure, mu, gamma, seed);
DROP INDEX jobs_by_sweep;
