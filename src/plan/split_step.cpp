#include "plan/split_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/stats.hpp"
#include "plan/work_stage.hpp"

namespace volperf::plan {

double part_time_ms(std::size_t parts, double work_ms, double no_work_ms, double empty_frame_ms) {
  if (parts <= 1 || !std::isfinite(work_ms) || !std::isfinite(empty_frame_ms)) return work_ms;
  // No time for no work is a launch term of 0 (rates are >= 0, so the model is never below it).
  const double launch = std::isfinite(no_work_ms) ? no_work_ms : 0.0;
  return std::max(0.0, work_ms - launch) + empty_frame_ms;
}

namespace {
std::string ms3(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", ms);
  return buf;
}
}  // namespace

model::Workload without_work(model::Workload w) {
  w.rays = w.samples = 0;
  for (auto& f : w.frames) f.rays = f.samples = f.bricks_visited = 0;
  return w;
}

VolumeStep split_volume_step(CvCache& cache, const model::Dataset& data, const std::vector<PlanRequest::PartWork>& parts,
                             double work_ratio, double pixel_scale, const std::map<std::string, double>& split_factor,
                             model::Workload& request, PartTimes& out) {
  std::vector<model::Workload> requests;
  for (const auto& p : parts) {
    model::Workload w = request;
    w.bytes = p.file_bytes;
    w.voxels = p.voxels;
    set_estimated_work(w, p.work);
    requests.push_back(std::move(w));
  }
  if (requests.empty()) throw std::invalid_argument("a split plan needs at least one part");
  requests.push_back(without_work(requests.front()));  // the model's time for no work, last
  std::vector<VolumeStep> steps = volume_steps_by_work(cache, data, requests, work_ratio);
  const std::vector<DeviceTime> no_work = steps.back().times;
  steps.pop_back();
  requests.pop_back();
  const std::size_t devices = data.devices.size();
  out = PartTimes{};
  for (const auto& d : data.devices) out.devices.push_back(d.name);
  out.ms.assign(parts.size(), std::vector<double>(devices, model::missing));
  std::vector<int> slowest_votes(parts.size(), 0);
  VolumeStep step = steps.front();
  std::size_t with_empty = 0, predicted = 0;
  for (std::size_t d = 0; d < devices; ++d) {
    int slowest = -1;
    double sum = 0;
    std::size_t n = 0;
    const double empty = data.devices[d].empty_frame_ms;
    const auto factor = parts.size() > 1 ? split_factor.find(data.devices[d].name) : split_factor.end();
    for (std::size_t p = 0; p < parts.size(); ++p) {
      DeviceTime& t = steps[p].times[d];
      if (!(t.ms > 0)) continue;
      if (parts.size() > 1 && std::isfinite(empty)) {
        t.ms = part_time_ms(parts.size(), t.ms, no_work[d].ms, empty);
        // Both at the requested image, as the part's time is reported (the dataset holds reference pixels).
        t.how += "; the measured empty frame (" + ms3(empty * pixel_scale) + " ms) in place of the fitted launch (" +
                 ms3((std::isfinite(no_work[d].ms) ? no_work[d].ms : 0.0) * pixel_scale) + " ms)";
      }
      if (factor != split_factor.end()) {
        t.ms *= factor->second;
        t.how += "; x " + ms3(factor->second) + ", the split calibration of this device";
      }
      const double ms = t.ms;
      out.ms[p][d] = ms * pixel_scale;
      sum += ms, ++n;
      if (slowest < 0 || ms > steps[std::size_t(slowest)].times[d].ms) slowest = int(p);
    }
    if (slowest < 0) {
      step.times[d] = DeviceTime{};
      continue;
    }
    ++predicted;
    with_empty += std::isfinite(empty);
    ++slowest_votes[std::size_t(slowest)];
    step.times[d] = steps[std::size_t(slowest)].times[d];
    step.times[d].how = "slowest of " + std::to_string(parts.size()) + " parts (part " + std::to_string(slowest) +
                        "): " + step.times[d].how;
    out.imbalance.push_back(step.times[d].ms / (sum / double(n)));
  }
  if (!out.imbalance.empty()) out.imbalance_median = stats::median(out.imbalance);
  out.slowest = int(std::max_element(slowest_votes.begin(), slowest_votes.end()) - slowest_votes.begin());
  request = requests[std::size_t(out.slowest)];
  step.summary += " (the slowest of " + std::to_string(parts.size()) + " split parts per device)";
  if (parts.size() > 1 && with_empty > 0) step.summary += ", each part's fixed cost the device's measured empty frame";
  if (parts.size() > 1 && with_empty < predicted)
    step.warnings.push_back(std::to_string(predicted - with_empty) + " of " + std::to_string(predicted) +
                            " measured devices have no empty-frame measurement (collected before it existed): their "
                            "parts' fixed cost is the work model's launch term, which under-predicts small parts "
                            "(collect again to measure it)");
  return step;
}

}  // namespace volperf::plan
