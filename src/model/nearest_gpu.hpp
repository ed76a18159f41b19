#pragma once
// Internals of nearest-gpu (nearest_gpu.cpp) shared with its fast inner cross-validation
// (nearest_gpu_folds.cpp).
#include <Eigen/Core>
#include <cmath>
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

struct Pair {
  int b, a, w;  // device, its anchor, table workload column
};

// The correction's pairs of a table: a training device b and its anchor a (the nearest other training
// device) on each workload both ran.
struct Pairs {
  const Table& t;
  const Shared& s;
  const std::vector<int>& corr;  // pool indices

  bool present(int d, int w) const { return std::isfinite(t.log_ms(d, w)); }
  double feature(std::size_t j, int d, int w) const { return s.feature[std::size_t(corr[j])](d, t.workloads[std::size_t(w)]); }
  // The first training device in b's order other than `skip`, or -1.
  int anchor(int b, int skip) const;
  // b's pairs with anchor a over their shared workloads, where every correction difference is finite.
  void add(int b, int a, std::vector<Pair>& out) const;
  void row(const Pair& p, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> x, double& y) const;
  // fit_ols on exactly these pairs, zero with fewer pairs than terms (what nearest-gpu always did).
  Eigen::VectorXd refit(const std::vector<const Pair*>& pairs) const;
  // log-time prediction of training device e on workload w from its nearest other training device
  // (not `skip`) that ran w; NaN when none did.
  double predict(int e, int w, const Eigen::VectorXd& theta, int skip = -1) const;
};

// Leave-one-GPU-out inside the training rows of a correction (pool indices): each training device
// predicted from its nearest other training device, the correction refitted without it by a rank
// update of one fit. Also the in-sample R^2 of the full correction when `r2` is given.
Held fast_score(const Table& t, const Shared& s, const std::vector<int>& correction, Eigen::VectorXd* theta = nullptr,
                double* r2 = nullptr);

// Every outer fold's inner leave-one-GPU-out from one pair table of all GPUs of the cross-validation
// (nearest_gpu_pairs.cpp). Leaving out the outer GPU d and the inner GPU e drops the pairs of d and e
// and re-anchors the GPUs one of them anchored on their second or third nearest: with each GPU's
// pairs with its first, second and third nearest summed once into r x r blocks of one fit, the
// correction without d and e is a few block sums and an r x r solve, O(1) in the number of GPUs.
class TwoOut {
 public:
  // all: the table of every row of the cross-validation.
  TwoOut(std::shared_ptr<const Table> all, std::shared_ptr<const Shared> shared, std::vector<int> correction);
  ~TwoOut();
  // fast_score(make_table(data, rows without device `outer`), ...)'s held-out predictions.
  Held held(int outer) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace volperf::model::nearest
