-- The sweep service's queue and results. Applied once, in order, by the server at start
-- (schema_migrations records what ran). Times are Unix seconds (REAL).

CREATE TABLE sweeps (
  id          INTEGER PRIMARY KEY,
  name        TEXT    NOT NULL CHECK (length(name) BETWEEN 1 AND 200),
  priority    INTEGER NOT NULL DEFAULT 0,
  spec        TEXT    NOT NULL,          -- the submitted body, as JSON
  created_at  REAL    NOT NULL
);

-- One stored result per identity: canonical parameters (every key) plus the engine version.
CREATE TABLE results (
  id              INTEGER PRIMARY KEY,
  identity        TEXT    NOT NULL UNIQUE,
  job_id          INTEGER NOT NULL,      -- the job that computed it
  pressure        REAL    NOT NULL,
  gamma           REAL    NOT NULL,
  mu              REAL    NOT NULL,
  seed            INTEGER NOT NULL,
  delta_phi       REAL,                  -- NULL where the engine reported a non-finite value
  delta_phi_err   REAL,
  phi0            REAL,
  storage_modulus REAL,
  loss_modulus    REAL,
  result          TEXT    NOT NULL,      -- the engine's full result JSON
  engine_version  TEXT    NOT NULL,
  git_commit      TEXT    NOT NULL,
  build_type      TEXT    NOT NULL,
  host            TEXT    NOT NULL,
  worker_id       TEXT    NOT NULL,
  started_at      REAL    NOT NULL,
  finished_at     REAL    NOT NULL,
  wall_time_s     REAL    NOT NULL
);
CREATE INDEX results_by_params ON results (pressure, mu, gamma, seed);

CREATE TABLE jobs (
  id            INTEGER PRIMARY KEY,
  sweep_id      INTEGER NOT NULL REFERENCES sweeps (id),
  priority      INTEGER NOT NULL DEFAULT 0,   -- the sweep's, copied so the claim is one index seek
  identity      TEXT    NOT NULL,
  params        TEXT    NOT NULL,        -- canonical parameters JSON
  pressure      REAL    NOT NULL,
  gamma         REAL    NOT NULL,
  mu            REAL    NOT NULL,
  seed          INTEGER NOT NULL,
  state         TEXT    NOT NULL DEFAULT 'queued'
                CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  attempts      INTEGER NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  max_attempts  INTEGER NOT NULL CHECK (max_attempts >= 1),
  worker_id     TEXT,
  lease_expires REAL,
  progress      TEXT,                    -- the latest heartbeat's progress JSON
  error         TEXT,
  result_id     INTEGER REFERENCES results (id),
  reused        INTEGER NOT NULL DEFAULT 0 CHECK (reused IN (0, 1)),
  created_at    REAL    NOT NULL,
  started_at    REAL,
  finished_at   REAL,
  UNIQUE (sweep_id, identity),
  -- A done job has its result; a running one has its worker and lease.
  CHECK (state <> 'done' OR result_id IS NOT NULL),
  CHECK (state <> 'running' OR (worker_id IS NOT NULL AND lease_expires IS NOT NULL))
);
CREATE INDEX jobs_queue ON jobs (state, priority DESC, id);
CREATE INDEX jobs_by_identity ON jobs (identity, state);
CREATE INDEX jobs_by_sweep ON jobs (sweep_id, state, reused);

-- Workers seen, for the count of active ones and the ETA.
CREATE TABLE workers (
  id         TEXT PRIMARY KEY,
  host       TEXT NOT NULL,
  last_seen  REAL NOT NULL
);
