#pragma once
// Sort-last split rendering on one device: the volume is kd-split into parts (scene/split.hpp), each part
// is uploaded and rendered on its own (its own buffer, brick grid, empty-space skipping and early
// termination) in the whole volume's camera, and the part images are composited front to back on the host.
// A part takes exactly the samples of the unsplit ray that fall in its sample region (same positions,
// each sample in one part), so the composite equals the unsplit image up to rounding in the compositing,
// the samples early ray termination leaves out differently, and iso crossings at a shared plane.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "render/renderer.hpp"
#include "scene/split.hpp"

namespace volperf::render {

// Voxels a part holds beyond its sample region on each side (clipped to the volume). Trilinear sampling
// needs none (the shared plane is the ghost layer); DVR shading 1 (central differences one voxel out);
// iso ceil(step) + 1 (the sample before the part's first, and the gradient at a hit between them).
std::uint32_t ghost_margin(const RenderConfig& config);

// A view of the whole volume (dims `whole_dims`) whose clip region is empty: every ray is set up, clipped
// to nothing and written, none samples. Rendered through it, a frame costs what a split part pays beyond
// its work: the launch and the whole-image pass (the collector's empty-frame measurement).
PartView empty_part_view(const std::array<std::uint32_t, 3>& whole_dims);

struct RenderedPart {
  scene::SplitPart region;                       // sample region, and the voxels lo..hi of the split
  std::array<std::uint32_t, 3> held_lo{}, held_hi{};  // voxels uploaded: the region and the ghost margin
  std::unique_ptr<volume::Volume> volume;        // those voxels
  std::unique_ptr<Renderer> renderer;
  PartView view;
};

class SplitRenderer {
 public:
  // Splits `volume` (down-sampled first by config.downsample) into `parts` parts (a power of two) holding
  // `margin` ghost voxels (at least ghost_margin of every configuration rendered). Kernel settings (packet,
  // volume path, tile width, work-group) are copied from `like` when given. `volume` must outlive this.
  SplitRenderer(device::Session& session, const volume::Volume& volume, int parts, const RenderConfig& config,
                std::uint32_t margin, const Renderer* like = nullptr);
  ~SplitRenderer();

  struct Frame {
    std::vector<FrameResult> parts;  // by part index
    std::vector<int> order;          // part indices front to back for this frame's eye
    Image image;                     // the composite
    double composite_ms = 0;         // host time of the composite
  };
  // Throws std::invalid_argument for a configuration this split cannot render (another down-sampling
  // factor, a larger ghost margin).
  Frame render(const RenderConfig& config, const RenderOptions& options = {});

  const scene::Split& split() const { return split_; }
  const std::vector<RenderedPart>& parts() const { return parts_; }
  std::uint32_t margin() const { return margin_; }

 private:
  std::unique_ptr<volume::Volume> downsampled_;
  const volume::Volume* whole_ = nullptr;
  int downsample_ = 1;
  std::uint32_t margin_ = 0;
  scene::Split split_;
  std::vector<RenderedPart> parts_;
  Image target_;  // the composite, kept between frames
};

// The composite of premultiplied part images in front-to-back order: DVR C = C_front + (1 - A_front) C_back,
// MIP the maximum, LOS the sum clamped to 1 (each part's image is its clamped share of the normalised sum),
// iso the front-most image with a hit (alpha > 0).
Image composite(const std::vector<const Image*>& front_to_back, Mode mode);
// The same into `out`, whose storage is reused when it has the size already.
void composite_into(Image& out, const std::vector<const Image*>& front_to_back, Mode mode);

}  // namespace volperf::render
