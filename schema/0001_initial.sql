-- volperf schema 1. Keys that must survive a merge of databases from many machines are natural keys:
-- device.fingerprint, run.uuid, volume.content_hash, configuration.config_hash, external_source.name.
-- Integer ids are local to one file and are remapped on merge.

CREATE TABLE device (
  device_id         INTEGER PRIMARY KEY,
  fingerprint       TEXT NOT NULL UNIQUE,           -- stable across driver updates (see src/device)
  fingerprint_rule  TEXT NOT NULL,                  -- how it was derived: khr_uuid, pci, attributes, import
  origin            TEXT NOT NULL CHECK (origin IN ('opencl', 'import')),
  vendor            TEXT NOT NULL,
  name              TEXT NOT NULL,
  device_type       TEXT NOT NULL CHECK (device_type IN ('gpu', 'cpu', 'accelerator', 'other')),
  architecture      TEXT,
  compute_units     INTEGER CHECK (compute_units > 0),
  stream_processors INTEGER CHECK (stream_processors > 0),
  stream_processor_rule TEXT,
  max_clock_mhz     INTEGER CHECK (max_clock_mhz >= 0),
  global_mem_bytes  INTEGER CHECK (global_mem_bytes >= 0),
  local_mem_bytes   INTEGER CHECK (local_mem_bytes >= 0),
  max_alloc_bytes   INTEGER CHECK (max_alloc_bytes >= 0),
  image_support     INTEGER CHECK (image_support IN (0, 1)),
  vendor_bandwidth_gbs REAL CHECK (vendor_bandwidth_gbs > 0),   -- vendor/spec figure, GB = 1e9 bytes
  vendor_fp32_gflops   REAL CHECK (vendor_fp32_gflops > 0),
  vram_gb           REAL CHECK (vram_gb > 0),
  price_usd         REAL CHECK (price_usd > 0),
  first_seen        TEXT NOT NULL                   -- ISO 8601 UTC
) STRICT;

CREATE TABLE run (
  run_id         INTEGER PRIMARY KEY,
  uuid           TEXT NOT NULL UNIQUE,
  kind           TEXT NOT NULL CHECK (kind IN ('bench', 'collect', 'frame', 'render')),
  device_id      INTEGER REFERENCES device (device_id),
  host           TEXT NOT NULL,
  os             TEXT,
  tool_version   TEXT NOT NULL,
  git_revision   TEXT,
  kernel_hash    TEXT,                              -- FNV-1a 64 of the embedded kernel sources
  build_options  TEXT,
  platform       TEXT,
  driver_version TEXT,
  seed           INTEGER,
  parameters     TEXT CHECK (parameters IS NULL OR json_valid(parameters)),  -- the command's settings
  started_at     TEXT NOT NULL,
  finished_at    TEXT,
  status         TEXT NOT NULL CHECK (status IN ('running', 'complete', 'partial', 'failed')),
  status_reason  TEXT
) STRICT;
CREATE INDEX run_device ON run (device_id);

-- Micro-benchmark results: one row per (run, metric, width); a failed or unsupported one has no value.
CREATE TABLE device_measurement (
  measurement_id INTEGER PRIMARY KEY,
  run_id      INTEGER NOT NULL REFERENCES run (run_id) ON DELETE CASCADE,
  device_id   INTEGER NOT NULL REFERENCES device (device_id),
  metric      TEXT NOT NULL,        -- e.g. bandwidth_copy, bandwidth_read, fp32_mad, launch_latency
  width       INTEGER NOT NULL DEFAULT 1 CHECK (width > 0),   -- vector width (float = 1, float16 = 16)
  unit        TEXT NOT NULL,        -- GB/s, GFLOPS, us
  status      TEXT NOT NULL CHECK (status IN ('ok', 'unsupported', 'failed')),
  reason      TEXT,
  value       REAL,                 -- the reported figure (median), NULL unless status = 'ok'
  min_value   REAL,
  max_value   REAL,
  mad         REAL,
  cv          REAL,
  n           INTEGER CHECK (n >= 0),
  timer       TEXT CHECK (timer IN ('device', 'host')),
  bytes_per_launch INTEGER,
  flops_per_launch INTEGER,
  high_variance INTEGER NOT NULL DEFAULT 0 CHECK (high_variance IN (0, 1)),  -- cv > 5 %
  samples     TEXT CHECK (samples IS NULL OR json_valid(samples)),        -- raw per-launch values
  CHECK (status <> 'ok' OR value IS NOT NULL),
  UNIQUE (run_id, metric, width)
) STRICT;
CREATE INDEX device_measurement_device ON device_measurement (device_id, metric);

CREATE TABLE volume (
  volume_id     INTEGER PRIMARY KEY,
  content_hash  TEXT NOT NULL UNIQUE,   -- hash of dims, type and voxel bytes: same data, same volume
  name          TEXT NOT NULL,
  path          TEXT,
  format        TEXT NOT NULL,          -- qvis, nrrd, raw, generated
  dim_x INTEGER NOT NULL CHECK (dim_x > 0),
  dim_y INTEGER NOT NULL CHECK (dim_y > 0),
  dim_z INTEGER NOT NULL CHECK (dim_z > 0),
  bits          INTEGER NOT NULL CHECK (bits IN (8, 16, 32)),
  value_type    TEXT NOT NULL CHECK (value_type IN ('uint8', 'uint16', 'float')),
  file_bytes    INTEGER NOT NULL CHECK (file_bytes > 0),
  spacing_x REAL NOT NULL DEFAULT 1 CHECK (spacing_x > 0),
  spacing_y REAL NOT NULL DEFAULT 1 CHECK (spacing_y > 0),
  spacing_z REAL NOT NULL DEFAULT 1 CHECK (spacing_z > 0),
  value_min     REAL,                   -- of the source data (float data is mapped from this range)
  value_max     REAL,
  noise_threshold REAL,                 -- normalised 0..1
  fill_fraction REAL CHECK (fill_fraction BETWEEN 0 AND 1),
  brick_size    INTEGER CHECK (brick_size > 0),
  brick_occupancy REAL CHECK (brick_occupancy BETWEEN 0 AND 1),
  histogram     TEXT CHECK (histogram IS NULL OR json_valid(histogram)),
  generator     TEXT CHECK (generator IS NULL OR json_valid(generator)),  -- kind, seed for generated ones
  added_at      TEXT NOT NULL
) STRICT;

-- A render configuration (camera, transfer function, mode, acceleration) as canonical JSON.
CREATE TABLE configuration (
  configuration_id INTEGER PRIMARY KEY,
  config_hash TEXT NOT NULL UNIQUE,
  params      TEXT NOT NULL CHECK (json_valid(params))
) STRICT;

-- One finished configuration of a run: written in its own transaction, with its samples.
CREATE TABLE config_result (
  result_id        INTEGER PRIMARY KEY,
  run_id           INTEGER NOT NULL REFERENCES run (run_id) ON DELETE CASCADE,
  volume_id        INTEGER NOT NULL REFERENCES volume (volume_id),
  configuration_id INTEGER NOT NULL REFERENCES configuration (configuration_id),
  seq              INTEGER NOT NULL CHECK (seq >= 0),   -- position in the run's deterministic sequence
  status           TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
  reason           TEXT,
  n                INTEGER NOT NULL DEFAULT 0 CHECK (n >= 0),
  median_ms        REAL CHECK (median_ms > 0),
  min_ms           REAL,
  mad_ms           REAL,
  mean_ms          REAL,
  outliers         INTEGER NOT NULL DEFAULT 0,
  samples_taken    INTEGER,
  rays_terminated  INTEGER,
  bricks_skipped   INTEGER,
  finished_at      TEXT NOT NULL,
  CHECK (status <> 'ok' OR (median_ms IS NOT NULL AND n > 0)),
  UNIQUE (run_id, volume_id, seq)
) STRICT;
CREATE INDEX config_result_volume ON config_result (volume_id);

CREATE TABLE sample (
  result_id INTEGER NOT NULL REFERENCES config_result (result_id) ON DELETE CASCADE,
  idx       INTEGER NOT NULL CHECK (idx >= 0),
  ms        REAL NOT NULL CHECK (ms >= 0),
  outlier   INTEGER NOT NULL DEFAULT 0 CHECK (outlier IN (0, 1)),
  PRIMARY KEY (result_id, idx)
) STRICT, WITHOUT ROWID;

-- The collector's answer per (run, volume): mean of the per-configuration medians.
CREATE VIEW volume_average AS
  SELECT r.run_id, r.uuid AS run_uuid, r.device_id, cr.volume_id,
         avg(cr.median_ms) AS mean_ms, count(*) AS configs,
         sum(cr.status = 'failed') AS failed_configs
  FROM config_result cr JOIN run r USING (run_id)
  WHERE cr.status = 'ok'
  GROUP BY cr.run_id, cr.volume_id;

-- Measurements from elsewhere (published cross-GPU timings, other tools), kept apart from our own.
CREATE TABLE external_source (
  source_id   INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,
  description TEXT,
  files       TEXT CHECK (files IS NULL OR json_valid(files)),   -- paths and content hashes imported
  imported_at TEXT NOT NULL
) STRICT;

CREATE TABLE external_timing (
  timing_id      INTEGER PRIMARY KEY,
  source_id      INTEGER NOT NULL REFERENCES external_source (source_id) ON DELETE CASCADE,
  device_id      INTEGER NOT NULL REFERENCES device (device_id),
  workload       TEXT NOT NULL,
  workload_bytes INTEGER CHECK (workload_bytes > 0),
  time_ms        REAL NOT NULL CHECK (time_ms > 0),
  UNIQUE (source_id, device_id, workload)
) STRICT;
CREATE INDEX external_timing_device ON external_timing (device_id);
