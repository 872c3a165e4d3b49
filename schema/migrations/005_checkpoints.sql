-- Checkpoints of running jobs (issue 16): the latest one a worker uploaded for each job
-- (POST /api/worker/jobs/{id}/checkpoint), handed to the next attempt's claim so that a
-- requeued job goes on from it instead of starting from zero. One row per job, replaced by each
-- upload; removed once the job is done, failed or cancelled.
CREATE TABLE checkpoints (
  job_id          INTEGER PRIMARY KEY REFERENCES jobs (id),
  attempt         INTEGER NOT NULL,      -- the attempt that wrote it
  worker_id       TEXT    NOT NULL,
  engine_version  TEXT    NOT NULL,
  step            INTEGER NOT NULL,      -- the engine's step at the checkpoint
  phase           TEXT    NOT NULL,      -- growth, relaxation or shear
  fraction        REAL,                  -- of the whole run, as the progress reports it
  position        TEXT    NOT NULL,      -- "shear, cycle 3.5 of 20, step 123456"
  bytes           INTEGER NOT NULL,
  data            BLOB    NOT NULL,      -- the engine's checkpoint file (engine/include/dilatancy/checkpoint.hpp)
  created_at      REAL    NOT NULL
);
