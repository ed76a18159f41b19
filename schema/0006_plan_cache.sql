-- Cross-validation results the planner reuses between queries (volperf plan). Derived data only: keyed by
-- a fingerprint of the model, the question, this build and every training row, so new data or a new
-- build simply misses; rows may be deleted at any time, and merge and export ignore them.
CREATE TABLE plan_cache (
  fingerprint      TEXT PRIMARY KEY,              -- FNV-1a 64 (hex) of everything the result depends on
  model            TEXT NOT NULL,
  scheme           TEXT NOT NULL CHECK (scheme IN ('logo', 'lovo')),
  data_kind        TEXT NOT NULL,                 -- which training data (one row kept per model, scheme, kind)
  rows             INTEGER NOT NULL CHECK (rows >= 0),
  predicted        INTEGER NOT NULL CHECK (predicted >= 0 AND predicted <= rows),
  median_rel_error REAL,
  mean_rel_error   REAL,
  log_errors       TEXT NOT NULL CHECK (json_valid(log_errors)),  -- sorted held-out log(measured / predicted)
  cv_ms            REAL NOT NULL CHECK (cv_ms >= 0),              -- wall time of the cross-validation
  created_at       TEXT NOT NULL
) STRICT;
