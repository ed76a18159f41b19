#pragma once
// The error of the rule a CPU-only plan applies, measured where both sides are known: every imported
// CPU's time on a kernel scaled by bandwidth (CPU / GPU) to every imported GPU that ran the kernel,
// against that GPU's time. Its coverage is the honest one for an unseen CPU: each CPU's pairs checked
// against the 80 % interval of the other CPUs' errors.
#include <vector>

#include "model/dataset.hpp"

namespace volperf::plan {

struct TransferErrors {
  std::vector<double> log_errors;  // log(measured / predicted) of every (CPU, GPU, kernel) pair
  std::size_t cpus = 0, gpus = 0;
  double coverage_80 = model::missing;  // pairs of each CPU inside the interval of the others' errors
};

TransferErrors cpu_to_gpu_errors(const model::Dataset& imported);

}  // namespace volperf::plan
