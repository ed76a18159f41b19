-- volperf schema 8: dynamic frame prediction (`volperf frame`). Every measured frame of a run of kind
-- 'frame' with its raw kernel timings and its features, so a model can be refitted later from the database
-- alone; features are stored one row per name, so a new feature needs no migration. The models the run
-- fitted are kept beside them for comparison.

CREATE TABLE frame (
  frame_id          INTEGER PRIMARY KEY,
  run_id            INTEGER NOT NULL REFERENCES run (run_id) ON DELETE CASCADE,
  volume_id         INTEGER NOT NULL REFERENCES volume (volume_id),
  configuration_id  INTEGER NOT NULL REFERENCES configuration (configuration_id),
  role              TEXT NOT NULL CHECK (role IN ('train', 'test')),
  sequence          TEXT NOT NULL CHECK (sequence IN ('random', 'realistic')),
  seed              INTEGER NOT NULL,
  seq               INTEGER NOT NULL CHECK (seq >= 0),          -- position in its sequence
  n                 INTEGER NOT NULL CHECK (n > 0),             -- timed renders
  median_ms         REAL NOT NULL CHECK (median_ms > 0),
  mad_ms            REAL NOT NULL CHECK (mad_ms >= 0),
  min_ms            REAL NOT NULL CHECK (min_ms > 0 AND min_ms <= median_ms),
  samples           TEXT NOT NULL CHECK (json_valid(samples)),  -- every kernel time (ms), in order
  feature_us        REAL NOT NULL CHECK (feature_us >= 0),      -- per-frame feature pre-pass
  tf_us             REAL NOT NULL CHECK (tf_us >= 0),           -- per-brick opacity update (TF changes only)
  probe_rays        INTEGER NOT NULL CHECK (probe_rays > 0),
  probe_brick_steps INTEGER NOT NULL CHECK (probe_brick_steps >= 0),
  model_ms          REAL,                                       -- the run's model before correction
  predicted_ms      REAL,                                       -- with floor and error correction
  corrected         INTEGER CHECK (corrected IN (0, 1)),
  predict_us        REAL CHECK (predict_us IS NULL OR predict_us >= 0),
  UNIQUE (run_id, role, seq)
) STRICT;
CREATE INDEX frame_volume ON frame (volume_id);

CREATE TABLE frame_feature (
  frame_id INTEGER NOT NULL REFERENCES frame (frame_id) ON DELETE CASCADE,
  name     TEXT NOT NULL,
  value    REAL NOT NULL,
  PRIMARY KEY (frame_id, name)
) STRICT, WITHOUT ROWID;

CREATE TABLE frame_model (
  model_id   INTEGER PRIMARY KEY,
  run_id     INTEGER NOT NULL REFERENCES run (run_id) ON DELETE CASCADE,
  name       TEXT NOT NULL,
  form       TEXT NOT NULL CHECK (form IN ('linear', 'log', 'nonnegative')),  -- ms, log ms, ms with coefficients >= 0
  intercept  REAL NOT NULL,
  terms      TEXT NOT NULL CHECK (json_valid(terms)),           -- [{term, offset, coefficient, std_error}]
  floor_ms   REAL CHECK (floor_ms IS NULL OR floor_ms > 0),
  train_r2   REAL,
  test_r2    REAL,
  test_median_rel_error REAL,
  UNIQUE (run_id, name)
) STRICT;
