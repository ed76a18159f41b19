-- plan_cache also keeps the CPU-to-GPU transfer cross-validation (scheme 'transfer') and the coverage
-- of its 80 % inner-fold intervals. A cache: recreated empty, every entry is recomputed on first use.
DROP TABLE IF EXISTS plan_cache;
CREATE TABLE plan_cache (
  fingerprint      TEXT PRIMARY KEY,              -- FNV-1a 64 (hex) of everything the result depends on
  model            TEXT NOT NULL,
  scheme           TEXT NOT NULL CHECK (scheme IN ('logo', 'lovo', 'transfer')),
  data_kind        TEXT NOT NULL,                 -- which training data (one row kept per model, scheme, kind)
  rows             INTEGER NOT NULL CHECK (rows >= 0),
  predicted        INTEGER NOT NULL CHECK (predicted >= 0 AND predicted <= rows),
  median_rel_error REAL,
  mean_rel_error   REAL,
  coverage_80      REAL,                          -- share of held-out rows inside their inner-fold interval
  log_errors       TEXT NOT NULL CHECK (json_valid(log_errors)),  -- sorted held-out log(measured / predicted)
  cv_ms            REAL NOT NULL CHECK (cv_ms >= 0),              -- wall time of the cross-validation
  created_at       TEXT NOT NULL
) STRICT;
