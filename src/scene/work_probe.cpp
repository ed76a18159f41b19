#include "scene/work_probe.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "scene/camera.hpp"

namespace volperf::scene {
namespace {

using Clock = std::chrono::steady_clock;

double micros_since(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

}  // namespace

WorkProbe::WorkProbe(const volume::Volume& v, const BrickGrid& grid, int resolution)
    : dims_(v.dims), spacing_(v.spacing), grid_(grid), resolution_(std::max(1, resolution)), camera_dims_(v.dims) {
  // The histograms on the grid's bricks (the grid itself is the caller's, so its ranges are not built again).
  own_ = summarize_bricks(v, grid.brick_size, true, false);
  histograms_ = &own_.histograms;
  brick_voxels_ = &own_.voxels;
}

WorkProbe::WorkProbe(const BrickSummary& summary, int resolution)
    : dims_(summary.dims), spacing_(summary.spacing), grid_(summary.grid), resolution_(std::max(1, resolution)),
      camera_dims_(summary.dims), histograms_(&summary.histograms), brick_voxels_(&summary.voxels) {}

void WorkProbe::place(const std::array<std::uint32_t, 3>& whole_dims, const std::array<std::uint32_t, 3>& offset) {
  camera_dims_ = whole_dims;
  offset_ = offset;
}

std::array<int, 2> WorkProbe::probe_size(int width, int height) const {
  if (width >= height) return {resolution_, std::max(1, int(std::lround(double(resolution_) * height / width)))};
  return {std::max(1, int(std::lround(double(resolution_) * width / height))), resolution_};
}

// Expected opacity of one sample per brick: the brick's value histogram weighted by the opacity-corrected
// table the kernel reads (entries below the noise threshold count as empty, as in the kernel).
void WorkProbe::prepare(const RenderConfig& c) {
  // Compared by value: hashing the function's JSON every frame would cost more than the whole pre-pass.
  if (tf_updates_ > 0 && c.tf == tf_ && c.step == tf_step_ && c.noise_threshold == tf_noise_) return;
  const auto start = Clock::now();
  constexpr int size = kernel_table_size;
  const std::vector<float> table = c.tf.kernel_table(size, c.step);
  std::array<double, brick_histogram_bins> bin_alpha{}, bin_shown{};
  std::array<int, brick_histogram_bins> bin_entries{};
  for (int i = 0; i < size; ++i) {
    const double value = double(i) / (size - 1);
    const int bin = std::min(brick_histogram_bins - 1, int(value * brick_histogram_bins));
    const double a = value >= c.noise_threshold ? table[4 * i + 3] : 0.0;
    bin_alpha[bin] += a;
    bin_shown[bin] += a > 0 ? 1.0 : 0.0;
    ++bin_entries[bin];
  }
  for (int k = 0; k < brick_histogram_bins; ++k) {
    bin_alpha[k] /= std::max(1, bin_entries[k]);
    bin_shown[k] /= std::max(1, bin_entries[k]);
  }
  brick_alpha_.assign(grid_.count(), 0.0f);
  brick_log_transmittance_.assign(grid_.count(), 0.0);
  brick_shown_.assign(grid_.count(), 0.0);
  for (std::size_t b = 0; b < grid_.count(); ++b) {
    const std::uint32_t voxels = (*brick_voxels_)[b];
    if (!voxels) continue;
    double sum = 0, shown = 0;
    const std::uint16_t* h = &(*histograms_)[b * brick_histogram_bins];
    for (int k = 0; k < brick_histogram_bins; ++k) {
      sum += h[k] * bin_alpha[k];
      shown += h[k] * bin_shown[k];
    }
    brick_shown_[b] = shown / voxels;
    const double a = std::clamp(sum / voxels, 0.0, 1.0 - 1e-9);
    brick_alpha_[b] = float(a);
    brick_log_transmittance_[b] = std::log1p(-a);
  }
  tf_ = c.tf;
  tf_step_ = c.step;
  tf_noise_ = c.noise_threshold;
  tf_us_ = micros_since(start);
  ++tf_updates_;
}

namespace {

// One probe ray in voxel coordinates: t is world length, inv = 1 / direction per axis (huge, not infinite,
// for an axis-parallel ray, so every product below stays finite).
struct ProbeRay {
  double origin[3], dir[3], inv[3];
};

// Entry and exit of the box [lo, lo + dims - 1] (slab test); false when the ray misses it.
bool enter_box(const ProbeRay& r, const std::array<std::uint32_t, 3>& dims, double& t0, double& t1,
               const double lo[3] = nullptr) {
  t0 = 0;
  t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    const double low = lo ? lo[a] : 0.0;
    double near = (low - r.origin[a]) * r.inv[a], far = (low + dims[a] - 1.0 - r.origin[a]) * r.inv[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  return t0 <= t1;
}

// What one probe ray found.
struct RayTrace {
  bool hit = false;
  double entry = 0, exit = 0;  // world t of the first visible brick's entry and the last one's exit
  double visible_length = 0, entry_samples = 0, samples = 0, composited = 0, sample_depth = 0;
  std::uint32_t steps = 0, skipped = 0;  // bricks crossed (and invisible ones) up to the ERT stop
};

struct TraceInputs {
  const BrickGrid& grid;
  const std::vector<std::uint8_t>& visible;
  const std::vector<double>& log_transmittance;
  const std::vector<double>& shown;
  double dt, log_stop;
  bool ert;
  std::vector<std::uint8_t>* touched;
  bool placed;  // a part of a larger volume (WorkProbe::place)
};

// Walks the brick grid along one ray from its box entry, like the kernel's DDA (bricks of B voxels).
// `sample_at_entry`: the ray's first sample lies on t0 (the whole box's entry), else the whole ray's
// sample positions fall anywhere in the entry brick.
RayTrace trace_ray(const ProbeRay& r, double t0, double t1, const TraceInputs& in, std::uint64_t& steps_total,
                   bool sample_at_entry = true) {
  RayTrace out;
  const BrickGrid& g = in.grid;
  const double B = g.brick_size;
  int b[3], step[3];
  double t_next[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const double hi = g.volume_dims[a] - 1.0;
    const double p = std::clamp(r.origin[a] + t0 * r.dir[a], 0.0, hi);
    b[a] = std::clamp(int(p * (1.0 / B)), 0, int(g.dims[a]) - 1);
    const bool up = r.inv[a] > 0;
    step[a] = up ? 1 : -1;
    t_next[a] = ((b[a] + (up ? 1 : 0)) * B - r.origin[a]) * r.inv[a];
    t_delta[a] = B * std::abs(r.inv[a]);
  }
  double t = t0, log_t = 0;
  bool stopped = false;
  while (true) {
    const int axis = t_next[0] <= t_next[1] && t_next[0] <= t_next[2] ? 0 : (t_next[1] <= t_next[2] ? 1 : 2);
    const double t_out = std::min(t_next[axis], t1);
    ++steps_total;
    const std::size_t i = g.index(std::uint32_t(b[0]), std::uint32_t(b[1]), std::uint32_t(b[2]));
    if (!stopped) {
      ++out.steps;
      out.skipped += !in.visible[i];
    }
    const double length = std::max(0.0, t_out - t);
    if (in.visible[i] && length > 0) {
      if (!out.hit) out.entry = t;
      out.hit = true;
      out.exit = t_out;
      out.visible_length += length;
      if (!stopped) {
        // The kernel's first sample sits on the box entry itself, so a visible entry brick takes
        // ceil(length / dt) samples: length / dt + 1/2 on average over the sample phase.
        const double entry = t == t0 && sample_at_entry ? 0.5 : 0.0;
        out.entry_samples += entry;
        const double n = length / in.dt + entry;
        // Transmittance in log form: one multiply-add per brick instead of a pow.
        const double lt = in.log_transmittance[i], after = log_t + n * lt;
        // A ray stops on the first sample that reaches the threshold: a whole number of samples. n is an
        // average over the sample phase and need not be whole, so the ray stops when the threshold is
        // reached within the brick, even where that sample is the brick's last (taken == n): going on would
        // start the next brick below the threshold.
        const bool stop = in.ert && lt < 0 && after <= in.log_stop;
        const double taken = stop ? std::min(n, std::ceil((in.log_stop - log_t) / lt - 1e-9)) : n;
        out.samples += taken;
        out.composited += taken * in.shown[i];
        out.sample_depth += taken * (t + 0.5 * taken * in.dt);
        if (in.touched) (*in.touched)[i] = 1;
        stopped = stop;
        log_t = after;
      }
    }
    if (t_out >= t1) break;
    b[axis] += step[axis];
    if (b[axis] < 0 || b[axis] >= int(g.dims[axis])) break;
    t = t_out;
    t_next[axis] += t_delta[axis];
  }
  return out;
}

}  // namespace

ProbeTotals WorkProbe::trace(const RenderConfig& c, const std::vector<std::uint8_t>& visible,
                             std::vector<std::uint8_t>* touched, std::vector<double>* ray_samples) {
  prepare(c);
  if (touched) touched->assign(grid_.count(), 0);
  ProbeTotals out;
  const auto [pw, ph] = probe_size(c.width, c.height);
  if (ray_samples) ray_samples->assign(std::size_t(pw) * std::size_t(ph), 0.0);
  RenderConfig probe = c;
  probe.width = pw;
  probe.height = ph;
  const Camera cam = make_camera(probe, camera_dims_, spacing_);
  out.dt = cam.step_world(c.step);
  out.tan_half_fov_y = cam.tan_half_fov_y;
  double half_diagonal = 0, eye_distance = 0;
  for (int a = 0; a < 3; ++a) {
    const double h = 0.5 * (camera_dims_[a] - 1.0) * spacing_[a];
    half_diagonal += h * h;
    eye_distance += cam.eye_world[a] * cam.eye_world[a];
  }
  out.far = std::sqrt(eye_distance) + std::sqrt(half_diagonal);

  const TraceInputs in{grid_, visible, brick_log_transmittance_, brick_shown_, out.dt,
                       std::log(std::max(1e-12, 1.0 - c.ert_threshold)), c.ert && c.mode == Mode::Dvr, touched,
                       camera_dims_ != dims_ || offset_ != std::array<std::uint32_t, 3>{0, 0, 0}};
  Vec3 eye = cam.world_to_voxel(cam.eye_world);
  // A part's voxel coordinates start at its first voxel; the whole box lies at -offset in them.
  const double whole_lo[3] = {-double(offset_[0]), -double(offset_[1]), -double(offset_[2])};
  for (int a = 0; a < 3; ++a) eye[a] -= offset_[a];
  const double tan_x = cam.tan_half_fov_y * cam.aspect, tan_y = cam.tan_half_fov_y;
  const double inv_spacing[3] = {1 / spacing_[0], 1 / spacing_[1], 1 / spacing_[2]};
  ProbeRay ray{{eye[0], eye[1], eye[2]}, {}, {}};
  for (int j = 0; j < ph; ++j)
    for (int i = 0; i < pw; ++i) {
      ++out.rays;
      // Pixel centres as in Camera::pixel_direction, inlined: this loop is the whole cost of the pre-pass.
      const double u = (2.0 * (i + 0.5) / pw - 1.0) * tan_x, v = (1.0 - 2.0 * (j + 0.5) / ph) * tan_y;
      double d[3], norm = 0;
      for (int a = 0; a < 3; ++a) {
        d[a] = cam.forward[a] + u * cam.right[a] + v * cam.up[a];
        norm += d[a] * d[a];
      }
      const double inv_norm = 1.0 / std::sqrt(norm);
      for (int a = 0; a < 3; ++a) {
        const double dv = d[a] * inv_norm * inv_spacing[a];
        ray.dir[a] = dv;
        ray.inv[a] = std::abs(dv) < 1e-20 ? std::copysign(1e20, dv) : 1.0 / dv;
      }
      double t0 = 0, t1 = 0;
      if (!enter_box(ray, dims_, t0, t1)) continue;
      ++out.box_hits;
      bool sample_at_entry = true;
      if (in.placed) {
        double w0 = 0, w1 = 0;
        enter_box(ray, camera_dims_, w0, w1, whole_lo);
        sample_at_entry = std::abs(w0 - t0) <= 1e-9 * std::max(1.0, w0);
      }
      const RayTrace rt = trace_ray(ray, t0, t1, in, out.brick_steps, sample_at_entry);
      out.bricks_visited += rt.steps;
      out.bricks_skipped += rt.skipped;
      if (!rt.hit) continue;
      ++out.hits;
      out.entry_exit += 0.5 * (rt.entry + rt.exit);
      out.thickness += rt.exit - rt.entry;
      out.visible_length += rt.visible_length;
      out.entry_samples += rt.entry_samples;
      out.samples += rt.samples;
      if (ray_samples) (*ray_samples)[std::size_t(j) * std::size_t(pw) + std::size_t(i)] = rt.samples;
      out.composited += rt.composited;
      out.sample_depth += rt.sample_depth;
      for (int a = 0; a < 3; ++a) out.samples_along[std::size_t(a)] += rt.samples * std::abs(d[a]) * inv_norm;
    }
  return out;
}

}  // namespace volperf::scene
