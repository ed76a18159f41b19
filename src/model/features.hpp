#pragma once
// Model features of a (device, workload) pair, by name, and the design matrices built from them.
//
// Device:   bw (vendor bandwidth, GB/s), mbw (measured bandwidth where the device was measured, else
//           vendor), cores (stream processors), clock (MHz), flops (vendor FP32 GFLOPS),
//           cores_clock (cores x clock), gpu (1 for a GPU, 0 otherwise: what a CPU-to-GPU transfer
//           must learn), and log_ / sqrt_ of each.
// Workload: size (bytes), res (voxels), fill (fraction), log_size, log_res; the work per frame: samples,
//           rays, working_set (bytes) and log_ of each (missing for workloads without counted or
//           estimated work, e.g. imported kernels and databases collected before schema 9).
// Products are written "a*b" (e.g. "log_size*log_bw"). vendor and architecture are categorical: one
// indicator column per level seen in training except the most common one (the baseline); a level
// never seen in training gets the baseline.
#include <Eigen/Core>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "model/dataset.hpp"

namespace volperf::model {

bool is_categorical(std::string_view name);
bool is_feature(std::string_view name);
// NaN when the device or workload lacks what the feature needs.
double numeric_feature(std::string_view name, const Device& device, const Workload& workload);

// Numeric feature values of every row of a dataset, each column computed on first use and then shared
// by all folds of a cross-validation (thread-safe): the inner designs are gathered, not re-derived.
class FeatureColumns {
 public:
  explicit FeatureColumns(const Dataset& data) : data_(data) {}
  const std::vector<double>& column(const std::string& feature) const;

 private:
  const Dataset& data_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::vector<double>> columns_;
};

class Design {
 public:
  Design() = default;
  Design(std::vector<std::string> features, const Dataset& data, const std::vector<std::size_t>& rows);

  const std::vector<std::string>& features() const { return features_; }
  const std::vector<std::string>& columns() const { return columns_; }
  Eigen::Index width() const { return Eigen::Index(columns_.size()); }
  // Fills one design row; false when a feature is missing for this pair.
  bool row(const Device& device, const Workload& workload, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const;
  // The same for dataset row r, numeric values from precomputed columns (one per feature, in order).
  bool row(const Dataset& data, std::size_t r, const std::vector<const std::vector<double>*>& columns,
           Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const;

 private:
  struct Term {
    std::string feature;              // numeric (maybe a product) or categorical
    std::vector<std::string> levels;  // categorical levels with a column
  };
  std::vector<std::string> features_, columns_;
  std::vector<Term> terms_;
};

// Rows of `rows` whose features are all present, their design matrix and target (time_ms or its log).
struct DesignData {
  std::vector<std::size_t> rows;
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
};
DesignData build(const Design& design, const Dataset& data, const std::vector<std::size_t>& rows, bool log_time);
// The same from shared columns (identical values).
DesignData build(const Design& design, const Dataset& data, const std::vector<std::size_t>& rows, bool log_time,
                 const FeatureColumns& columns);

}  // namespace volperf::model
