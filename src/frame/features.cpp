#include "frame/features.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "render/camera.hpp"

namespace volperf::frame {

const std::array<std::string, feature_count>& feature_names() {
  static const std::array<std::string, feature_count> names = {
      "rot_x",     "rot_y",    "depth",      "footprint",   "alpha",           "thickness",
      "visible_fraction", "distance", "megapixels", "est_samples", "est_samples_ert", "est_brick_steps",
      "est_composited", "est_sample_spread"};
  return names;
}

int feature_index(const std::string& name) {
  const auto& n = feature_names();
  const auto it = std::find(n.begin(), n.end(), name);
  return it == n.end() ? -1 : int(it - n.begin());
}

namespace {

using Clock = std::chrono::steady_clock;

double micros_since(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

// What one pre-pass ray found in the visible bricks.
struct RayTrace {
  bool hit = false;
  double entry = 0, exit = 0;  // world t of the first visible brick's entry and the last one's exit
  double visible_length = 0;   // world length inside visible bricks
  double samples_ert = 0;      // samples until the estimated opacity reaches the ERT threshold
  double composited = 0;       // of those, the expected number with opacity > 0
  double sample_depth = 0;     // sum over those samples of their t (world)
  std::uint32_t steps = 0;     // bricks crossed up to that point (the kernel's DDA work)
};

}  // namespace

FeatureProbe::FeatureProbe(const volume::Volume& v, const render::BrickGrid& grid, int resolution)
    : volume_(v), grid_(grid), resolution_(std::max(1, resolution)) {
  histograms_.assign(grid.count() * brick_histogram_bins, 0);
  brick_voxels_.assign(grid.count(), 0);
  const std::uint32_t B = grid.brick_size;
  const double bins_per_unit = brick_histogram_bins * (1.0 - 1e-9);
  for (std::uint32_t z = 0; z < v.dims[2]; ++z)
    for (std::uint32_t y = 0; y < v.dims[1]; ++y)
      for (std::uint32_t x = 0; x < v.dims[0]; ++x) {
        const std::size_t b = grid.index(std::min(x / B, grid.dims[0] - 1), std::min(y / B, grid.dims[1] - 1),
                                         std::min(z / B, grid.dims[2] - 1));
        const int bin = int(v.normalized(x, y, z) * bins_per_unit);
        ++histograms_[b * brick_histogram_bins + bin];
        ++brick_voxels_[b];
      }
}

std::array<int, 2> FeatureProbe::probe_size(int width, int height) const {
  if (width >= height) return {resolution_, std::max(1, int(std::lround(double(resolution_) * height / width)))};
  return {std::max(1, int(std::lround(double(resolution_) * width / height))), resolution_};
}

// Expected opacity of one sample per brick: the brick's value histogram weighted by the opacity-corrected
// table the kernel reads (entries below the noise threshold count as empty, as in the kernel).
void FeatureProbe::update_opacity(const render::RenderConfig& c) {
  // Compared by value: hashing the function's JSON every frame would cost more than the whole pre-pass.
  if (tf_updates_ > 0 && c.tf == tf_ && c.step == tf_step_ && c.noise_threshold == tf_noise_) return;
  const auto start = Clock::now();
  constexpr int size = render::kernel_table_size;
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
    if (!brick_voxels_[b]) continue;
    double sum = 0, shown = 0;
    const std::uint32_t* h = &histograms_[b * brick_histogram_bins];
    for (int k = 0; k < brick_histogram_bins; ++k) {
      sum += h[k] * bin_alpha[k];
      shown += h[k] * bin_shown[k];
    }
    brick_shown_[b] = shown / brick_voxels_[b];
    const double a = std::clamp(sum / brick_voxels_[b], 0.0, 1.0 - 1e-9);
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

// Entry and exit of the box [0, dims - 1] (slab test); false when the ray misses it.
bool enter_box(const ProbeRay& r, const std::array<std::uint32_t, 3>& dims, double& t0, double& t1) {
  t0 = 0;
  t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    double near = -r.origin[a] * r.inv[a], far = (dims[a] - 1.0 - r.origin[a]) * r.inv[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  return t0 <= t1;
}

// Walks the brick grid along one ray from its box entry, like the kernel's DDA (bricks of B voxels).
RayTrace trace(const ProbeRay& r, double t0, double t1, const render::BrickGrid& g,
               const std::vector<std::uint8_t>& visible, const std::vector<double>& log_transmittance,
               const std::vector<double>& shown, double dt,
               double log_stop, bool ert, std::uint64_t& steps_total) {
  RayTrace out;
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
    if (!stopped) ++out.steps;
    const std::size_t i = g.index(std::uint32_t(b[0]), std::uint32_t(b[1]), std::uint32_t(b[2]));
    const double length = std::max(0.0, t_out - t);
    if (visible[i] && length > 0) {
      if (!out.hit) out.entry = t;
      out.hit = true;
      out.exit = t_out;
      out.visible_length += length;
      if (!stopped) {
        // Transmittance in log form: one multiply-add per brick instead of a pow.
        const double n = length / dt, lt = log_transmittance[i], after = log_t + n * lt;
        const double taken = ert && lt < 0 && after <= log_stop ? (log_stop - log_t) / lt : n;
        out.samples_ert += taken;
        out.composited += taken * shown[i];
        out.sample_depth += taken * (t + 0.5 * taken * dt);
        stopped = taken < n;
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

ProbeResult FeatureProbe::compute(const render::RenderConfig& c, const std::vector<std::uint8_t>& visible) {
  update_opacity(c);
  const auto start = Clock::now();
  ProbeResult result;
  const auto [pw, ph] = probe_size(c.width, c.height);
  render::RenderConfig probe = c;
  probe.width = pw;
  probe.height = ph;
  const render::Camera cam = render::make_camera(probe, volume_.dims, volume_.spacing);
  const double dt = cam.step_world(c.step);
  // Far plane: the eye's distance to the centre plus the box's half-diagonal (world units).
  double half_diagonal = 0, eye_distance = 0;
  for (int a = 0; a < 3; ++a) {
    const double h = 0.5 * (volume_.dims[a] - 1.0) * volume_.spacing[a];
    half_diagonal += h * h;
    eye_distance += cam.eye_world[a] * cam.eye_world[a];
  }
  const double far = std::sqrt(eye_distance) + std::sqrt(half_diagonal);

  const double log_stop = std::log(std::max(1e-12, 1.0 - c.ert_threshold));
  const bool ert = c.ert && c.mode == render::Mode::Dvr;
  const render::Vec3 eye = cam.world_to_voxel(cam.eye_world);
  const double tan_x = cam.tan_half_fov_y * cam.aspect, tan_y = cam.tan_half_fov_y;
  const double inv_spacing[3] = {1 / volume_.spacing[0], 1 / volume_.spacing[1], 1 / volume_.spacing[2]};
  std::uint64_t hits = 0;
  double depth = 0, thickness = 0, length = 0, samples_ert = 0, composited = 0, sample_depth = 0, ray_steps = 0;
  ProbeRay ray{{eye[0], eye[1], eye[2]}, {}, {}};
  for (int j = 0; j < ph; ++j)
    for (int i = 0; i < pw; ++i) {
      ++result.work.rays;
      // Pixel centres as in Camera::pixel_direction, inlined: this loop is the whole cost of prediction.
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
      if (!enter_box(ray, volume_.dims, t0, t1)) continue;
      const RayTrace rt = trace(ray, t0, t1, grid_, visible, brick_log_transmittance_, brick_shown_, dt, log_stop, ert,
                                result.work.brick_steps);
      ray_steps += rt.steps;
      if (!rt.hit) continue;
      ++hits;
      depth += 0.5 * (rt.entry + rt.exit) / far;
      thickness += (rt.exit - rt.entry) / far;
      length += rt.visible_length;
      samples_ert += rt.samples_ert;
      composited += rt.composited;
      sample_depth += rt.sample_depth;
    }
  // Each probe ray stands for (width x height) / rays pixels of the frame.
  const double rays = double(result.work.rays), pixels = double(c.width) * c.height, per_ray = pixels / rays;
  std::size_t shown = 0;
  for (auto v : visible) shown += v;
  FeatureVector& f = result.features;
  f[RotX] = c.rotate_x_deg;
  f[RotY] = c.rotate_y_deg;
  f[Depth] = hits ? depth / double(hits) : 0;
  f[Footprint] = double(hits) / rays;
  f[Alpha] = c.tf.average_alpha();
  f[Thickness] = hits ? thickness / double(hits) : 0;
  f[VisibleFraction] = visible.empty() ? 0 : double(shown) / double(visible.size());
  f[Distance] = c.distance;
  f[Megapixels] = pixels / 1e6;
  f[EstSamples] = length / dt * per_ray / 1e6;
  f[EstSamplesErt] = samples_ert * per_ray / 1e6;
  f[EstBrickSteps] = ray_steps * per_ray / 1e6;
  f[EstComposited] = composited * per_ray / 1e6;
  // One pixel of the frame spans t x 2 tan(fov / 2) / height world units at distance t.
  const double voxel = std::min({volume_.spacing[0], volume_.spacing[1], volume_.spacing[2]});
  f[EstSampleSpread] = sample_depth * (2 * cam.tan_half_fov_y / c.height) / voxel * per_ray / 1e6;
  result.us = micros_since(start);
  return result;
}

}  // namespace volperf::frame
