-- The accuracy–cost study (issue 7). Numbered 004: 003 is taken by another branch; the server
-- applies every migration it has not recorded yet, in number order, so the two merge in
-- either order (they touch different tables and columns).

-- The CPU time of the engine's thread (CLOCK_THREAD_CPUTIME_ID): the cost figure, steadier
-- than wall time on a shared machine. NULL for results stored before, or from older workers.
ALTER TABLE results ADD COLUMN cpu_time_s REAL;

-- The sweep's estimated seconds per job at submission (dilatancy::estimate_cost: a preset's
-- measured cost where the job's parameters are the preset's, else the model), for the ETA
-- until the sweep's own jobs give a figure; and whether every job's estimate was measured.
ALTER TABLE sweeps ADD COLUMN estimated_job_s REAL;
ALTER TABLE sweeps ADD COLUMN estimate_measured INTEGER;

-- Which study point each job of a study sweep belongs to: a reference point (its index in the
-- sweep's product pressure × mu × gamma), a knob and its value, or a preset. One job may
-- serve several points (the base settings lie on every knob's curve; seed 1 … k serve every
-- seeds count ≥ k), hence a table of its own.
CREATE TABLE study_points (
  sweep_id   INTEGER NOT NULL REFERENCES sweeps (id),
  job_id     INTEGER NOT NULL REFERENCES jobs (id),
  reference  INTEGER NOT NULL CHECK (reference >= 0),
  knob       TEXT    NOT NULL,          -- dt, frequency, n, transient_cycles, measured_cycles, seeds, preset
  value      REAL,                      -- the knob's value; NULL for knob = 'preset'
  preset     TEXT,                      -- the preset's name for knob = 'preset', else NULL
  CHECK ((knob = 'preset') = (preset IS NOT NULL AND value IS NULL))
);
CREATE INDEX study_points_by_sweep ON study_points (sweep_id, reference, knob, value);
