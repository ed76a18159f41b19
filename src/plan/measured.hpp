#pragma once
// The measured devices as the planner sees them: memory limits and price from the device table, vendor
// figures from the catalog where OpenCL does not report them, and catalog GPUs as model devices.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "plan/catalog.hpp"
#include "store/database.hpp"

namespace volperf::plan {

struct DeviceLimits {
  double global_mem_bytes = model::missing;
  std::optional<double> max_alloc_bytes, price_usd;
};

// By device fingerprint (model::Device::key).
std::map<std::string, DeviceLimits> device_limits(const store::Database& db);

// The catalog GPU whose name the device's name contains (longest such name, same vendor), or nullptr:
// OpenCL reports "NVIDIA GeForce RTX 4090" for the catalog's "GeForce RTX 4090".
const CatalogGpu* match_catalog(const model::Device& device, const std::vector<CatalogGpu>& catalog);

// Fills vendor bandwidth, FP32, cores and architecture of measured GPUs that lack them from their
// catalog match; returns the names of GPUs left without vendor bandwidth.
std::vector<std::string> enrich_from_catalog(model::Dataset& data, const std::vector<CatalogGpu>& catalog);

// A catalog GPU as a model device (no measured bandwidth unless `bandwidth_efficiency` is given, the
// measured / vendor bandwidth ratio typical of measured GPUs).
model::Device as_device(const CatalogGpu& gpu, double bandwidth_efficiency = model::missing);

// The bandwidth that scales a device: measured where measured, else vendor; NaN when neither.
double scaling_bandwidth(const model::Device& device);

}  // namespace volperf::plan
