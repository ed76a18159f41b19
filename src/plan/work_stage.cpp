#include "plan/work_stage.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "model/model.hpp"

namespace volperf::plan {

VolumeStep volume_step_by_work(CvCache& cache, const model::Dataset& data, const model::Workload& request,
                               double pixel_ratio) {
  VolumeStep out;
  out.model = work_model;
  out.interval_kind = "work-fit-cv";
  out.from_work = true;
  out.times.resize(data.devices.size());
  std::size_t with_work = 0;
  for (const auto& w : data.workloads) with_work += std::isfinite(w.samples) && std::isfinite(w.rays);
  if (with_work < 2) return out;

  const auto fit = model::make_model(work_model);
  std::vector<std::size_t> all(data.rows.size());
  std::iota(all.begin(), all.end(), 0);
  fit->fit(data, all, {model::Scheme::UnseenVolume});
  std::string terms;
  for (const auto& t : fit->kept_features()) terms += (terms.empty() ? "" : " + ") + t;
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
            std::to_string(std::llround(request.samples)) + " samples, " + std::to_string(std::llround(request.rays)) +
            " rays per frame";
    out.used_fit = true;
  }
  if (!out.used_fit) return out;

  const auto cv = cache.get(work_model, data, model::Scheme::UnseenVolume, "raycast-work");
  set_volume_error(out, cv, work_model, "work fit", terms,
                   "collected ray-caster timings and counted work, leave one volume out", data.devices.size());
  out.summary = std::string(work_model) + " work fit (" + terms + ") on the file's estimated work";
  return out;
}

}  // namespace volperf::plan
