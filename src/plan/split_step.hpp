#pragma once
// Step 1 of a split plan: every part's time on every measured device from its estimated work (the same
// work model and fit as one volume, plan/work_stage.hpp), and the slowest part per device, since a
// sort-last frame waits for its slowest part before it composites.
#include <cstddef>
#include <vector>

#include "plan/planner.hpp"
#include "plan/size_stage.hpp"

namespace volperf::plan {

// A part's kernel runs over the whole image whatever its work, so every part pays the launch and the
// whole-image pass. The work model, fitted on whole-volume frames (each pays them once, beside its work),
// cannot separate them from the work: its own time for no work (its launch term) was 0.00-0.12 ms where
// parts without a sample took 0.25-0.45 ms on PoCL. So a part's time is the model's time for its work
// less the model's time for no work, plus the device's measured empty frame (store::empty_frame_metric),
// where it has one; without one, the model's time as it is. One part is the whole volume, whose own frames
// the launch term was fitted on: its time stays the model's.
double part_time_ms(std::size_t parts, double work_ms, double no_work_ms, double empty_frame_ms);
// `w` with no rays, samples or bricks (in its mean and in every frame): what the model charges for nothing.
model::Workload without_work(model::Workload w);

// `request`: the requested volume's workload (the largest part's shape); on return it carries the work of
// the part slowest on the most devices, which step 2 predicts the catalog GPUs from. `work_ratio`: the
// estimate's pixels / reference_pixels; `pixel_scale`: the requested image's. Fills `out`; the returned
// step's time per device is that device's slowest part.
// `split_factor`: PlanRequest::split_factor, applied to every part of the devices it names.
VolumeStep split_volume_step(CvCache& cache, const model::Dataset& data, const std::vector<PlanRequest::PartWork>& parts,
                             double work_ratio, double pixel_scale, const std::map<std::string, double>& split_factor,
                             model::Workload& request, PartTimes& out);

}  // namespace volperf::plan
