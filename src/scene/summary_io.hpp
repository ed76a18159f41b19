#pragma once
// A brick summary and a work estimate as the pass cache stores them (store/volume_pass.hpp): the summary
// as zlib-compressed bytes (its histograms are mostly zero), the estimate as JSON. Both read back exactly.
#include <string>

#include <nlohmann/json.hpp>

#include "scene/brick_summary.hpp"
#include "scene/work.hpp"

namespace volperf::scene {

// Bump when the bytes' layout, or what a summary holds, changes: older entries are then not read.
// 2: bricks of more than 40 voxels a side no longer wrap their 16-bit histogram bins (1 did).
inline constexpr int brick_summary_format = 2;

std::string pack(const BrickSummary& summary);
// Throws std::invalid_argument for bytes that are not a packed summary of this format (a damaged entry).
BrickSummary unpack_brick_summary(const std::string& bytes);

nlohmann::json to_json(const WorkEstimate& estimate);
// Throws nlohmann::json::exception for JSON that is not an estimate.
WorkEstimate work_estimate_from_json(const nlohmann::json& j);

}  // namespace volperf::scene
