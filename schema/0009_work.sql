-- volperf schema 9: the measured work of every collected configuration, from the kernel's counters in the
-- collector's untimed counting frame: rays cast (pixels whose ray met the volume), bricks visited (brick-DDA
-- steps summed over rays) and the working set (bytes, at the stored voxel size, of the bricks any ray took
-- samples in). samples_taken and bricks_skipped are schema 1's. Rows collected before this version keep
-- NULL here, which the models read as missing.
ALTER TABLE config_result ADD COLUMN rays INTEGER CHECK (rays IS NULL OR rays >= 0);
ALTER TABLE config_result ADD COLUMN bricks_visited INTEGER CHECK (bricks_visited IS NULL OR bricks_visited >= 0);
ALTER TABLE config_result ADD COLUMN working_set_bytes INTEGER CHECK (working_set_bytes IS NULL OR working_set_bytes >= 0);

-- Per run and volume: the mean work over the collection sequence (the configurations that have it), beside
-- volume_average's mean time over the same sequence.
CREATE VIEW volume_work AS
  SELECT cr.run_id, cr.volume_id,
         avg(cr.rays) AS rays, avg(cr.samples_taken) AS samples, avg(cr.bricks_visited) AS bricks_visited,
         avg(cr.bricks_skipped) AS bricks_skipped, avg(cr.working_set_bytes) AS working_set_bytes,
         count(cr.rays) AS counted_configs
  FROM config_result cr
  WHERE cr.status = 'ok'
  GROUP BY cr.run_id, cr.volume_id;
