-- Pilots under Slurm and offline batches (issue 8).
-- A job's estimated seconds on one core (dilatancy::estimate_cost, computed once when the job
-- is created): a pilot claims only a job it can finish before its time limit. NULL for jobs
-- created before this migration until the server fills them in at start.
ALTER TABLE jobs ADD COLUMN estimated_s REAL;
-- Where the latest claim of the job ran: the worker's host, and the Slurm job of the pilot
-- ("12345_7" for an array task, "12345" otherwise; NULL outside Slurm).
ALTER TABLE jobs ADD COLUMN host TEXT;
ALTER TABLE jobs ADD COLUMN slurm_job TEXT;
-- The Slurm job of the pilot that computed a result (its provenance; NULL outside Slurm).
ALTER TABLE results ADD COLUMN slurm_job TEXT;

-- Jobs leased to a file for nodes that cannot reach the server. The jobs themselves are
-- 'running' under worker_id 'export-<id>' until their lease (the export's) runs out.
CREATE TABLE exports (
  id            INTEGER PRIMARY KEY,
  created_at    REAL    NOT NULL,
  lease_expires REAL    NOT NULL,
  jobs          INTEGER NOT NULL CHECK (jobs >= 0)
);
