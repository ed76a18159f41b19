#pragma once
// Internals of nearest-gpu (nearest_gpu.cpp) shared with its fast inner cross-validation
// (nearest_gpu_folds.cpp).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "model/dataset.hpp"

namespace volperf::model::nearest {

extern const std::vector<std::string> similarity, correction_pool;

// Similarity score of `b` as a neighbour of `a`: squared distance in the similarity features plus a
// penalty that puts every other vendor behind every device of a's vendor.
double neighbour_score(const Device& a, const Device& b);

// What depends on the whole dataset only, computed once per cross-validation: every device's other
// devices nearest first (ties by key, as a scan in key order finds them) and the correction features
// of every (device, workload) pair.
struct Shared {
  std::vector<std::vector<int>> order;       // by data device index
  std::vector<Eigen::MatrixXd> feature;      // per correction_pool entry: devices x workloads
};
std::shared_ptr<const Shared> make_shared_part(const Dataset& data);

// The training rows as arrays.
struct Table {
  std::vector<int> devices;        // data device indices of the training devices, in key order
  std::vector<char> in_train;      // by data device index
  std::vector<int> workloads;      // data workload indices of the training workloads, in workload-key order
  Eigen::MatrixXd log_ms;          // data devices x training workloads; NaN where no training row
};
Table make_table(const Dataset& data, const std::vector<std::size_t>& rows);

struct Held {
  std::vector<double> predicted, measured;
};

// Leave-one-GPU-out inside the training rows of a correction (pool indices): each training device
// predicted from its nearest other training device, the correction refitted without it by a rank
// update of one fit. Also the in-sample R^2 of the full correction when `r2` is given.
Held fast_score(const Table& t, const Shared& s, const std::vector<int>& correction, Eigen::VectorXd* theta = nullptr,
                double* r2 = nullptr);

}  // namespace volperf::model::nearest
