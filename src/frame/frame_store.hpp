#pragma once
// Frames, their features and the fitted models in the database (schema/0008_frames.sql), so models can be
// refitted later from the database alone.
#include <cstdint>
#include <string>
#include <vector>

#include "frame/evaluate.hpp"
#include "frame/sequence.hpp"
#include "store/database.hpp"

namespace volperf::frame {

struct StoredSequence {
  std::string role;  // train, test
  SequenceKind kind = SequenceKind::Random;
  std::uint64_t seed = 0;
};

// Writes the frames of one sequence in one transaction; predictions may be empty (or one per frame).
void store_frames(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, const StoredSequence& sequence,
                  const std::vector<FrameRecord>& frames, const std::vector<FramePrediction>& predictions);

void store_model(const store::Database& db, std::int64_t run_id, const FramePredictor& model, double test_r2,
                 double test_median_rel_error);

// The frames of a run and role, in sequence order, with features and configuration as stored.
std::vector<FrameRecord> load_frames(const store::Database& db, const std::string& run_uuid, const std::string& role,
                                     MeasureOptions::Statistic statistic = MeasureOptions::Statistic::Median);

}  // namespace volperf::frame
