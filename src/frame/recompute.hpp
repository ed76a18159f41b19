#pragma once
// Today's features for stored frames, without a device: when the pre-pass changes, frames measured
// before can be refitted with what it computes now (`volperf frame --refit RUN --recompute VOLUME`), so a
// change of features is judged on the same timings, not on a new measurement under other load.
#include <vector>

#include "frame/measure.hpp"
#include "scene/schedule.hpp"
#include "volume/volume.hpp"

namespace volperf::frame {

// Replaces every frame's features (and probe work) with those FeatureProbe computes now for its stored
// configuration, on `source` (the volume the run rendered) at its down-sampling and brick size, with the
// device's work-group schedule the run stored. Timings, tf_us and feature_us stay as measured.
void recompute_features(std::vector<FrameRecord>& frames, const volume::Volume& source, int probe_resolution,
                        const scene::GroupSchedule& schedule);

}  // namespace volperf::frame
