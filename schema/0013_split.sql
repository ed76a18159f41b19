-- volperf schema 13: sort-last split frames (`collect --split N`, issue 19). A collected configuration may
-- also have been rendered kd-split into `parts` parts (src/scene/split.hpp), each part on its own in the
-- whole camera, then composited on the host: one split_result row per (configuration result, parts) with
-- the frame's summary, one split_part row per part with its voxels, device bytes, median kernel time and
-- counted work. Times are medians over the split's timed frames; work is the mean over its counting frames.
CREATE TABLE split_result (
  split_id     INTEGER PRIMARY KEY,
  result_id    INTEGER NOT NULL REFERENCES config_result (result_id) ON DELETE CASCADE,
  parts        INTEGER NOT NULL CHECK (parts >= 1),
  ghost_margin INTEGER NOT NULL CHECK (ghost_margin >= 0),  -- voxels held beyond a part's region per side
  n            INTEGER NOT NULL CHECK (n > 0),              -- timed split frames
  composite_ms REAL NOT NULL CHECK (composite_ms >= 0),     -- host compositing, median
  slowest_part INTEGER NOT NULL CHECK (slowest_part >= 0 AND slowest_part < parts),
  slowest_ms   REAL NOT NULL CHECK (slowest_ms >= 0),
  mean_part_ms REAL NOT NULL CHECK (mean_part_ms >= 0),
  frame_ms     REAL NOT NULL CHECK (frame_ms >= 0),         -- slowest_ms + composite_ms
  image_rmse   REAL CHECK (image_rmse IS NULL OR image_rmse >= 0),  -- composite against the unsplit frame
  UNIQUE (result_id, parts)
) STRICT;

CREATE TABLE split_part (
  split_id          INTEGER NOT NULL REFERENCES split_result (split_id) ON DELETE CASCADE,
  part              INTEGER NOT NULL CHECK (part >= 0),
  lo_x INTEGER NOT NULL, lo_y INTEGER NOT NULL, lo_z INTEGER NOT NULL,  -- voxels lo..hi, inclusive
  hi_x INTEGER NOT NULL, hi_y INTEGER NOT NULL, hi_z INTEGER NOT NULL,
  voxels            INTEGER NOT NULL CHECK (voxels > 0),
  bytes             INTEGER NOT NULL CHECK (bytes >= 0),    -- device bytes of the part's volume layout
  kernel_ms         REAL NOT NULL CHECK (kernel_ms >= 0),
  rays              REAL CHECK (rays IS NULL OR rays >= 0),
  samples           REAL CHECK (samples IS NULL OR samples >= 0),
  bricks_visited    REAL CHECK (bricks_visited IS NULL OR bricks_visited >= 0),
  working_set_bytes REAL CHECK (working_set_bytes IS NULL OR working_set_bytes >= 0),
  PRIMARY KEY (split_id, part)
) STRICT, WITHOUT ROWID;
