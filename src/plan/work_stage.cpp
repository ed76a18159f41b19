#include "plan/work_stage.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "model/model.hpp"

namespace volperf::plan {

VolumeStep volume_step_by_work(CvCache& cache, const model::Dataset& data, const model::Workload& request,
                               double pixel_ratio) {
  return volume_steps_by_work(cache, data, {request}, pixel_ratio).front();
}

std::vector<VolumeStep> volume_steps_by_work(CvCache& cache, const model::Dataset& data,
                                             const std::vector<model::Workload>& requests, double pixel_ratio) {
  VolumeStep blank;
  blank.model = work_model;
  blank.interval_kind = "work-fit-cv";
  blank.from_work = true;
  blank.times.resize(data.devices.size());
  std::vector<VolumeStep> steps(requests.size(), blank);
  std::size_t with_work = 0;
  for (const auto& w : data.workloads) with_work += std::isfinite(w.samples) && std::isfinite(w.rays);
  if (with_work < 2) return steps;

  const auto fit = model::make_model(work_model);
  std::vector<std::size_t> all(data.rows.size());
  std::iota(all.begin(), all.end(), 0);
  fit->fit(data, all, {model::Scheme::UnseenVolume});
  std::string terms;
  for (const auto& t : fit->kept_features()) terms += (terms.empty() ? "" : " + ") + t;
  bool any = false;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const model::Workload& request = requests[k];
    VolumeStep& out = steps[k];
    for (std::size_t d = 0; d < data.devices.size(); ++d) {
      // The model gives the time at the image the work was estimated at (pixel_ratio x reference_pixels); the
      // planner keeps step-1 times at reference_pixels and scales them by pixel count, so the time is stored
      // divided by the ratio.
      const double ms = fit->predict_ms(data.devices[d], request);
      if (!(ms > 0)) continue;
      auto& t = out.times[d];
      t.ms = ms / pixel_ratio;
      t.fitted = true;
      t.min_bytes = t.max_bytes = request.bytes;
      for (const auto& o : data.rows)
        if (std::size_t(o.device) == d) {
          const double b = data.workloads[std::size_t(o.workload)].bytes;
          t.min_bytes = std::min(t.min_bytes, b), t.max_bytes = std::max(t.max_bytes, b);
        }
      t.how = std::string(work_model) + " (" + terms + ") from the file's estimated work: " +
              std::to_string(std::llround(request.samples)) + " samples, " +
              std::to_string(std::llround(request.rays)) + " rays per frame";
      out.used_fit = true;
    }
    any = any || out.used_fit;
  }
  if (!any) return steps;

  const auto cv = cache.get(work_model, data, model::Scheme::UnseenVolume, "raycast-work");
  for (auto& out : steps) {
    if (!out.used_fit) continue;
    set_volume_error(out, cv, work_model, "work fit", terms,
                     "collected ray-caster timings and counted work, leave one volume out", data.devices.size());
    out.summary = std::string(work_model) + " work fit (" + terms + ") on the file's estimated work";
  }
  return steps;
}

void set_estimated_work(model::Workload& w, const scene::WorkEstimate& e) {
  w.rays = e.work.rays;
  w.samples = e.work.samples;
  w.working_set = e.work.working_set_bytes;
  w.frames.clear();
  for (const auto& f : e.per_frame)
    w.frames.push_back({f.rays, f.samples, f.bricks_visited, f.working_set_bytes, f.voxels_per_pixel, f.pixels, model::missing});
}

}  // namespace volperf::plan
