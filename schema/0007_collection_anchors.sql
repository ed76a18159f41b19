-- Drift probes of a collection: the first configuration of each volume timed again at intervals during the
-- run. The spread of these medians measures how much the machine's speed wandered while the sequence was
-- measured, which the per-configuration MADs cannot see; the reported spread of a volume's mean uses both.
CREATE TABLE anchor_result (
  run_id      INTEGER NOT NULL REFERENCES run (run_id) ON DELETE CASCADE,
  volume_id   INTEGER NOT NULL REFERENCES volume (volume_id),
  after_seq   INTEGER NOT NULL CHECK (after_seq >= 0),  -- measured right after this sequence position
  n           INTEGER NOT NULL CHECK (n > 0),
  median_ms   REAL NOT NULL CHECK (median_ms > 0),
  mad_ms      REAL NOT NULL CHECK (mad_ms >= 0),
  finished_at TEXT NOT NULL,
  PRIMARY KEY (run_id, volume_id, after_seq)
) STRICT, WITHOUT ROWID;
