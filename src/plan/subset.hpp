#pragma once
// Part of a dataset as a dataset of its own (devices and workloads without rows are dropped).
#include <functional>

#include "model/dataset.hpp"
#include "store/database.hpp"

namespace volperf::plan {

model::Dataset subset(const model::Dataset& data,
                      const std::function<bool(const model::Device&, const model::Workload&)>& keep);

// How many of the dataset's devices are of this type ("cpu", "gpu").
std::size_t count_device_type(const model::Dataset& data, const std::string& type);

// Imported timings (every external source) of GPUs, and of CPUs when `with_cpus`.
model::Dataset imported_timings(const store::Database& db, bool with_cpus);

}  // namespace volperf::plan
