#pragma once
// CPU reference renderer: the kernel's maths in double precision, written for clarity, with no
// acceleration (every sample from the box entry to the exit, no early termination, no skipping) and the
// transfer function evaluated exactly from its control points. The tests and --compare-reference judge
// the kernel against it.
#include "render/image.hpp"
#include "render/scene_names.hpp"
#include "volume/volume.hpp"

namespace volperf::render {

// Renders `volume` as given (apply scene::downsample first for configurations that down-sample).
// Uses up to `threads` threads over image rows (0 = hardware concurrency).
Image render_reference(const volume::Volume& volume, const RenderConfig& config, unsigned threads = 0);

}  // namespace volperf::render
