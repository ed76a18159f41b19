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
  double operator()(double x, double y, double z) const;  // normalised value in [0, 1]

 private:
  std::uint64_t seed_;
  Ellipsoid body_;
  std::vector<Ellipsoid> lungs_, organs_, bones_;
};

}  // namespace volperf::volume::detail
