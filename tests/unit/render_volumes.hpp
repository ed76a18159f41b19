#pragma once
// In-memory test volumes for the renderer tests (the volume readers and generators live elsewhere).
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>

#include "volume/volume.hpp"

namespace volperf::test {

// A volume from a function of voxel coordinates returning 0..1.
inline volume::Volume make_volume(std::array<std::uint32_t, 3> dims, const std::function<double(double, double, double)>& f,
                                  bool sixteen_bit = false, std::array<double, 3> spacing = {1, 1, 1}) {
  volume::Volume v;
  v.name = "test";
  v.format = "generated";
  v.dims = dims;
  v.spacing = spacing;
  v.storage = sixteen_bit ? volume::ValueType::UInt16 : volume::ValueType::UInt8;
  v.source_type = v.storage;
  const double scale = sixteen_bit ? 65535.0 : 255.0;
  if (sixteen_bit)
    v.data16.resize(v.voxel_count());
  else
    v.data8.resize(v.voxel_count());
  for (std::uint32_t z = 0; z < dims[2]; ++z)
    for (std::uint32_t y = 0; y < dims[1]; ++y)
      for (std::uint32_t x = 0; x < dims[0]; ++x) {
        const double value = std::lround(std::clamp(f(x, y, z), 0.0, 1.0) * scale);
        if (sixteen_bit)
          v.data16[v.index(x, y, z)] = std::uint16_t(value);
        else
          v.data8[v.index(x, y, z)] = std::uint8_t(value);
      }
  v.value_min = 0;
  v.value_max = scale;
  v.file_bytes = v.storage_bytes();
  return v;
}

// A ball whose value falls linearly from 1 to 0 across one voxel at `radius` from `centre` (voxel
// coordinates), so the 0.5 iso-surface is the sphere of that radius.
inline volume::Volume sphere_volume(std::uint32_t n, std::array<double, 3> centre, double radius, bool sixteen_bit = false) {
  return make_volume({n, n, n}, [=](double x, double y, double z) {
    const double d = std::sqrt((x - centre[0]) * (x - centre[0]) + (y - centre[1]) * (y - centre[1]) + (z - centre[2]) * (z - centre[2]));
    return 0.5 + (radius - d);
  }, sixteen_bit);
}

// A hollow shell (values 0.8 between inner and outer radius, 0 elsewhere, smoothed over a voxel).
inline volume::Volume shell_volume(std::uint32_t n, double inner, double outer) {
  const double c = (n - 1) / 2.0;
  return make_volume({n, n, n}, [=](double x, double y, double z) {
    const double d = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
    return 0.8 * std::clamp(std::min(d - inner, outer - d) + 0.5, 0.0, 1.0);
  });
}

// Smooth but busy content: a sum of waves plus a linear ramp, every value visible under most TFs.
inline volume::Volume wavy_volume(std::array<std::uint32_t, 3> dims, bool sixteen_bit = false) {
  return make_volume(dims, [=](double x, double y, double z) {
    return 0.45 + 0.25 * std::sin(x * 0.31) * std::cos(y * 0.23) + 0.2 * std::sin(z * 0.17 + x * 0.05) + 0.1 * (z / dims[2]);
  }, sixteen_bit);
}

// Independent uniform random voxels: the worst case for interpolation and skipping.
inline volume::Volume random_volume(std::array<std::uint32_t, 3> dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  return make_volume(dims, [&](double, double, double) { return u(rng); });
}

}  // namespace volperf::test
