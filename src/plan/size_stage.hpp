#pragma once
// Step 1 of a plan, the volume step: the requested volume's time on each measured device, at the reference
// image size, from its measurement or a fit over the other collected volumes (by size here, by work in
// plan/work_stage.hpp).
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "plan/cv_cache.hpp"
#include "plan/error_band.hpp"
#include "plan/planner.hpp"

namespace volperf::plan {

inline constexpr const char* size_model = "latency-throughput";

// The volume step answers at most this far beyond the collected sizes (either way, as a ratio of file
// sizes); a request further out is refused, since no measured trend reaches it (docs/procurement.md,
// "How plan decides").
inline constexpr double max_size_extrapolation = 1000;

// How far `bytes` lies outside [min_bytes, max_bytes] as a ratio to the nearer end; 1 inside (or when
// nothing was collected).
double size_extrapolation(double bytes, double min_bytes, double max_bytes);

// Beyond the collected sizes the way time grows with size is not measured: between flat (latency-bound)
// and linear in the voxels per ray plane, the exponent is uncertain by about 1/3 either side of the
// cube-root trend the prediction follows there. The interval is widened by factor^(1/3) on each side.
model::Interval widen_for_size_extrapolation(model::Interval interval, double factor);

// "31.64", "9.143", "1000", "6.1e+07": a ratio as the plan prints it (no integer overflow for any size).
std::string format_factor(double factor);

struct DeviceTime {
  double ms = model::missing;  // at reference_pixels; NaN when the device has no collected volume
  bool measured = false;       // the requested volume itself was collected on this device
  bool fitted = false;         // from the size fit (or rule) over other volumes
  std::string how;
  double min_bytes = model::missing, max_bytes = model::missing;  // the sizes it rests on
};

struct VolumeStep {
  std::string model = size_model;        // what fitted the times (volume_step_by_work: the work model)
  std::string interval_kind = "size-fit-cv";
  bool from_work = false;                // times from the scene's estimated work (at the collected image)
  std::vector<DeviceTime> times;  // by data.devices index
  ErrorBand band;                 // the size fit's leave-one-volume-out errors (empty when unvalidated)
  ErrorSource source;
  bool used_fit = false;
  std::string summary;            // how step 1 answered, in words
  std::vector<std::string> warnings;
};

// Every device's time is non-decreasing in the requested size: a fit is raised to the largest time
// (fitted or measured) at any collected size not above the request, and beyond the collected sizes it
// follows at least the cube-root rule from the nearer end (smaller volumes: the rule from the smallest).
// `known`: the requested volume's index in data.workloads, or -1 when it was never collected.
// A device with two or more distinct collected sizes gets the registry's latency-throughput model (its
// form chosen by nested cross-validation); with one size, the cube-root rule: the samples along a ray
// grow with the volume's edge, t = t0 x (voxels / voxels0)^(1/3) (file bytes where voxels are unknown).
VolumeStep volume_step_by_size(CvCache& cache, const model::Dataset& data, const model::Workload& request, int known);

// The volume step's error source and band from its leave-one-volume-out cross-validation `cv` (the size or
// the work fit): `fit` names it in the description and warnings ("size fit", "work fit"), `form` its terms.
void set_volume_error(VolumeStep& out, const CrossValidated& cv, const std::string& model_name, const std::string& fit,
                      const std::string& form, const std::string& data, std::size_t devices);

}  // namespace volperf::plan
