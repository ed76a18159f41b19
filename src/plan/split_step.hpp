#pragma once
// Step 1 of a split plan: every part's time on every measured device from its estimated work (the same
// work model and fit as one volume, plan/work_stage.hpp), and the slowest part per device, since a
// sort-last frame waits for its slowest part before it composites.
#include <vector>

#include "plan/planner.hpp"
#include "plan/size_stage.hpp"

namespace volperf::plan {

// `request`: the requested volume's workload (the largest part's shape); on return it carries the work of
// the part slowest on the most devices, which step 2 predicts the catalog GPUs from. `work_ratio`: the
// estimate's pixels / reference_pixels; `pixel_scale`: the requested image's. Fills `out`; the returned
// step's time per device is that device's slowest part.
VolumeStep split_volume_step(CvCache& cache, const model::Dataset& data, const std::vector<PlanRequest::PartWork>& parts,
                             double work_ratio, double pixel_scale, model::Workload& request, PartTimes& out);

}  // namespace volperf::plan
