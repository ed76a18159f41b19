#pragma once
// The volume step (step 1 of a plan) from the work of the scene (plan --volume FILE): the file's rays,
// samples and working set estimated by the brick-grid pre-pass (scene/work.hpp) over the collector's
// sequence at the requested image size, and each measured device's time from the work model (work-rates)
// fitted on the collected volumes' counted work. The size fit (volume_step_by_size) remains for
// --file-size, where there is no scene.
#include "model/dataset.hpp"
#include "plan/cv_cache.hpp"
#include "plan/size_stage.hpp"
#include "scene/work.hpp"

namespace volperf::plan {

inline constexpr const char* work_model = "work-rates";

// `request` carries the estimated work (at the collected image where the request has another);
// `pixel_ratio` = its pixels / reference_pixels. Returns a volume step without any fitted time (used_fit
// false) when no collected volume has counted work (a database collected before schema 9): the caller then
// falls back to volume_step_by_size.
VolumeStep volume_step_by_work(CvCache& cache, const model::Dataset& data, const model::Workload& request,
                               double pixel_ratio);

// The same for several requests (the parts of a split) with one fit and one cross-validation.
std::vector<VolumeStep> volume_steps_by_work(CvCache& cache, const model::Dataset& data,
                                             const std::vector<model::Workload>& requests, double pixel_ratio);

// A workload's counted-work fields from an estimate: its mean and each frame's work.
void set_estimated_work(model::Workload& workload, const scene::WorkEstimate& estimate);

}  // namespace volperf::plan
