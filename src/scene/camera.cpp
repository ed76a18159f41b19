#include "scene/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace volperf::scene {
namespace {

Vec3 rotate_x(const Vec3& v, double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return {v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
}

Vec3 rotate_y(const Vec3& v, double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return {c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]};
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

Camera make_camera(const RenderConfig& c, std::array<std::uint32_t, 3> dims, Vec3 spacing) {
  Camera cam;
  cam.dims = dims;
  cam.spacing = spacing;
  cam.width = c.width;
  cam.height = c.height;
  cam.aspect = double(c.width) / c.height;
  cam.tan_half_fov_y = std::tan(c.fov_y_deg * std::numbers::pi / 360.0);
  double half_extent = 0;
  for (int a = 0; a < 3; ++a) half_extent = std::max(half_extent, 0.5 * (dims[a] - 1.0) * spacing[a]);
  const double rx = c.rotate_x_deg * std::numbers::pi / 180, ry = c.rotate_y_deg * std::numbers::pi / 180;
  auto orbit = [&](const Vec3& v) { return rotate_y(rotate_x(v, rx), ry); };
  cam.eye_world = orbit({0, 0, c.distance * half_extent});
  cam.forward = orbit({0, 0, -1});
  cam.right = orbit({1, 0, 0});
  cam.up = orbit({0, 1, 0});
  return cam;
}

Vec3 Camera::world_to_voxel(const Vec3& w) const {
  Vec3 v;
  for (int a = 0; a < 3; ++a) v[a] = w[a] / spacing[a] + 0.5 * (dims[a] - 1.0);
  return v;
}

Vec3 Camera::voxel_to_world(const Vec3& v) const {
  Vec3 w;
  for (int a = 0; a < 3; ++a) w[a] = (v[a] - 0.5 * (dims[a] - 1.0)) * spacing[a];
  return w;
}

Vec3 Camera::pixel_direction(double i, double j) const {
  const double u = (2.0 * (i + 0.5) / width - 1.0) * tan_half_fov_y * aspect;
  const double v = (1.0 - 2.0 * (j + 0.5) / height) * tan_half_fov_y;
  Vec3 d;
  for (int a = 0; a < 3; ++a) d[a] = forward[a] + u * right[a] + v * up[a];
  const double n = std::sqrt(dot(d, d));
  for (double& x : d) x /= n;
  return d;
}

Ray Camera::ray(int i, int j) const {
  const Vec3 d = pixel_direction(i, j);
  Ray r;
  r.origin = world_to_voxel(eye_world);
  for (int a = 0; a < 3; ++a) r.direction[a] = d[a] / spacing[a];
  return r;
}

Vec3 Camera::project(const Vec3& w) const {
  const Vec3 rel = {w[0] - eye_world[0], w[1] - eye_world[1], w[2] - eye_world[2]};
  const double z = dot(rel, forward);
  const double u = dot(rel, right) / z / (tan_half_fov_y * aspect);
  const double v = dot(rel, up) / z / tan_half_fov_y;
  return {(u + 1.0) * 0.5 * width, (1.0 - v) * 0.5 * height, z};
}

double Camera::step_world(double step_voxels) const {
  return step_voxels * std::min({spacing[0], spacing[1], spacing[2]});
}

bool intersect_box(const Ray& r, const std::array<std::uint32_t, 3>& dims, double& t_enter, double& t_exit) {
  t_enter = 0;
  t_exit = INFINITY;
  for (int a = 0; a < 3; ++a) {
    const double hi = dims[a] - 1.0;
    if (r.direction[a] == 0) {
      if (r.origin[a] < 0 || r.origin[a] > hi) return false;
      continue;
    }
    double t0 = (0 - r.origin[a]) / r.direction[a], t1 = (hi - r.origin[a]) / r.direction[a];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  return t_enter <= t_exit;
}

}  // namespace volperf::scene
