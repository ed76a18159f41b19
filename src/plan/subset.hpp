#pragma once
// Part of a dataset as a dataset of its own (devices and workloads without rows are dropped).
#include <functional>

#include "model/dataset.hpp"

namespace volperf::plan {

model::Dataset subset(const model::Dataset& data,
                      const std::function<bool(const model::Device&, const model::Workload&)>& keep);

}  // namespace volperf::plan
