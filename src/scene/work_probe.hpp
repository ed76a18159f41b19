#pragma once
// The CPU pre-pass over a volume's brick grid: a low-resolution grid of rays walks the same brick
// visibility grid the kernel skips with (3D DDA, same camera, same step), with each brick's expected
// opacity per sample from its value histogram, and adds up what the kernel will do: samples (stopped
// where the estimated opacity reaches the ERT threshold), brick steps, skipped bricks, the bricks that
// take samples. Device-free, so plan can estimate the work of a volume that was never rendered, and the
// frame predictor takes its per-frame features from the same walk.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/brick_summary.hpp"
#include "scene/bricks.hpp"
#include "scene/config.hpp"
#include "volume/volume.hpp"

namespace volperf::scene {


// Sums over the probe rays of one frame (world units; t along each ray from the eye).
struct ProbeTotals {
  std::uint64_t rays = 0;         // probe rays cast
  std::uint64_t box_hits = 0;     // of those, rays that meet the volume's box (the kernel counts these as rays)
  std::uint64_t hits = 0;         // rays that meet a visible brick
  std::uint64_t brick_steps = 0;  // brick cells walked by the pre-pass (its own cost)
  double entry_exit = 0;          // sum over hit rays of (entry + exit) / 2 of the visible geometry
  double thickness = 0;           // sum over hit rays of exit - entry
  double visible_length = 0;      // world length inside visible bricks
  double entry_samples = 0;       // the half sample per ray whose entry brick is visible (in visible_length's count)
  double samples = 0;             // samples until the estimated opacity reaches the ERT threshold
  double composited = 0;          // of those, the expected number with opacity > 0
  double sample_depth = 0;        // sum over those samples of their t
  std::array<double, 3> samples_along{0, 0, 0};  // those samples, each times |its ray's direction| along x, y, z
  double bricks_visited = 0;      // brick-DDA steps up to that stop (the kernel's bricks_visited)
  double bricks_skipped = 0;      // of those, invisible bricks
  double dt = 0;                  // world length of one step
  double far = 0;                 // eye-to-centre distance plus the box's half-diagonal
  double tan_half_fov_y = 1;
};

class WorkProbe {
 public:
  // `grid` and `volume` (the rendered level) must outlive the probe; it takes the per-brick histograms
  // from the volume. resolution: rays along the larger image side (the other side in proportion, at least 1).
  WorkProbe(const volume::Volume& volume, const BrickGrid& grid, int resolution);
  // From a summary (its grid and histograms), which must outlive the probe: no voxels needed.
  WorkProbe(const BrickSummary& summary, int resolution);

  // Walks the frame `config` renders with brick visibility `visible`. `touched`, when given, gets 1 for
  // every brick a probe ray took samples in (sized to the grid); `ray_samples` each probe ray's samples
  // (probe_size, row-major from the image's top-left; 0 where a ray takes none).
  ProbeTotals trace(const RenderConfig& config, const std::vector<std::uint8_t>& visible,
                    std::vector<std::uint8_t>* touched = nullptr, std::vector<double>* ray_samples = nullptr);

  // The per-brick opacity for the configuration's transfer function, step and noise threshold; trace calls
  // it too, and it does nothing when they are unchanged.
  void prepare(const RenderConfig& config);

  // Renders the probe's volume as a part of a larger one (sort-last split, scene/split.hpp): the camera is
  // the whole volume's (whole_dims) and the part's first voxel sits at `offset` in it. A ray then enters
  // the part with opacity 0 (its own ERT) and takes the whole ray's sample positions: a first sample on
  // the part's entry only where that is the whole box's entry.
  void place(const std::array<std::uint32_t, 3>& whole_dims, const std::array<std::uint32_t, 3>& offset);

  int resolution() const { return resolution_; }
  // Rays of the pre-pass for an image: resolution along the larger side.
  std::array<int, 2> probe_size(int width, int height) const;
  // Wall time of the last per-brick opacity update (runs only when the transfer function or step changes).
  double last_tf_us() const { return tf_us_; }
  std::size_t tf_updates() const { return tf_updates_; }
  const std::vector<float>& brick_alpha() const { return brick_alpha_; }

 private:
  std::array<std::uint32_t, 3> dims_;
  std::array<double, 3> spacing_;
  const BrickGrid& grid_;
  int resolution_;
  std::array<std::uint32_t, 3> camera_dims_;       // the volume the camera frames (the whole one for a part)
  std::array<std::uint32_t, 3> offset_{0, 0, 0};  // the probe volume's first voxel in it
  BrickSummary own_;                         // the histograms when built from a volume
  const std::vector<std::uint16_t>* histograms_;  // brick_histogram_bins per brick
  const std::vector<std::uint32_t>* brick_voxels_;
  std::vector<float> brick_alpha_;  // expected opacity of one sample in the brick (step-corrected)
  std::vector<double> brick_log_transmittance_;  // log(1 - brick_alpha_)
  std::vector<double> brick_shown_;  // share of the brick's voxels the transfer function gives opacity > 0
  TransferFunction tf_;  // what the opacities were computed for
  double tf_step_ = 0, tf_noise_ = 0;
  double tf_us_ = 0;
  std::size_t tf_updates_ = 0;
};

}  // namespace volperf::scene
