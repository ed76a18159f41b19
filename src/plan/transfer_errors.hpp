#pragma once
// The error of the rule a CPU-only plan applies, measured where both sides are known: every imported
// CPU's time on a kernel scaled by bandwidth (CPU / GPU) to every imported GPU that ran the kernel,
// against that GPU's time. Its coverage is the honest one for an unseen CPU: each CPU's pairs checked
// against the 80 % interval of the other CPUs' errors.
#include <vector>

#include "model/dataset.hpp"

namespace volperf::plan {

//
// The pooled errors are widened about their median by the smallest factor that makes that leave-one-CPU-out
// check cover 80 % (an unseen CPU is unlike the imported ones: on AIWC the Xeon Phi is), so the plan's
// interval and confidence are calibrated for the CPU it was actually measured on. The coverage reported is
// nested: each CPU is checked with a factor chosen on the other CPUs alone, never on itself.
struct TransferErrors {
  std::vector<double> log_errors;  // log(measured / predicted) of every (CPU, GPU, kernel) pair, widened
  std::size_t cpus = 0, gpus = 0;
  double widening = 1;                      // the factor applied to the pooled errors about their median
  double coverage_80_unwidened = model::missing;  // leave-one-CPU-out coverage of the raw errors
  double coverage_80 = model::missing;      // the same check with the widening chosen without the checked CPU
};

inline constexpr double max_transfer_widening = 20;

TransferErrors cpu_to_gpu_errors(const model::Dataset& imported);

}  // namespace volperf::plan
