#pragma once
// Step 1 of a plan: the requested volume's time on each measured device, at the reference image size.
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "plan/cv_cache.hpp"
#include "plan/error_band.hpp"
#include "plan/planner.hpp"

namespace volperf::plan {

inline constexpr const char* size_model = "latency-throughput";

struct DeviceTime {
  double ms = model::missing;  // at reference_pixels; NaN when the device has no collected volume
  bool measured = false;       // the requested volume itself was collected on this device
  bool fitted = false;         // from the size fit (or rule) over other volumes
  std::string how;
  double min_bytes = model::missing, max_bytes = model::missing;  // the sizes it rests on
};

struct SizeStage {
  std::string model = size_model;        // what fitted the times (work_stage: the work model)
  std::string interval_kind = "size-fit-cv";
  bool from_work = false;                // times from the scene's estimated work at the requested image
  std::vector<DeviceTime> times;  // by data.devices index
  ErrorBand band;                 // the size fit's leave-one-volume-out errors (empty when unvalidated)
  ErrorSource source;
  bool used_fit = false;
  std::string summary;            // how step 1 answered, in words
  std::vector<std::string> warnings;
};

// `known`: the requested volume's index in data.workloads, or -1 when it was never collected.
// A device with two or more distinct collected sizes gets the registry's latency-throughput model (its
// form chosen by nested cross-validation); with one size, the cube-root rule: the samples along a ray
// grow with the volume's edge, t = t0 x (voxels / voxels0)^(1/3) (file bytes where voxels are unknown).
SizeStage size_stage(CvCache& cache, const model::Dataset& data, const model::Workload& request, int known);

}  // namespace volperf::plan
