#include "plan/split_step.hpp"

#include <algorithm>
#include <cmath>

#include "core/stats.hpp"
#include "plan/work_stage.hpp"

namespace volperf::plan {

VolumeStep split_volume_step(CvCache& cache, const model::Dataset& data, const std::vector<PlanRequest::PartWork>& parts,
                             double work_ratio, double pixel_scale, model::Workload& request, PartTimes& out) {
  std::vector<model::Workload> requests;
  for (const auto& p : parts) {
    model::Workload w = request;
    w.bytes = p.file_bytes;
    w.voxels = p.voxels;
    set_estimated_work(w, p.work);
    requests.push_back(std::move(w));
  }
  const std::vector<VolumeStep> steps = volume_steps_by_work(cache, data, requests, work_ratio);
  const std::size_t devices = data.devices.size();
  out = PartTimes{};
  for (const auto& d : data.devices) out.devices.push_back(d.name);
  out.ms.assign(parts.size(), std::vector<double>(devices, model::missing));
  std::vector<int> slowest_votes(parts.size(), 0);
  VolumeStep step = steps.front();
  for (std::size_t d = 0; d < devices; ++d) {
    int slowest = -1;
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const double ms = steps[p].times[d].ms;
      if (!(ms > 0)) continue;
      out.ms[p][d] = ms * pixel_scale;
      sum += ms, ++n;
      if (slowest < 0 || ms > steps[std::size_t(slowest)].times[d].ms) slowest = int(p);
    }
    if (slowest < 0) {
      step.times[d] = DeviceTime{};
      continue;
    }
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
  return step;
}

}  // namespace volperf::plan
