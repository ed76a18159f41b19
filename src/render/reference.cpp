#include "render/reference.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <tuple>

#include "scene/camera.hpp"

namespace volperf::render {
namespace {

struct Sampler {
  const volume::Volume& v;
  Sampling mode;

  double voxel(long x, long y, long z) const { return v.normalized(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)); }

  // Value at p in voxel coordinates (inside the box [0, dims - 1]).
  double operator()(const Vec3& p) const {
    if (mode == Sampling::Nearest) {
      long i[3];
      for (int a = 0; a < 3; ++a) i[a] = std::clamp(long(std::floor(p[a] + 0.5)), 0L, long(v.dims[a]) - 1);
      return voxel(i[0], i[1], i[2]);
    }
    long i[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      i[a] = std::clamp(long(std::floor(p[a])), 0L, long(v.dims[a]) - 2);
      f[a] = p[a] - double(i[a]);
    }
    double value = 0;
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
          value += w * voxel(i[0] + dx, i[1] + dy, i[2] + dz);
        }
    return value;
  }

  // Central differences one voxel apart, clamped to the box, in world units.
  Vec3 gradient(const Vec3& p) const {
    Vec3 g;
    for (int a = 0; a < 3; ++a) {
      Vec3 hi = p, lo = p;
      hi[a] = std::min(p[a] + 1.0, v.dims[a] - 1.0);
      lo[a] = std::max(p[a] - 1.0, 0.0);
      g[a] = 0.5 * ((*this)(hi) - (*this)(lo)) / v.spacing[a];
    }
    return g;
  }
};

// Blinn-Phong with a headlight, two-sided; the constants are the kernel's. Returns the factor for the
// surface colour (ambient 0.15 + diffuse 0.7) and the specular term (0.25, exponent 32).
std::pair<double, double> blinn_phong(const Vec3& grad, const Vec3& ray_dir) {
  const double len = std::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
  if (!(len > 1e-6)) return {1.0, 0.0};
  double n_dot_l = 0;
  for (int a = 0; a < 3; ++a) n_dot_l += (-grad[a] / len) * (-ray_dir[a]);
  n_dot_l = std::fabs(n_dot_l);  // two-sided: the normal is turned towards the viewer
  // The light is at the eye, so the half vector is the view direction itself.
  return {0.15 + 0.7 * n_dot_l, 0.25 * std::pow(n_dot_l, 32)};
}

std::array<double, 4> cast(const Sampler& sample, const RenderConfig& c, const Camera& cam, int px, int py,
                           double largest_dim) {
  const Ray ray = cam.ray(px, py);
  const Vec3 dir_world = cam.pixel_direction(px, py);
  double t_enter, t_exit;
  if (!intersect_box(ray, cam.dims, t_enter, t_exit)) return {0, 0, 0, 0};
  const double dt = cam.step_world(c.step);
  const long kmax = long(std::floor((t_exit - t_enter) / dt));
  auto position = [&](double t) {
    return Vec3{ray.origin[0] + t * ray.direction[0], ray.origin[1] + t * ray.direction[1],
                ray.origin[2] + t * ray.direction[2]};
  };

  double r = 0, g = 0, b = 0, alpha = 0;  // DVR accumulation, premultiplied (eq. 2.8 / 2.9)
  double vmax = 0, sum = 0, prev = 0;
  for (long k = 0; k <= kmax; ++k) {
    const double t = t_enter + k * dt;
    const Vec3 p = position(t);
    const double s = sample(p);
    switch (c.mode) {
      case Mode::Dvr: {
        if (s < c.noise_threshold) break;
        const scene::Rgba tf = c.tf.evaluate(s);
        const double a = 1.0 - std::pow(1.0 - tf.a, c.step);  // opacity corrected for the step length
        double lit = 1, specular = 0;
        if (c.shading && a > 0) std::tie(lit, specular) = blinn_phong(sample.gradient(p), dir_world);
        const double w = (1.0 - alpha) * a;
        r += w * (tf.r * lit + specular);
        g += w * (tf.g * lit + specular);
        b += w * (tf.b * lit + specular);
        alpha += w;
        break;
      }
      case Mode::Mip:
        if (s >= c.noise_threshold) vmax = std::max(vmax, s);
        break;
      case Mode::Los:
        if (s >= c.noise_threshold) sum += s;
        break;
      case Mode::Iso:
        if (k > 0 && (prev - c.iso_value) * (s - c.iso_value) < 0) {
          const double t_hit = t - dt + dt * (c.iso_value - prev) / (s - prev);
          const auto [lit, specular] = blinn_phong(sample.gradient(position(t_hit)), dir_world);
          return {0.9 * lit + specular, 0.85 * lit + specular, 0.75 * lit + specular, 1};  // iso surface colour
        }
        prev = s;
        break;
    }
  }
  switch (c.mode) {
    case Mode::Dvr: return {r, g, b, alpha};
    case Mode::Mip: return {vmax, vmax, vmax, 1};
    case Mode::Los: {
      const double grey = std::min(c.los_scale * c.step / largest_dim * sum, 1.0);
      return {grey, grey, grey, 1};
    }
    default: return {0, 0, 0, 0};
  }
}

}  // namespace

Image render_reference(const volume::Volume& volume, const RenderConfig& c, unsigned threads) {
  validate(c);
  const Camera cam = make_camera(c, volume.dims, volume.spacing);
  const Sampler sample{volume, c.sampling};
  const double largest_dim = std::max({volume.dims[0], volume.dims[1], volume.dims[2]});
  Image image(c.width, c.height);
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, unsigned(c.height));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int y = int(t); y < c.height; y += int(threads))
        for (int x = 0; x < c.width; ++x) {
          const auto rgba = cast(sample, c, cam, x, y, largest_dim);
          for (int ch = 0; ch < 4; ++ch) image.pixel(x, y)[ch] = float(rgba[ch]);
        }
    });
  for (auto& th : pool) th.join();
  return image;
}

}  // namespace volperf::render
