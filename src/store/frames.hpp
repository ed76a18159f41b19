#pragma once
// The rows of `volperf frame` (schema/0008_frames.sql): frames with their features, and the fitted models,
// so models can be refitted later from the database alone. frame/frame_store.hpp makes them.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

using NamedValues = std::vector<std::pair<std::string, double>>;

struct FrameRow {
  std::int64_t configuration_id = 0;  // store::configuration_id
  std::string role, sequence;         // train/test; the sequence kind
  std::int64_t seed = 0, seq = 0, n = 0;
  double median_ms = 0, mad_ms = 0, min_ms = 0;
  std::string samples_json;  // the kernel time of every repetition
  double feature_us = 0, tf_us = 0;
  std::int64_t probe_rays = 0, probe_brick_steps = 0;
  std::optional<double> model_ms, predicted_ms;  // none where the frame was not predicted
  std::optional<std::int64_t> corrected;
  std::optional<double> predict_us;
  NamedValues features;
};
// Inserts the frames of one run and volume; the caller holds the transaction.
void insert_frames(const Database& db, std::int64_t run_id, std::int64_t volume_id, const std::vector<FrameRow>& frames);

struct FrameModelRow {
  std::string name, form;
  double intercept = 0;
  std::string terms_json;
  std::optional<double> floor_ms, train_r2, test_r2, test_median_rel_error;
};
void insert_frame_model(const Database& db, std::int64_t run_id, const FrameModelRow& model);

struct StoredFrame {
  std::int64_t seq = 0;
  double median_ms = 0, mad_ms = 0, min_ms = 0;
  std::string samples_json, params_json;  // kernel times; the configuration's canonical JSON
  double feature_us = 0, tf_us = 0;
  std::int64_t probe_rays = 0, probe_brick_steps = 0;
  NamedValues features;
};
// The frames of a run (by UUID) and role, in sequence order.
std::vector<StoredFrame> load_frames(const Database& db, const std::string& run_uuid, const std::string& role);

}  // namespace volperf::store
