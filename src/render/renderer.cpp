#include "render/renderer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.hpp"
#include "core/util.hpp"
#include "scene/camera.hpp"
#include "scene/downsample.hpp"

namespace volperf::render {

struct Renderer::Level {
  std::unique_ptr<volume::Volume> owned;  // down-sampled copy; null at factor 1
  const volume::Volume* volume = nullptr;
  cl::Buffer plain, pairs;  // render/layout.hpp, each uploaded on first use
  cl::Image3D image;
  std::uint64_t plain_bytes = 0, pairs_bytes = 0, image_bytes = 0;
  std::map<int, BrickGrid> grids;
  std::string visibility_key;
  std::vector<std::uint8_t> visible;
  cl::Buffer visible_buffer;
};

// Must match params_t in kernels/raycast.cl.
struct KernelParams {
  cl_float dt, ert_threshold, noise, iso, los_factor, mip_max, tf_floor, pad1;
};

namespace {

void check_renderable(const volume::Volume& v) {
  const std::string name = v.source_path.empty() ? v.name : v.source_path;
  for (auto d : v.dims)
    if (d < 2) fail_input(name, "every dimension must be at least 2 voxels to ray cast, got " +
                                    std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                                    std::to_string(v.dims[2]));
  if (v.voxel_count() >= (std::uint64_t(1) << 31)) fail_input(name, "more than 2^31 voxels cannot be addressed by the kernel");
  const std::size_t expect = v.voxel_count();
  if ((v.storage == volume::ValueType::UInt8 ? v.data8.size() : v.data16.size()) != expect)
    fail_input(name, "voxel array size does not match the dimensions");
}

std::string upper(std::string s) {
  for (char& ch : s) ch = char(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

cl_float4 f4(const Vec3& v) { return {{cl_float(v[0]), cl_float(v[1]), cl_float(v[2]), 0.0f}}; }

cl::Buffer upload(cl::Context& ctx, const void* data, std::size_t bytes, const std::string& what) {
  try {
    return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data));
  } catch (const cl::Error& e) {
    throw Error(ErrorKind::Runtime, "cannot upload " + what + " (" + std::to_string(bytes) +
                                        " bytes) to the device: " + device::cl_error_name(e.err()));
  }
}

}  // namespace

Renderer::Renderer(device::Session& session, const volume::Volume& volume) : session_(session), source_(volume) {
  check_renderable(volume);
  // The layout is uploaded on the first frame, once packet and path are known: uploading the default here
  // cost a 1 GiB volume 2 GiB of device memory (the pairs) even when another path was asked for.
}

Renderer::~Renderer() = default;

Renderer::Level& Renderer::level(int downsample) {
  auto& slot = levels_[downsample];
  if (slot) return *slot;
  auto lv = std::make_unique<Level>();
  if (downsample == 1) {
    lv->volume = &source_;
  } else {
    lv->owned = std::make_unique<volume::Volume>(scene::downsample(source_, downsample));
    lv->volume = lv->owned.get();
    check_renderable(*lv->volume);
  }
  slot = std::move(lv);
  return *slot;
}

void Renderer::set_volume_arg(cl::Kernel* kernel, int arg, Level& lv, VolumePath p) {
  const volume::Volume& v = *lv.volume;
  switch (p) {
    case VolumePath::Plain:
      if (!lv.plain()) lv.plain = upload_plain(session_, v, lv.plain_bytes);
      if (kernel) kernel->setArg(arg, lv.plain);
      break;
    case VolumePath::Pairs:
      if (!lv.pairs()) lv.pairs = upload_pairs(session_, v, lv.pairs_bytes);
      if (kernel) kernel->setArg(arg, lv.pairs);
      break;
    case VolumePath::Image:
      if (!lv.image()) lv.image = upload_image(session_, v, lv.image_bytes);
      if (kernel) kernel->setArg(arg, lv.image);
      break;
  }
}

void Renderer::release_other_paths(VolumePath keep) {
  for (auto& [factor, lv] : levels_) {
    if (keep != VolumePath::Plain) lv->plain = cl::Buffer(), lv->plain_bytes = 0;
    if (keep != VolumePath::Pairs) lv->pairs = cl::Buffer(), lv->pairs_bytes = 0;
    if (keep != VolumePath::Image) lv->image = cl::Image3D(), lv->image_bytes = 0;
  }
}

const volume::Volume& Renderer::rendered_volume(int downsample) { return *level(downsample).volume; }

const BrickGrid& Renderer::brick_grid(int downsample, int brick_size) {
  Level& lv = level(downsample);
  auto it = lv.grids.find(brick_size);
  if (it == lv.grids.end()) it = lv.grids.emplace(brick_size, build_brick_grid(*lv.volume, brick_size)).first;
  return it->second;
}

const std::vector<std::uint8_t>& Renderer::visibility(const RenderConfig& c) {
  Level& lv = level(c.downsample);
  const std::string key = visibility_key(c);
  if (key != lv.visibility_key) {
    lv.visible = brick_visibility(brick_grid(c.downsample, c.brick_size), c);
    const std::vector<cl_int> flags(lv.visible.begin(), lv.visible.end());  // 32-bit: the packet kernel gathers them
    lv.visible_buffer = upload(session_.context(), flags.data(), flags.size() * sizeof(cl_int), "brick visibility");
    lv.visibility_key = key;
    ++visibility_builds_;
  }
  return lv.visible;
}

int Renderer::packet_width(const RenderConfig& c) const {
  if (c.mode == Mode::Iso || path == VolumePath::Image) return 0;
  if (packet >= 0) return packet;
  return session_.info().type == device::DeviceType::Cpu ? 16 : 0;
}

VolumePath Renderer::volume_path(const RenderConfig& c) const {
  const bool lanes = packet_width(c) > 0, uint8 = source_.storage == volume::ValueType::UInt8;
  if (!path) return lanes && uint8 ? VolumePath::Pairs : VolumePath::Plain;
  if (*path == VolumePath::Pairs && !(lanes && uint8)) return VolumePath::Plain;
  if (*path == VolumePath::Image && lanes) return VolumePath::Plain;
  return *path;
}

bool Renderer::packed_tf(const RenderConfig& c) const {
  const std::string key = c.tf.to_json().dump() + "|" + std::to_string(c.step);
  if (key != finite_key_) {
    const std::vector<float> table = c.tf.kernel_table(kernel_table_size, c.step);
    finite_ = std::all_of(table.begin(), table.end(), [](float x) { return std::isfinite(x); });
    finite_key_ = key;
  }
  return finite_;
}

// The packed table has the float table's entries: 1024 or 256 measured no faster (issue 18) and would
// loosen the image bound.
int Renderer::table_entries(const RenderConfig&) const { return kernel_table_size; }

TfPath Renderer::tf_path(const RenderConfig& c) const {
  // The table folds the opacity correction 1 - (1 - a)^step into its entries; segments would need a power
  // per sample, so they are used at one sample per voxel only, where the correction is the identity.
  if (!(packet_width(c) > 0 && c.mode == Mode::Dvr && c.step == 1.0 && packed_tf(c))) return TfPath::Table;
  const TfSegments& t = tf_segments(c);  // within the limits of layout.hpp
  if (t.knots > max_kernel_tf_knots || t.values.size() > kernel_tf_values) return TfPath::Table;
  return tf_path_request.value_or(TfPath::Segments);
}

const TfSegments& Renderer::tf_segments(const RenderConfig& c) const {
  if (!segments_tf_ || !(*segments_tf_ == c.tf)) {
    segments_ = kernel_tf_segments(c.tf);
    segments_tf_ = c.tf;
  }
  return segments_;
}

bool Renderer::packed_table(const RenderConfig& c) const {
  return packet_width(c) > 0 && c.mode == Mode::Dvr && tf_path(c) == TfPath::Table && packed_tf(c);
}

int Renderer::tile_width(int lanes) const { return std::min(packet_tile_width, lanes); }

std::array<int, 2> Renderer::item_pixels(int lanes) const {
  if (!lanes) return {1, 1};
  const int w = tile_width(lanes);
  return {w, lanes / w};
}

double Renderer::packet_samples(const RenderConfig& c, const FrameResult& f) const {
  const int lanes = packet_width(c);
  const std::size_t pixels = std::size_t(c.width) * c.height;
  if (!lanes || f.samples_per_pixel.size() != pixels) return NAN;
  const auto [tw, th] = item_pixels(lanes);
  double sum = 0;
  for (int ty = 0; ty < c.height; ty += th)
    for (int tx = 0; tx < c.width; tx += tw) {
      std::uint32_t longest = 0;
      for (int y = ty; y < std::min(ty + th, c.height); ++y)
        for (int x = tx; x < std::min(tx + tw, c.width); ++x)
          longest = std::max(longest, f.samples_per_pixel[std::size_t(y) * c.width + x]);
      sum += double(lanes) * longest;
    }
  return sum;
}

scene::GroupSchedule Renderer::group_schedule(const RenderConfig& c) const {
  const auto [tw, th] = item_pixels(packet_width(c));
  const device::DeviceInfo& info = session_.info();
  scene::GroupSchedule s;
  s.group_width = tw * int(work_group[0]);
  s.group_height = th * int(work_group[1]);
  s.units = std::max(1u, info.compute_units);
  const bool pocl_cpu = info.type == device::DeviceType::Cpu && info.platform_name == "Portable Computing Language";
  s.dispatch = pocl_cpu ? scene::GroupDispatch::PoclChunks : scene::GroupDispatch::Single;
  return s;
}

std::string Renderer::build_options(const RenderConfig& c) const {
  std::string o = "-cl-fast-relaxed-math -D MODE_" + upper(to_string(c.mode));
  if (const int w = packet_width(c)) {
    o += " -D PACKET=" + std::to_string(w) + " -D TILE_W=" + std::to_string(tile_width(w));
    if (volume_path(c) == VolumePath::Pairs) o += " -D LAYOUT_PAIRS";
    if (tf_path(c) == TfPath::Segments)
      o += tf_segments(c).options;
    else if (packed_table(c))
      o += " -D TF_PACKED";
  } else if (volume_path(c) == VolumePath::Image) {
    o += " -D VOLUME_IMAGE";
  }
  if (c.sampling == Sampling::Nearest) o += " -D SAMPLE_NEAREST";
  if (source_.storage == volume::ValueType::UInt16) o += " -D VOXEL_USHORT";
  if (c.ert) o += " -D ERT";
  if (c.ess) o += " -D ESS -D BRICK=" + std::to_string(c.brick_size);
  if (c.shading && c.mode == Mode::Dvr) o += " -D SHADING";
  o += " -D TF_SIZE=" + std::to_string(table_entries(c));
  return o;
}

FrameResult Renderer::render(const RenderConfig& c, const RenderOptions& options) {
  validate(c);
  Level& lv = level(c.downsample);
  const volume::Volume& v = *lv.volume;
  const BrickGrid& grid = brick_grid(c.downsample, c.brick_size);
  visibility(c);
  const PartView* part = options.part;
  const std::array<std::uint32_t, 3> whole_dims = part ? part->whole_dims : v.dims;
  const Camera cam = make_camera(c, whole_dims, v.spacing);
  const std::size_t pixels = std::size_t(c.width) * c.height;
  cl::Context& ctx = session_.context();

  const int lanes = packet_width(c);
  const bool segments = tf_path(c) == TfPath::Segments, packed = packed_table(c);
  const std::string tf_key = util::hex64(util::fnv1a64(c.tf.to_json().dump() + "|" + std::to_string(c.step) +
                                                       (segments ? "|segments" : packed ? "|unorm16" : "")));
  if (tf_key != tf_key_) {
    if (segments) {
      const TfSegments& t = tf_segments(c);
      tf_floor_ = t.floor;
      // The kernel reads the by-value copy below; its tf argument must still be a buffer, and this one
      // holds the same numbers.
      tf_bytes_ = t.values.size() * sizeof(float);
      tf_buffer_ = upload(ctx, t.values.data(), tf_bytes_, "transfer-function segments");
      tf_values_.fill(0.0f);
      std::copy(t.values.begin(), t.values.end(), tf_values_.begin());
    } else {
      const TfTable t = kernel_tf_table(c.tf.kernel_table(table_entries(c), c.step), packed);
      tf_floor_ = t.floor;
      tf_bytes_ = t.bytes();
      tf_buffer_ = upload(ctx, t.data(), tf_bytes_, "transfer-function table");
    }
    tf_key_ = tf_key;
  }
  if (pixels != image_pixels_) {
    image_buffer_ = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, pixels * sizeof(cl_float4));
    image_pixels_ = pixels;
  }
  if (options.counters && pixels != counter_pixels_) {
    counter_buffer_ = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, pixels * sizeof(cl_uint4));
    counter_pixels_ = pixels;
  }
  if (!options.counters && counter_pixels_ == 0) {  // the argument must be a valid buffer
    counter_buffer_ = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, sizeof(cl_uint4));
    counter_pixels_ = 1;
  }
  // One flag per brick, cleared before each counting frame; a one-byte placeholder otherwise.
  const std::size_t touched_bricks = options.counters ? grid.count() : std::max<std::size_t>(touched_bricks_, 1);
  if (touched_bricks != touched_bricks_) {
    touched_buffer_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, touched_bricks);
    touched_bricks_ = touched_bricks;
  }
  if (options.counters) session_.queue().enqueueFillBuffer(touched_buffer_, cl_uchar(0), 0, touched_bricks);

  const double tan_y = cam.tan_half_fov_y, tan_x = tan_y * cam.aspect;
  const Vec3 right = {cam.right[0] * tan_x, cam.right[1] * tan_x, cam.right[2] * tan_x};
  const Vec3 up = {cam.up[0] * tan_y, cam.up[1] * tan_y, cam.up[2] * tan_y};
  const Vec3 inv_spacing = {1 / v.spacing[0], 1 / v.spacing[1], 1 / v.spacing[2]};
  const double mip_max = *std::max_element(grid.max.begin(), grid.max.end());
  const double largest_dim = std::max({whole_dims[0], whole_dims[1], whole_dims[2]});
  const KernelParams prm = {cl_float(cam.step_world(c.step)), cl_float(c.ert_threshold), cl_float(c.noise_threshold),
                            cl_float(c.iso_value), cl_float(c.los_scale * c.step / largest_dim), cl_float(mip_max),
                            cl_float(tf_floor_), 0.0f};

  std::string opts = build_options(c);
  if (options.counters) opts += " -D COUNTERS";
  if (part) opts += " -D SPLIT";
  const std::vector<std::string> packet_files = {"kernels/raycast_common.h", "kernels/raycast_packet_sample.h",
                                                 "kernels/raycast_packet.cl"};
  cl::Kernel kernel = lanes ? cl::Kernel(session_.program(packet_files, opts), "raycast_packet")
                            : cl::Kernel(session_.program({"kernels/raycast_common.h", "kernels/raycast.cl"}, opts),
                                         "raycast");
  int arg = 0;
  set_volume_arg(&kernel, arg++, lv, volume_path(c));
  kernel.setArg(arg++, cl_int4{{cl_int(v.dims[0]), cl_int(v.dims[1]), cl_int(v.dims[2]), 0}});
  kernel.setArg(arg++, lv.visible_buffer);
  kernel.setArg(arg++, cl_int4{{cl_int(grid.dims[0]), cl_int(grid.dims[1]), cl_int(grid.dims[2]), 0}});
  kernel.setArg(arg++, tf_buffer_);
  kernel.setArg(arg++, image_buffer_);
  kernel.setArg(arg++, cl_int(c.width));
  kernel.setArg(arg++, cl_int(c.height));
  kernel.setArg(arg++, f4(cam.world_to_voxel(cam.eye_world)));
  kernel.setArg(arg++, f4(cam.forward));
  kernel.setArg(arg++, f4(right));
  kernel.setArg(arg++, f4(up));
  kernel.setArg(arg++, f4(inv_spacing));
  kernel.setArg(arg++, sizeof(prm), &prm);
  kernel.setArg(arg++, counter_buffer_);
  kernel.setArg(arg++, touched_buffer_);
  if (lanes) {  // the segments' numbers by value (zeros on the table path)
    kernel.setArg(arg++, sizeof(cl_float16), &tf_values_[0]);
    kernel.setArg(arg++, sizeof(cl_float16), &tf_values_[16]);
  }
  if (part) {
    const auto& [w, o, lo, hi] = *part;
    kernel.setArg(arg++, cl_int4{{cl_int(o[0]), cl_int(o[1]), cl_int(o[2]), 0}});
    kernel.setArg(arg++, cl_int4{{cl_int(w[0]), cl_int(w[1]), cl_int(w[2]), 0}});
    kernel.setArg(arg++, cl_float4{{lo[0], lo[1], lo[2], 0.0f}});
    kernel.setArg(arg++, cl_float4{{hi[0], hi[1], hi[2], 0.0f}});
  }

  // Work-items cover 1x1 pixels (scalar) or 4 x lanes/4 (packet); the grid is rounded up to work-groups.
  const auto [item_w, item_h] = item_pixels(lanes);
  const std::size_t tile_w = std::size_t(item_w), tile_h = std::size_t(item_h);
  const std::size_t items_x = (std::size_t(c.width) + tile_w - 1) / tile_w, items_y = (std::size_t(c.height) + tile_h - 1) / tile_h;
  const std::size_t gx = (items_x + work_group[0] - 1) / work_group[0] * work_group[0];
  const std::size_t gy = (items_y + work_group[1] - 1) / work_group[1] * work_group[1];
  cl::Event event;
  cl::CommandQueue& q = session_.queue();
  q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(gx, gy), cl::NDRange(work_group[0], work_group[1]),
                         nullptr, &event);
  event.wait();

  FrameResult r;
  r.kernel_ms = session_.profiling() ? device::event_seconds(event) * 1e3 : 0.0;
  r.image = Image(c.width, c.height);
  q.enqueueReadBuffer(image_buffer_, CL_TRUE, 0, pixels * sizeof(cl_float4), r.image.rgba.data());
  r.invalid_reason = r.image.invalid_reason();
  r.valid = r.invalid_reason.empty();
  if (options.counters) {
    std::vector<cl_uint4> host(pixels);
    q.enqueueReadBuffer(counter_buffer_, CL_TRUE, 0, pixels * sizeof(cl_uint4), host.data());
    FrameCounters fc;
    r.samples_per_pixel.resize(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
      const cl_uint4& h = host[i];
      r.samples_per_pixel[i] = h.s[0];
      fc.rays += h.s[0] > 0 || h.s[3] > 0;
      fc.samples += h.s[0];
      fc.rays_terminated_early += h.s[1];
      fc.bricks_skipped += h.s[2];
      fc.bricks_visited += h.s[3];
    }
    if (c.ess) {
      std::vector<std::uint8_t> touched(grid.count());
      q.enqueueReadBuffer(touched_buffer_, CL_TRUE, 0, touched.size(), touched.data());
      fc.working_set_bytes = scene::working_set_bytes(grid, touched, int(volume::storage_bytes_per_voxel(v.storage)));
    }
    r.counters = fc;
  }
  return r;
}

MemoryUse Renderer::memory() const {
  MemoryUse m;
  for (const auto& [factor, lv] : levels_) {
    m.volume += lv->plain_bytes + lv->pairs_bytes + lv->image_bytes;
    m.bricks += lv->visible.size() * sizeof(cl_int);
  }
  m.image = image_pixels_ * sizeof(cl_float4);
  m.transfer_function = tf_bytes_;
  m.counters = counter_pixels_ * sizeof(cl_uint4) + touched_bricks_;
  return m;
}

}  // namespace volperf::render
