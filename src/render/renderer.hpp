#pragma once
// The OpenCL ray caster's host side: uploads a volume once, keeps its brick grid, and renders frames for
// any RenderConfig with the kernel time taken from OpenCL profiling events.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "device/session.hpp"
#include "render/image.hpp"
#include "render/layout.hpp"
#include "render/scene_names.hpp"
#include "scene/schedule.hpp"
#include "volume/volume.hpp"

namespace volperf::render {

// A renderer that holds one part of a sort-last split (render/split.hpp) renders it in the whole volume's
// camera: the whole box, the whole ray's sample positions, only the samples in the clip region.
struct PartView {
  std::array<std::uint32_t, 3> whole_dims{0, 0, 0};  // the whole (rendered) volume: camera, box, LOS scale
  std::array<std::uint32_t, 3> origin{0, 0, 0};      // the renderer's first voxel in whole coordinates
  std::array<float, 3> clip_lo{0, 0, 0}, clip_hi{0, 0, 0};  // lo <= p < hi; +-1e30 on a face of the whole box
};

struct RenderOptions {
  bool counters = false;  // per-pixel counters (costs a little kernel time; timing runs leave it off)
  const PartView* part = nullptr;  // render as one part of a split (kernel built with SPLIT)
};

struct FrameCounters {
  std::uint64_t rays = 0;                   // pixels whose ray hit the volume's box
  std::uint64_t samples = 0;                // volume samples taken (gradient samples not counted)
  std::uint64_t rays_terminated_early = 0;  // ERT stopped the ray (DVR opacity, MIP max, LOS saturation)
  std::uint64_t bricks_skipped = 0;         // invisible bricks crossed by rays, summed over rays
  std::uint64_t bricks_visited = 0;         // bricks crossed by rays (ESS only), summed over rays
  // Bytes (stored voxel size) of the bricks any ray took samples in: the working set (ESS only, else unset).
  std::optional<std::uint64_t> working_set_bytes;
};

struct FrameResult {
  double kernel_ms = 0;  // CL_PROFILING_COMMAND_START..END of the ray-casting kernel
  Image image;
  bool valid = true;
  std::string invalid_reason;  // set when the image has NaN or infinity
  std::optional<FrameCounters> counters;
  std::vector<std::uint32_t> samples_per_pixel;  // with counters only
};

struct MemoryUse {
  std::uint64_t volume = 0, bricks = 0, image = 0, transfer_function = 0, counters = 0;
  std::uint64_t total() const { return volume + bricks + image + transfer_function + counters; }
};

class Renderer {
 public:
  // Uploads the volume; `volume` must outlive the renderer. Throws Error(Input) for volumes the kernel
  // cannot address (a dimension below 2, more than 2^31 voxels) and Error(Runtime) when the device
  // cannot hold it.
  Renderer(device::Session& session, const volume::Volume& volume);
  ~Renderer();

  FrameResult render(const RenderConfig& config, const RenderOptions& options = {});
  device::Session& session() { return session_; }

  // The volume actually rendered at a down-sampling factor (the source itself at 1).
  const volume::Volume& rendered_volume(int downsample);
  // Brick min/max grid of the rendered volume (built on first use, then kept).
  const BrickGrid& brick_grid(int downsample, int brick_size);
  // Visible bricks for a configuration; recomputed only when the transfer function, threshold, iso value,
  // mode, brick size or down-sampling changes.
  const std::vector<std::uint8_t>& visibility(const RenderConfig& config);
  std::size_t visibility_builds() const { return visibility_builds_; }

  // Drops uploaded layouts other than `keep` (after a probe chose it).
  void release_other_paths(VolumePath keep);

  // Device memory held now: the volume level(s) uploaded, brick visibility, image, TF table, counters.
  MemoryUse memory() const;

  // Kernel variant: 0 = one ray per work-item (raycast.cl, GPUs), 8 or 16 = that many rays per
  // work-item in SIMD lanes (raycast_packet.cl, CPU devices). Iso mode and the image path always use the
  // first.
  int packet_width(const RenderConfig& config) const;
  // The volume path a configuration renders with (render/layout.hpp): the requested one where the kernel
  // variant has it, else plain. Unrequested: pairs for the packet kernel on uint8 volumes, else plain.
  VolumePath volume_path(const RenderConfig& config) const;
  // How the packet kernel reads the transfer function (render/layout.hpp): segments in DVR at one sample
  // per voxel when the function has a finite table and fits the kernel (max_kernel_tf_knots knots,
  // kernel_tf_values numbers), else the table; the scalar kernel and the other modes always read the
  // table. tf_path_request overrides the choice where segments are possible; Table is always possible.
  TfPath tf_path(const RenderConfig& config) const;
  std::string build_options(const RenderConfig& config) const;
  // The samples the packet kernel stepped through for `frame` (rendered with counters) of `config`: per
  // work-item tile its longest ray's samples times the lanes, summed, idle lanes included (a packet steps
  // until its last lane stops). NaN for the scalar kernel or a frame without counters.
  double packet_samples(const RenderConfig& config, const FrameResult& frame) const;
  // How this device runs a frame of `config`: the pixels one work-group covers (a work-item's tile times
  // work_group), the compute units, and the dispatch (PoCL's CPU driver hands out runs of groups, any
  // other device is taken to hand them out one at a time).
  scene::GroupSchedule group_schedule(const RenderConfig& config) const;
  // Overrides: packet = -1 chooses by device type (CPU: 16, else 0); path unset chooses as above (or
  // set both from a measured probe, render/probe.hpp); a packet covers packet_tile_width x
  // (lanes / packet_tile_width) pixels; work_group is in work-items.
  int packet = -1;
  std::optional<VolumePath> path;
  std::optional<TfPath> tf_path_request;
  int packet_tile_width = 4;
  std::array<std::size_t, 2> work_group{8, 8};

 private:
  struct Level;
  Level& level(int downsample);
  // Sets the kernel's volume argument (none for a null kernel), uploading the path's layout on first use.
  void set_volume_arg(cl::Kernel* kernel, int arg, Level& level, VolumePath path);
  int tile_width(int lanes) const;
  // Pixels one work-item covers, {width, height}: 1 x 1 on the scalar kernel (lanes 0), a tile of
  // tile_width x lanes / tile_width on the packet kernel. render() lays the work-items out by it, and
  // packet_samples and group_schedule count by it.
  std::array<int, 2> item_pixels(int lanes) const;
  // The packet kernel reads unorm16 RGBA entries unless the table holds a NaN or infinity.
  bool packed_tf(const RenderConfig& config) const;
  // The packet kernel reads the table (not the segments), as unorm16 entries.
  bool packed_table(const RenderConfig& config) const;
  // kernel_tf_segments of the configuration's function, computed once per function (tf_path, the build
  // options and the upload all ask for it on every frame).
  const TfSegments& tf_segments(const RenderConfig& config) const;
  int table_entries(const RenderConfig& config) const;

  device::Session& session_;
  const volume::Volume& source_;
  std::map<int, std::unique_ptr<Level>> levels_;
  std::size_t visibility_builds_ = 0;
  cl::Buffer tf_buffer_, image_buffer_, counter_buffer_, touched_buffer_;
  std::string tf_key_;
  mutable std::string finite_key_;
  mutable bool finite_ = true;
  mutable std::optional<scene::TransferFunction> segments_tf_;
  mutable TfSegments segments_;
  std::size_t image_pixels_ = 0, counter_pixels_ = 0, touched_bricks_ = 0;
  std::uint64_t tf_bytes_ = 0;
  std::array<float, kernel_tf_values> tf_values_{};  // the segments' numbers, passed by value (layout.hpp)
  float tf_floor_ = -1;  // values below it are transparent: packed table or segments (KernelParams)
};

}  // namespace volperf::render
