#pragma once
// The study as JSON (volperf frame --json) and as per-frame CSV (--csv).
#include <string>

#include <nlohmann/json.hpp>

#include "frame/study.hpp"

namespace volperf::frame {

nlohmann::json model_json(const FramePredictor& model);
// train_r2, test_r2, test_median_rel_error, predict_us, median_frame_ms, frames[] (measured_ms,
// predicted_ms, features) and the rest: costs, model, thesis baseline, selection, ablation.
nlohmann::json study_json(const StudyResult& result);
// One row per frame: role, seq, measured, predictions, correction, camera, transfer function, features, costs.
// Throws Error(Runtime) naming the file when it cannot be written.
void write_csv(const StudyResult& result, const std::string& path);

}  // namespace volperf::frame
