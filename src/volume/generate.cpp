#include "volume/generate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "volume/io.hpp"
#include "volume/noise.hpp"
#include "volume/phantom.hpp"

namespace volperf::volume {

namespace {

// Normalised coordinate of voxel i's centre on an axis of n voxels: (-1, 1).
double centred(std::uint32_t i, std::uint32_t n) { return (2.0 * i + 1.0) / n - 1.0; }

// Evaluates field(i, j, k) -> [0, 1] at every voxel and quantises it to the storage type.
template <class Field, class T>
void fill(Volume& v, std::vector<T>& data, const Field& field) {
  const double top = sizeof(T) == 1 ? 255.0 : 65535.0;
  data.resize(v.voxel_count());
  std::uint64_t i = 0;
  for (std::uint32_t z = 0; z < v.dims[2]; ++z)
    for (std::uint32_t y = 0; y < v.dims[1]; ++y)
      for (std::uint32_t x = 0; x < v.dims[0]; ++x)
        data[i++] = T(std::lround(std::clamp(field(x, y, z), 0.0, 1.0) * top));
  const auto [lo, hi] = std::minmax_element(data.begin(), data.end());
  v.value_min = *lo;
  v.value_max = *hi;
}

template <class Field>
void fill(Volume& v, const Field& field) {
  if (v.storage == ValueType::UInt8) fill(v, v.data8, field);
  else fill(v, v.data16, field);
}

}  // namespace

const std::vector<std::string>& generator_kinds() {
  static const std::vector<std::string> kinds = {"phantom", "cloud", "shell", "marschner-lobb", "sphere"};
  return kinds;
}

double sphere_radius_voxels(std::array<std::uint32_t, 3> d) { return 0.4 * std::min({d[0], d[1], d[2]}); }

double marschner_lobb(double x, double y, double z) {
  constexpr double f_m = 6, alpha = 0.25, pi = std::numbers::pi;
  const double r = std::sqrt(x * x + y * y);
  const double rho_r = std::cos(2 * pi * f_m * std::cos(pi * r / 2));
  return (1 - std::sin(pi * z / 2) + alpha * (1 + rho_r)) / (2 * (1 + alpha));
}

Volume generate(const std::string& kind, std::array<std::uint32_t, 3> d, std::uint64_t seed, ValueType type) {
  const auto& kinds = generator_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    fail_usage("unknown generator kind '" + kind + "'; expected phantom, cloud, shell, marschner-lobb or sphere");
  if (type == ValueType::Float32) fail_usage("generated volumes are uint8 or uint16, not float");
  for (std::uint32_t n : d)
    if (n == 0 || n > max_dimension)
      fail_usage("generator dimensions must be 1.." + std::to_string(max_dimension) + " per axis");
  if (std::uint64_t(d[0]) * d[1] * d[2] > max_voxels) fail_usage("generator dimensions exceed 2^36 voxels");

  Volume v;
  v.name = kind;
  v.format = "generated";
  v.dims = d;
  v.source_type = v.storage = type;
  v.file_bytes = v.voxel_count() * bytes_of(type);
  v.generator_kind = kind;
  v.generator_seed = seed;
  const double cx = d[0] / 2.0, cy = d[1] / 2.0, cz = d[2] / 2.0;
  auto radius_of = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    return std::hypot(x + 0.5 - cx, y + 0.5 - cy, z + 0.5 - cz);
  };
  if (kind == "phantom") {
    const detail::Phantom phantom(seed);
    fill(v, [&](auto x, auto y, auto z) { return phantom(centred(x, d[0]), centred(y, d[1]), centred(z, d[2])); });
  } else if (kind == "cloud") {
    fill(v, [&](auto x, auto y, auto z) {
      const double n = noise::fractal(1.5 * (centred(x, d[0]) + 1), 1.5 * (centred(y, d[1]) + 1),
                                      1.5 * (centred(z, d[2]) + 1), seed, 5);
      return 0.15 + 0.85 * std::clamp((n - 0.5) * 2.5 + 0.5, 0.0, 1.0);  // stretch the octave sum's bell
    });
  } else if (kind == "shell") {
    const double r = sphere_radius_voxels(d), half = std::max(1.5, 0.03 * std::min({d[0], d[1], d[2]})) / 2;
    // Solid within half - 0.5 voxels of the radius, with a one-voxel ramp on both sides against aliasing.
    fill(v, [&](auto x, auto y, auto z) { return half + 0.5 - std::abs(radius_of(x, y, z) - r); });
  } else if (kind == "marschner-lobb") {
    auto lattice = [](std::uint32_t i, std::uint32_t n) { return n > 1 ? -1.0 + 2.0 * i / (n - 1) : 0.0; };
    fill(v, [&](auto x, auto y, auto z) { return marschner_lobb(lattice(x, d[0]), lattice(y, d[1]), lattice(z, d[2])); });
  } else {
    const double r = sphere_radius_voxels(d);
    fill(v, [&](auto x, auto y, auto z) { return radius_of(x, y, z) <= r ? 1.0 : 0.0; });
  }
  return v;
}

}  // namespace volperf::volume
