#pragma once
// Seeded lattice value noise for the generators: our own integer hash, so a seed gives the same volume on
// every platform and standard library (std:: distributions are not portable bit-for-bit).
#include <cmath>
#include <cstdint>

namespace volperf::volume::noise {

// std::llround for |v| < 2^52, inline: the same result (half away from zero) without the libm call, which
// took a seventh of a generator's time. v - trunc(v) is exact in that range.
inline std::int64_t round_half_away(double v) {
  const std::int64_t i = std::int64_t(v);
  const double frac = v - double(i);
  return i + std::int64_t(frac >= 0.5) - std::int64_t(frac <= -0.5);  // no branch: the fractions are random
}

inline std::uint64_t mix(std::uint64_t z) {  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The lattice hash in two steps, for callers that walk a row of fixed (y, z): lattice_yz once per row, then
// lattice_x per point. lattice(x, y, z, seed) == lattice_x(x, lattice_yz(y, z), seed).
inline std::uint64_t lattice_yz(std::int64_t y, std::int64_t z) {
  return mix(std::uint64_t(y) * 0xc2b2ae3d27d4eb4fULL ^ std::uint64_t(z) * 0x165667b19e3779f9ULL);
}
inline double lattice_x(std::int64_t x, std::uint64_t yz, std::uint64_t seed) {
  const std::uint64_t h = mix(seed ^ mix(std::uint64_t(x) * 0x9e3779b97f4a7c15ULL ^ yz));
  return double(h >> 11) * 0x1.0p-53;
}

// Uniform in [0, 1) from a lattice point and a seed.
inline double lattice(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  return lattice_x(x, lattice_yz(y, z), seed);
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
