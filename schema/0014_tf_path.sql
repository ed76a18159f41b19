-- volperf schema 14: how the packet kernel read the transfer function for a configuration (issue 18,
-- src/render/layout.hpp TfPath): 'table' (a gather from the 4096-entry table) or 'segments' (the
-- piecewise-linear function evaluated per sample, no gather). The two cost differently per sample, so a
-- timing says which it had. The renderer decides it from the configuration (mode, step, the function's
-- shape) and the kernel variant; NULL for rows collected before.
ALTER TABLE config_result ADD COLUMN tf_path TEXT CHECK (tf_path IS NULL OR tf_path IN ('table', 'segments'));
