-- volperf schema 15: what a pass over a volume file found (issue 33), so that a later `volperf plan --volume`
-- on the same file answers without reading it again (src/plan/volume_file.hpp). Derived data, like
-- plan_cache: merge and export ignore these tables, and any row may be deleted at any time (it is
-- recomputed on the next use).

-- A file as the file system describes it, to the content hash its voxels had. `identity` is the header's and
-- the data file's device, inode, size and modification and change times (ns); any change to either file
-- changes it, and the file is read again.
CREATE TABLE file_pass (
  path         TEXT PRIMARY KEY,              -- the header file, absolute
  identity     TEXT NOT NULL,
  content_hash TEXT NOT NULL,
  stats        TEXT NOT NULL CHECK (json_valid(stats)),  -- value range and statistics at the default options
  pass_seconds REAL NOT NULL CHECK (pass_seconds >= 0),  -- wall time of the pass that read it
  bytes        INTEGER NOT NULL CHECK (bytes >= 0),      -- voxel bytes read
  created_at   TEXT NOT NULL
) STRICT;

-- By content hash: the brick summary the work estimate walks (scene/brick_summary.hpp), compressed, so a
-- new frame sequence or a new build estimates again without a pass over the file.
CREATE TABLE brick_summary (
  content_hash TEXT NOT NULL,
  brick_size   INTEGER NOT NULL CHECK (brick_size > 0),
  format       INTEGER NOT NULL,
  summary      BLOB NOT NULL,
  created_at   TEXT NOT NULL,
  PRIMARY KEY (content_hash, brick_size, format)
) STRICT;

-- By content hash and a key of the frames, the estimator and this build: the estimated work (JSON).
CREATE TABLE work_estimate (
  content_hash TEXT NOT NULL,
  key          TEXT NOT NULL,
  estimate     TEXT NOT NULL CHECK (json_valid(estimate)),
  created_at   TEXT NOT NULL,
  PRIMARY KEY (content_hash, key)
) STRICT;

-- plan_cache also keeps the volume step's extrapolation validation (scheme 'extrapolation',
-- model/extrapolation.hpp): each held-out error with the size ratio it was made at (`ratios`, aligned with
-- `log_errors`). A cache: recreated empty, every entry is recomputed on first use.
DROP TABLE IF EXISTS plan_cache;
CREATE TABLE plan_cache (
  fingerprint      TEXT PRIMARY KEY,              -- FNV-1a 64 (hex) of everything the result depends on
  model            TEXT NOT NULL,
  scheme           TEXT NOT NULL CHECK (scheme IN ('logo', 'lovo', 'transfer', 'extrapolation')),
  data_kind        TEXT NOT NULL,                 -- which training data (one row kept per model, scheme, kind)
  rows             INTEGER NOT NULL CHECK (rows >= 0),
  predicted        INTEGER NOT NULL CHECK (predicted >= 0 AND predicted <= rows),
  median_rel_error REAL,
  mean_rel_error   REAL,
  coverage_80      REAL,                          -- share of held-out rows inside their inner-fold interval
  log_errors       TEXT NOT NULL CHECK (json_valid(log_errors)),  -- held-out log(measured / predicted)
  ratios           TEXT CHECK (ratios IS NULL OR json_valid(ratios)),  -- 'extrapolation': size ratio per error
  cv_ms            REAL NOT NULL CHECK (cv_ms >= 0),              -- wall time of the cross-validation
  created_at       TEXT NOT NULL
) STRICT;
