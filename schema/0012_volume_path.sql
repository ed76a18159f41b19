-- Which kernel variant and volume layout timed a configuration (src/render/layout.hpp): the collector
-- picks them per device and volume with a measured probe, and the layouts trade device memory against
-- work per sample, so timings of different layouts must be told apart. NULL for rows collected before.
ALTER TABLE config_result ADD COLUMN kernel_variant TEXT CHECK (kernel_variant IS NULL OR kernel_variant IN ('scalar', 'packet'));
ALTER TABLE config_result ADD COLUMN volume_path TEXT CHECK (volume_path IS NULL OR volume_path IN ('plain', 'pairs', 'image'));
