#pragma once
// Seeded lattice value noise for the generators: our own integer hash, so a seed gives the same volume on
// every platform and standard library (std:: distributions are not portable bit-for-bit).
#include <cmath>
#include <cstdint>

namespace volperf::volume::noise {

inline std::uint64_t mix(std::uint64_t z) {  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from a lattice point and a seed.
inline double lattice(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  const std::uint64_t h = mix(seed ^ mix(std::uint64_t(x) * 0x9e3779b97f4a7c15ULL ^
                                         mix(std::uint64_t(y) * 0xc2b2ae3d27d4eb4fULL ^
                                             std::uint64_t(z) * 0x165667b19e3779f9ULL)));
  return double(h >> 11) * 0x1.0p-53;
}

// Smoothly interpolated lattice values, in [0, 1].
inline double value(double x, double y, double z, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = std::int64_t(fx), iy = std::int64_t(fy), iz = std::int64_t(fz);
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double tx = smooth(x - fx), ty = smooth(y - fy), tz = smooth(z - fz);
  double c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const double a = lattice(ix, iy + dy, iz + dz, seed), b = lattice(ix + 1, iy + dy, iz + dz, seed);
      c[dz][dy] = a + (b - a) * tx;
    }
  const double lo = c[0][0] + (c[0][1] - c[0][0]) * ty, hi = c[1][0] + (c[1][1] - c[1][0]) * ty;
  return lo + (hi - lo) * tz;
}

// Fractal sum of octaves, each twice the frequency and half the weight of the last; in [0, 1].
inline double fractal(double x, double y, double z, std::uint64_t seed, int octaves) {
  double sum = 0, weight = 1, total = 0, f = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += weight * value(x * f, y * f, z * f, seed + std::uint64_t(o) * 0x632be59bd9b4e019ULL);
    total += weight;
    weight *= 0.5;
    f *= 2;
  }
  return sum / total;
}

// A reproducible stream of uniform numbers for placing a generator's shapes.
class Stream {
 public:
  explicit Stream(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    state_ += 0x9e3779b97f4a7c15ULL;
    return lo + (hi - lo) * double(mix(state_) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

}  // namespace volperf::volume::noise
