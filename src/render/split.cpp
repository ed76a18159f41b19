#include "render/split.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "scene/downsample.hpp"

namespace volperf::render {

std::uint32_t ghost_margin(const RenderConfig& c) {
  if (c.mode == Mode::Iso) return std::uint32_t(std::ceil(c.step)) + 1;
  return c.mode == Mode::Dvr && c.shading ? 1 : 0;
}

namespace {

std::unique_ptr<volume::Volume> extract(const volume::Volume& v, const std::array<std::uint32_t, 3>& lo,
                                        const std::array<std::uint32_t, 3>& hi, int index) {
  auto part = std::make_unique<volume::Volume>();
  part->name = v.name + " part " + std::to_string(index);
  part->format = v.format;
  part->spacing = v.spacing;
  part->source_type = v.source_type;
  part->storage = v.storage;
  part->value_min = v.value_min;
  part->value_max = v.value_max;
  for (int a = 0; a < 3; ++a) part->dims[a] = hi[a] - lo[a] + 1;
  const bool bytes = v.storage == volume::ValueType::UInt8;
  (bytes ? part->data8.resize(part->voxel_count()) : part->data16.resize(part->voxel_count()));
  std::size_t at = 0;
  for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
    for (std::uint32_t y = lo[1]; y <= hi[1]; ++y) {
      const std::uint64_t from = v.index(lo[0], y, z);
      if (bytes)
        std::copy_n(v.data8.begin() + std::ptrdiff_t(from), part->dims[0], part->data8.begin() + std::ptrdiff_t(at));
      else
        std::copy_n(v.data16.begin() + std::ptrdiff_t(from), part->dims[0], part->data16.begin() + std::ptrdiff_t(at));
      at += part->dims[0];
    }
  part->file_bytes = part->storage_bytes();
  return part;
}

}  // namespace

PartView empty_part_view(const std::array<std::uint32_t, 3>& whole_dims) {
  PartView view;
  view.whole_dims = whole_dims;
  // lo = hi = 0: no point has 0 <= x < 0, so the kernels' exact test empties every ray's sample range.
  return view;
}

SplitRenderer::SplitRenderer(device::Session& session, const volume::Volume& volume, int parts,
                             const RenderConfig& config, std::uint32_t margin, const Renderer* like)
    : downsample_(config.downsample), margin_(margin) {
  if (downsample_ != 1) downsampled_ = std::make_unique<volume::Volume>(scene::downsample(volume, downsample_));
  whole_ = downsampled_ ? downsampled_.get() : &volume;
  split_ = scene::kd_split(whole_->dims, parts);
  constexpr float open = 1e30f;  // a face of the whole box: no bound (fast-math kernels assume no infinity)
  for (std::size_t i = 0; i < split_.parts.size(); ++i) {
    RenderedPart p;
    p.region = split_.parts[i];
    PartView& view = p.view;
    view.whole_dims = whole_->dims;
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t last = whole_->dims[a] - 1;
      p.held_lo[a] = p.region.lo[a] > margin ? p.region.lo[a] - margin : 0;
      p.held_hi[a] = std::min(last, p.region.hi[a] + margin);
      view.clip_lo[a] = p.region.lo[a] > 0 ? float(p.region.lo[a]) : -open;
      view.clip_hi[a] = p.region.hi[a] < last ? float(p.region.hi[a]) : open;
    }
    view.origin = p.held_lo;
    p.volume = extract(*whole_, p.held_lo, p.held_hi, int(i));
    p.renderer = std::make_unique<Renderer>(session, *p.volume);
    if (like) {
      p.renderer->packet = like->packet;
      p.renderer->path = like->path;
      p.renderer->packet_tile_width = like->packet_tile_width;
      p.renderer->work_group = like->work_group;
    }
    RenderConfig part_config = config;
    part_config.downsample = 1;
    p.renderer->release_other_paths(p.renderer->volume_path(part_config));
    parts_.push_back(std::move(p));
  }
}

SplitRenderer::~SplitRenderer() = default;

SplitRenderer::Frame SplitRenderer::render(const RenderConfig& config, const RenderOptions& options) {
  if (config.downsample != downsample_)
    throw std::invalid_argument("this split was made at down-sampling " + std::to_string(downsample_));
  if (ghost_margin(config) > margin_)
    throw std::invalid_argument("the configuration needs a ghost margin of " + std::to_string(ghost_margin(config)) +
                                " voxels, the split holds " + std::to_string(margin_));
  RenderConfig c = config;
  c.downsample = 1;  // the parts are cut from the down-sampled volume
  Frame f;
  for (RenderedPart& p : parts_) {
    // A part holds only the layout this configuration reads (iso uses another kernel and layout than the
    // packet kernel's DVR), so that its memory is the part's device bytes for this configuration.
    p.renderer->release_other_paths(p.renderer->volume_path(c));
    RenderOptions o = options;
    o.part = &p.view;
    f.parts.push_back(p.renderer->render(c, o));
  }
  const Camera cam = make_camera(c, whole_->dims, whole_->spacing);
  f.order = scene::front_to_back(split_, cam.world_to_voxel(cam.eye_world));
  std::vector<const Image*> images;
  for (int i : f.order) images.push_back(&f.parts[std::size_t(i)].image);
  // Into a buffer kept between frames, as a compositing node keeps its frame buffer: on this host a fresh
  // 4 MiB image costs more in first-touch page faults (~25 ms at 512^2 with 8 parts) than compositing.
  const auto start = std::chrono::steady_clock::now();
  composite_into(target_, images, c.mode);
  f.composite_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  f.image = target_;
  return f;
}

Image composite(const std::vector<const Image*>& images, Mode mode) {
  Image out;
  composite_into(out, images, mode);
  return out;
}

void composite_into(Image& out, const std::vector<const Image*>& images, Mode mode) {
  if (images.empty()) throw std::invalid_argument("nothing to composite");
  const Image& front = *images.front();
  if (out.rgba.size() != front.rgba.size()) out = Image(front.width, front.height);
  std::copy(front.rgba.begin(), front.rgba.end(), out.rgba.begin());  // the front image over nothing is itself
  const std::size_t n = out.rgba.size();
  float* a = out.rgba.data();
  // One loop per mode, so that each is a plain pass over the pixels the compiler can vectorise.
  for (std::size_t k = 1; k < images.size(); ++k) {
    const float* s = images[k]->rgba.data();
    switch (mode) {
      case Mode::Dvr:
        for (std::size_t i = 0; i < n; i += 4) {
          const float w = 1.0f - a[i + 3];
          for (int ch = 0; ch < 4; ++ch) a[i + ch] += w * s[i + ch];
        }
        break;
      case Mode::Mip:
        for (std::size_t i = 0; i < n; ++i) a[i] = std::max(a[i], s[i]);
        break;
      case Mode::Los:
        for (std::size_t i = 0; i < n; i += 4) {
          for (int ch = 0; ch < 3; ++ch) a[i + ch] = std::min(a[i + ch] + s[i + ch], 1.0f);
          a[i + 3] = std::max(a[i + 3], s[i + 3]);
        }
        break;
      case Mode::Iso:
        for (std::size_t i = 0; i < n; i += 4)
          if (a[i + 3] == 0.0f && s[i + 3] > 0.0f) std::copy_n(s + i, 4, a + i);
        break;
    }
  }
}

}  // namespace volperf::render
