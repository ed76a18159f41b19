#pragma once
// Camera conventions shared by the kernel's host side and the CPU reference.
//
// World space: the volume's centre is the origin, axes are the volume's x, y, z, lengths in spacing
// units: world = (voxel - (dims - 1) / 2) * spacing. Voxel centres sit at integer voxel coordinates and
// the rendered box is [0, dims - 1] per axis (samples interpolate between voxel centres).
// Before rotation the eye is on +z at `distance` largest half-extents from the centre, looking at the
// centre with +y up and +x to the right. The orbit rotates the eye about the centre: first about x by
// rotate_x_deg, then about y by rotate_y_deg (right-handed, positive = counter-clockwise seen from +axis).
// Image row 0 is the top; pixel centres are at (i + 0.5, j + 0.5).
#include <array>
#include <cstdint>

#include "scene/config.hpp"

namespace volperf::scene {

using Vec3 = std::array<double, 3>;

struct Ray {
  Vec3 origin;     // voxel coordinates
  Vec3 direction;  // voxel coordinates per unit of world length (world direction is unit length)
};

struct Camera {
  Vec3 eye_world, forward, right, up;  // world; forward/right/up orthonormal
  double tan_half_fov_y = 1, aspect = 1;
  int width = 1, height = 1;
  std::array<std::uint32_t, 3> dims{1, 1, 1};
  Vec3 spacing{1, 1, 1};

  Vec3 world_to_voxel(const Vec3& w) const;
  Vec3 voxel_to_world(const Vec3& v) const;
  // World-space unit direction through the centre of pixel (i, j).
  Vec3 pixel_direction(double i, double j) const;
  Ray ray(int i, int j) const;
  // Pixel coordinates (continuous, pixel centres at +0.5) where a world point projects; z = depth along
  // forward (negative when behind the eye).
  Vec3 project(const Vec3& world) const;
  // World length of one step of `step_voxels` voxels (voxel edge = the smallest spacing).
  double step_world(double step_voxels) const;
};

Camera make_camera(const RenderConfig& config, std::array<std::uint32_t, 3> dims, Vec3 spacing);

// Entry and exit of a ray with the box [0, dims - 1]; t in world units, t_enter >= 0 (the eye may be
// inside). Returns false when the ray misses.
bool intersect_box(const Ray& ray, const std::array<std::uint32_t, 3>& dims, double& t_enter, double& t_exit);

}  // namespace volperf::scene
