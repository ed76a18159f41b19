#pragma once
// The plan's table: one row per catalog GPU and per measured device, then filters, ranking and the
// one-line answer.
#include <map>
#include <vector>

#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"
#include "plan/planner.hpp"
#include "plan/size_stage.hpp"

namespace volperf::plan {

struct RowContext {
  const PlanRequest& request;
  const MemoryNeed& need;
  double pixel_scale;  // requested pixels / reference_pixels
  const model::Dataset& collected;
  const VolumeStep& volume;
  const GpuStage& stage;
  std::map<std::string, DeviceLimits> limits;
  double collected_pixels;  // image size of the collected runs: a measured row is "measured" only there
  // The volume step's band is the measured error of predicting larger volumes from smaller ones at this
  // size ratio (plan/planner.cpp): no rule widens the intervals for the size then.
  bool extrapolation_measured = false;
};

// "256x256" for a square image's pixel count, else "N pixels".
std::string image_text(double pixels);
// "53 %" (rounded half away from zero), "unknown" for NaN: a share in the one-line answers.
std::string percent_text(double share);
// "12.3 ms", "150 ms", "0.250 ms": a frame time in the one-line answer.
std::string ms_text(double ms);

std::vector<PlanRow> catalog_rows(const RowContext& context, const std::vector<CatalogGpu>& catalog);
std::vector<PlanRow> measured_rows(const RowContext& context);

// A row likely meets the request's target when its confidence is at least 50 % (its predicted time within the
// budget where it has no error distribution), surely when its whole interval is within it (a measured time:
// the time itself); both only where the volume fits one device.
bool likely_meets(const PlanRow& row, const PlanRequest& request);
bool surely_meets(const PlanRow& row, const PlanRequest& request);

// Filters (--vendor, --max-price), ranks by predicted time, applies --top, and writes the answer.
void finish(PlanResult& result, std::vector<PlanRow> rows);

// Where no time model reaches the request: one row per catalog GPU and measured device saying only whether
// the volume fits, without a time.
std::vector<PlanRow> memory_rows(const MemoryNeed& need, const std::vector<CatalogGpu>& catalog,
                                 const model::Dataset& collected, const std::map<std::string, DeviceLimits>& limits);
// Filters, ranks those rows (the devices that hold the volume first, the smallest of them first), applies
// --top and writes the answer, which says why there is no time (`why`) and what holds the volume.
void finish_memory_only(PlanResult& result, std::vector<PlanRow> rows, const std::string& why);

}  // namespace volperf::plan
