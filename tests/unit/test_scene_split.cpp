// The sort-last split's geometry (scene/split.hpp): the parts tile the volume's sample box exactly, share
// only their planes, hold their ghost layer, and come in an order that is front to back for every ray.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "scene/camera.hpp"
#include "scene/split.hpp"

using namespace volperf;

namespace {

// Sample-region volume of a part (continuous, in voxel units).
double region_volume(const scene::SplitPart& p) {
  return double(p.hi[0] - p.lo[0]) * (p.hi[1] - p.lo[1]) * (p.hi[2] - p.lo[2]);
}

bool inside(const scene::SplitPart& p, const scene::Vec3& x) {
  for (int a = 0; a < 3; ++a)
    if (x[a] < p.lo[a] || x[a] > p.hi[a]) return false;
  return true;
}

}  // namespace

TEST_CASE("kd_split with one part is the whole volume", "[scene][split]") {
  const auto split = scene::kd_split({301, 324, 56}, 1);
  REQUIRE(split.parts.size() == 1);
  CHECK(split.parts[0].lo == std::array<std::uint32_t, 3>{0, 0, 0});
  CHECK(split.parts[0].hi == std::array<std::uint32_t, 3>{300, 323, 55});
  CHECK(split.parts[0].voxels() == 301ull * 324 * 56);
  CHECK(scene::front_to_back(split, {0, 0, 1000}) == std::vector<int>{0});
}

TEST_CASE("kd_split parts tile the sample box and hold their ghost layer", "[scene][split]") {
  const std::array<std::uint32_t, 3> dims{301, 324, 56};
  for (int n : {2, 4, 8, 16, 64}) {
    const auto split = scene::kd_split(dims, n);
    REQUIRE(split.parts.size() == std::size_t(n));
    double total = 0;
    std::uint64_t held = 0;
    for (const auto& p : split.parts) {
      total += region_volume(p);
      held += p.voxels();
      for (int a = 0; a < 3; ++a) {
        CHECK(p.hi[a] > p.lo[a]);
        CHECK(p.hi[a] <= dims[a] - 1);
      }
    }
    // The sample regions cover [0, dims - 1]^3 without overlap (overlaps would add volume).
    CHECK(total == Approx(300.0 * 323 * 55).epsilon(1e-12));
    // Ghost planes are held twice: more voxels than the volume, but not much more.
    CHECK(held >= std::uint64_t(dims[0]) * dims[1] * dims[2]);
    CHECK(double(held) <= 1.2 * double(dims[0]) * dims[1] * dims[2]);
  }
}

TEST_CASE("kd_split halves the longest extent on brick planes", "[scene][split]") {
  const auto split = scene::kd_split({256, 256, 256}, 8);
  for (const auto& p : split.parts)
    for (int a = 0; a < 3; ++a) {
      CHECK(p.hi[a] - p.lo[a] == Approx(127.5).margin(0.6));  // 0..128 or 128..255
      CHECK((p.lo[a] % 16 == 0 || p.hi[a] % 16 == 0));
    }
  // A split of the 56-voxel axis never happens before the long axes are halved.
  const auto flat = scene::kd_split({301, 324, 56}, 4);
  for (const auto& p : flat.parts) CHECK(p.hi[2] - p.lo[2] == 55u);
}

TEST_CASE("kd_split refuses what it cannot split", "[scene][split]") {
  CHECK_THROWS_AS(scene::kd_split({64, 64, 64}, 3), std::invalid_argument);
  CHECK_THROWS_AS(scene::kd_split({64, 64, 64}, 0), std::invalid_argument);
  CHECK_THROWS_AS(scene::kd_split({3, 3, 3}, 64), std::invalid_argument);
  CHECK_NOTHROW(scene::kd_split({3, 3, 3}, 8));
}

TEST_CASE("front_to_back orders parts along every ray of a perspective camera", "[scene][split]") {
  const std::array<std::uint32_t, 3> dims{97, 80, 64};
  const auto split = scene::kd_split(dims, 16);
  for (double rx : {0.0, 35.0, -70.0, 150.0})
    for (double ry : {0.0, 60.0, 200.0, -120.0}) {
      scene::RenderConfig c;
      c.width = c.height = 9;
      c.rotate_x_deg = rx;
      c.rotate_y_deg = ry;
      c.distance = 1.6;
      const auto cam = scene::make_camera(c, dims, {1, 1, 1});
      const auto order = scene::front_to_back(split, cam.world_to_voxel(cam.eye_world));
      std::vector<int> sorted = order;
      std::sort(sorted.begin(), sorted.end());
      for (std::size_t k = 0; k < sorted.size(); ++k) REQUIRE(sorted[k] == int(k));  // a permutation
      REQUIRE(order.size() == split.parts.size());
      std::vector<int> rank(order.size());
      for (std::size_t k = 0; k < order.size(); ++k) rank[std::size_t(order[k])] = int(k);
      // March every pixel's ray: the part it is in never goes back to an earlier rank.
      for (int j = 0; j < c.height; ++j)
        for (int i = 0; i < c.width; ++i) {
          const auto ray = cam.ray(i, j);
          double t0, t1;
          if (!scene::intersect_box(ray, dims, t0, t1)) continue;
          int last = -1;
          for (double t = t0 + 1e-6; t < t1; t += 0.37) {
            scene::Vec3 x;
            for (int a = 0; a < 3; ++a) x[a] = ray.origin[a] + t * ray.direction[a];
            // Of the parts holding x (two or more on a shared plane), the earliest not before the last one.
            int next = int(order.size());
            for (std::size_t p = 0; p < split.parts.size(); ++p)
              if (inside(split.parts[p], x) && rank[p] >= last) next = std::min(next, rank[p]);
            REQUIRE(next < int(order.size()));
            last = next;
          }
        }
    }
}
