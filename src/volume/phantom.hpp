#pragma once
// Internal to src/volume: the CT-like phantom's field over normalised coordinates [-1, 1]^3.
#include <array>
#include <cstdint>
#include <vector>

namespace volperf::volume::detail {

struct Ellipsoid {
  std::array<double, 3> centre, radius;
  double value;
  // Squared normalised distance: < 1 inside.
  double q(double x, double y, double z) const {
    const double a = (x - centre[0]) / radius[0], b = (y - centre[1]) / radius[1], c = (z - centre[2]) / radius[2];
    return a * a + b * b + c * c;
  }
};

class Phantom {
 public:
  explicit Phantom(std::uint64_t seed);
  // What a row of voxels at (y, z) can meet: the shapes that hold a voxel of it. A shape is left out when its
  // squared distance without the x term is already >= 1 (q only grows with the x term, rounding included), so
  // value() gives the same bits as testing every shape at every voxel.
  struct Row {
    double y = 0, z = 0;
    std::uint64_t air_yz = 0;  // the air noise's lattice hash of (y, z) (noise::lattice_yz)
    bool body = false;   // any voxel of the row inside the body (else every voxel is air)
    bool spine = false;  // any voxel within the spine's radius
    std::vector<const Ellipsoid*> lungs, bones, organs;
  };
  Row row(double y, double z) const;
  // Normalised value in [0, 1] at (x, row); `texture` is noise::fractal(6 x + 11, 6 y + 17, 6 z + 23, seed,
  // 3), which only soft tissue and organs use (the generator computes it a row at a time).
  double value(double x, const Row& row, double texture) const;
  // Scanner noise below the default noise threshold: what air holds at x of a row.
  double air(double x, const Row& row) const;

 private:
  std::uint64_t seed_;
  Ellipsoid body_;
  std::vector<Ellipsoid> lungs_, organs_, bones_;
};

}  // namespace volperf::volume::detail
