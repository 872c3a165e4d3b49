-- Adaptive sweeps (issue 18): a sweep whose spec carries a "goal" is refined by the server, a
-- round at a time. Round 0 is the submitted grid; each later round is planned when the jobs
-- before it have all finished, and written in one transaction with the jobs it adds. The key
-- (sweep_id, round) makes a round plannable once: a server killed while planning, or restarted
-- with a batch complete, plans it again from scratch or finds it taken, never twice.
CREATE TABLE refinement_rounds (
  sweep_id        INTEGER NOT NULL REFERENCES sweeps (id),
  round           INTEGER NOT NULL CHECK (round >= 0),
  planned_at      REAL    NOT NULL,
  jobs            INTEGER NOT NULL CHECK (jobs >= 0),   -- jobs the round added to the sweep
  estimated_cpu_s REAL    NOT NULL,
  spent_cpu_s     REAL    NOT NULL,                     -- on the sweep's computed results, when planned
  -- batch: it added jobs, refinement goes on; otherwise why it stopped.
  outcome         TEXT    NOT NULL CHECK (outcome IN ('batch', 'goal', 'budget', 'cap', 'cancelled')),
  reason          TEXT    NOT NULL,
  PRIMARY KEY (sweep_id, round)
);

-- What each round decided and why ("γ = 0.00316 inserted at P̂ = 0.0002, μ = 1: δφ changes sign
-- beyond 2σ between ..."): one row per point refined.
CREATE TABLE refinement_decisions (
  sweep_id  INTEGER NOT NULL,
  round     INTEGER NOT NULL,
  seq       INTEGER NOT NULL CHECK (seq >= 0),
  kind      TEXT    NOT NULL CHECK (kind IN ('grid', 'gamma', 'seeds')),
  pressure  REAL,
  mu        REAL,
  gamma     REAL,
  seeds     TEXT    NOT NULL,           -- a JSON array: the seeds run at (pressure, mu, gamma)
  jobs      INTEGER NOT NULL CHECK (jobs >= 0),  -- with the unsheared controls of new seeds
  reason    TEXT    NOT NULL,
  PRIMARY KEY (sweep_id, round, seq),
  FOREIGN KEY (sweep_id, round) REFERENCES refinement_rounds (sweep_id, round)
);
