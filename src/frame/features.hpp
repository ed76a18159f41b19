#pragma once
// Per-frame features for dynamic frame prediction (thesis §3.2.2), computed on the CPU before the frame is
// rendered. The thesis renders the bounding geometry of the visible bricks into a depth texture and reads
// its 1x1 mipmap; here a low-resolution grid of rays walks the same brick visibility grid the kernel
// skips with (3D DDA, same camera), which gives the same averages (entry/exit depth, footprint) plus what
// a texture cannot: the path length through visible bricks, i.e. how many samples the kernel will take.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/bricks.hpp"
#include "scene/config.hpp"
#include "scene/schedule.hpp"
#include "scene/work_probe.hpp"
#include "volume/volume.hpp"

namespace volperf::frame {

// Column order of features everywhere (CSV, JSON, database, model design matrices).
enum Feature : int {
  RotX,              // camera orbit about x, degrees (the thesis's rotation attributes, as configured)
  RotY,              // camera orbit about y, degrees
  Depth,             // mean over footprint pixels of the visible geometry's (entry + exit) / 2, / far plane
  Footprint,         // fraction of image pixels whose ray meets a visible brick (image coverage)
  Alpha,             // average transfer-function alpha (thesis: the early-ray-termination attribute)
  Thickness,         // mean over footprint pixels of (exit - entry) / far plane
  VisibleFraction,   // visible bricks / bricks
  Distance,          // camera distance, largest half-extents
  Megapixels,        // image width x height / 1e6
  EstSamples,        // M samples: path length through visible bricks / step, over the whole image
  EstSamplesErt,     // the same, each ray stopped where its estimated opacity reaches the ERT threshold
  EstBrickSteps,     // M brick-DDA steps of the kernel (bricks crossed, up to the estimated ERT stop)
  EstComposited,     // M samples of EstSamplesErt whose transfer-function opacity is > 0 (the kernel composites
                     // only those; a transparent sample in a visible brick is cheaper)
  EstSampleSpread,   // EstSamplesErt, each sample weighted by the voxels one image pixel spans where it is
                     // taken: rays far apart share fewer cache lines, so a sample costs more when zoomed out
  EstSamplesX,       // EstSamplesErt, each sample weighted by |its ray's direction| along the volume's x axis:
  EstSamplesY,       // the neighbouring rays of a packet lie across the view, so how far apart in memory their
  EstSamplesZ,       // voxels are (x is contiguous, z a slice apart) depends on the view's direction
  EstSamplesBusiest, // EstSamplesErt of the compute unit that finishes last, times the units: the frame waits for
                     // it (scene/schedule.hpp); equals EstSamplesErt when the work-groups balance
  feature_count
};

const std::array<std::string, feature_count>& feature_names();
int feature_index(const std::string& name);  // -1 when unknown

using FeatureVector = std::array<double, feature_count>;

// What the pre-pass did, for the cost assertions: rays cast and brick cells walked.
struct ProbeWork {
  std::uint64_t rays = 0, brick_steps = 0;
};

struct ProbeResult {
  FeatureVector features{};
  ProbeWork work;
  double us = 0;  // wall time of the per-frame pre-pass (camera-dependent part)
};

// Rays along the larger image side. Most views of a random sequence show the volume small in the image
// (footprint under a quarter in 197 of 210 boston_teapot frames), so at 16 x 16 fewer than 64 rays land on
// it, and lobster's edge-on views (a thin slab) on a handful: est_samples_busiest then strayed 5-9 %
// (median) from a 64 x 64 probe, 1.5-3 % at 32 x 32. Refitted on the same timings (48 stored runs of the
// 8 shared volumes), 24 x 24 raised the random sequences' test R^2 by 0.004 on average and lifted both
// sequences below 0.9 (lobster random 0.883 -> 0.933, fuel realistic 0.877 -> 0.909), for 32-62 us per
// frame against 19-37 us at 16 x 16 (0.5-2 % of a 1.6-12 ms PoCL frame); 32 x 32 gained 0.003 more at
// 53-100 us (docs/measurements.md, "More training frames, a finer probe").
inline constexpr int default_probe_resolution = 24;

class FeatureProbe {
 public:
  // `grid` and `volume` (the rendered level) must outlive the probe. resolution: rays along the larger
  // image side (the other side in proportion, at least 1). schedule: how the device runs the frame's
  // work-groups (Renderer::group_schedule); the default, one unit, makes est_samples_busiest equal
  // est_samples_ert.
  FeatureProbe(const volume::Volume& volume, const scene::BrickGrid& grid, int resolution = default_probe_resolution,
               const scene::GroupSchedule& schedule = {})
      : volume_(volume), probe_(volume, grid, resolution), schedule_(schedule) {}

  // Features of the frame `config` will render with brick visibility `visible` (Renderer::visibility,
  // rebuilt only on transfer-function changes; its cost belongs to the renderer, not to prediction).
  ProbeResult compute(const scene::RenderConfig& config, const std::vector<std::uint8_t>& visible);

  int resolution() const { return probe_.resolution(); }
  std::array<int, 2> probe_size(int width, int height) const { return probe_.probe_size(width, height); }
  double last_tf_us() const { return probe_.last_tf_us(); }
  std::size_t tf_updates() const { return probe_.tf_updates(); }
  const std::vector<float>& brick_alpha() const { return probe_.brick_alpha(); }
  const scene::GroupSchedule& schedule() const { return schedule_; }

 private:
  const volume::Volume& volume_;
  scene::WorkProbe probe_;  // the brick-grid walk, shared with the work estimate of plan and inspect
  scene::GroupSchedule schedule_;
  std::vector<double> ray_samples_;  // per probe ray, reused across frames
};

}  // namespace volperf::frame
