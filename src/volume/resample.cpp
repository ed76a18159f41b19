#include "volume/resample.hpp"

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "volume/noise.hpp"
#include "volume/raw_writer.hpp"
#include "volume/slabs.hpp"
#include "volume/stats.hpp"

namespace volperf::volume {
namespace {

// Where result index i of n_out falls in the source of n_in: the lower source index and the weight of the
// upper one.
struct Tap {
  std::uint32_t i0 = 0;
  double f = 0;
};

std::vector<Tap> taps(std::uint32_t n_in, std::uint32_t n_out) {
  std::vector<Tap> out(n_out);
  for (std::uint32_t i = 0; i < n_out; ++i) {
    const double p = n_out > 1 ? double(i) * (n_in - 1) / (n_out - 1) : (n_in - 1) / 2.0;
    const auto i0 = std::min<std::uint32_t>(std::uint32_t(p), n_in > 1 ? n_in - 2 : 0);
    out[i] = {i0, n_in > 1 ? p - i0 : 0.0};
  }
  return out;
}

// One result slice from the two source slices around it (s0 below, s1 above, weight fz of s1).
template <class T>
void resample_slice(const T* s0, const T* s1, double fz, std::array<std::uint32_t, 3> src, const std::vector<Tap>& tx,
                    const std::vector<Tap>& ty, T* out, std::uint32_t y_begin, std::uint32_t y_end) {
  const std::uint32_t nx = src[0];
  const bool has_x1 = src[0] > 1, has_y1 = src[1] > 1;
  const double top = sizeof(T) == 1 ? 255.0 : 65535.0;
  for (std::uint32_t j = y_begin; j < y_end; ++j) {
    const Tap y = ty[j];
    const std::uint64_t r0 = std::uint64_t(y.i0) * nx, r1 = has_y1 ? r0 + nx : r0;
    T* o = out + std::uint64_t(j) * tx.size();
    for (std::size_t i = 0; i < tx.size(); ++i) {
      const Tap x = tx[i];
      const std::uint32_t x1 = has_x1 ? x.i0 + 1 : x.i0;
      auto plane = [&](const T* s) {
        const double a = s[r0 + x.i0] + (double(s[r0 + x1]) - s[r0 + x.i0]) * x.f;
        const double b = s[r1 + x.i0] + (double(s[r1 + x1]) - s[r1 + x.i0]) * x.f;
        return a + (b - a) * y.f;
      };
      const double lo = plane(s0), hi = plane(s1);
      o[i] = T(std::clamp<std::int64_t>(noise::round_half_away(lo + (hi - lo) * fz), 0, std::int64_t(top)));
    }
  }
}

template <class T>
GeneratedFiles run(const Header& h, std::array<std::uint32_t, 3> d, const std::string& dir, const std::string& stem,
                   ValueType storage) {
  const std::array<std::uint32_t, 3> src = h.dims;
  const std::uint64_t slice = std::uint64_t(src[0]) * src[1];
  // One source slice per slab.
  SlabReader reader(h, slice * bytes_of(h.type));
  const auto tx = taps(src[0], d[0]), ty = taps(src[1], d[1]), tz = taps(src[2], d[2]);
  std::array<std::vector<T>, 2> held{std::vector<T>(slice), std::vector<T>(slice)};
  std::array<std::int64_t, 2> held_z{-1, -1};
  std::int64_t next_z = 0;
  Slab slab;
  // Source slice z, read into the buffer holding the older slice when it is not held yet (slices come in order).
  auto load_until = [&](std::uint32_t z) -> const T* {
    for (int b = 0; b < 2; ++b)
      if (held_z[b] == z) return held[b].data();
    while (next_z <= z) {
      const int b = held_z[0] < held_z[1] ? 0 : 1;  // the older slice
      reader.next(slab, held[b].data());
      held_z[b] = next_z++;
    }
    return held[held_z[0] == z ? 0 : 1].data();
  };

  Volume v;
  v.name = stem;
  v.format = "raw";
  v.dims = d;
  v.source_type = v.storage = storage;
  for (int a = 0; a < 3; ++a)
    v.spacing[a] = h.spacing[a] * (d[a] > 1 ? double(src[a] - 1) / (d[a] - 1) : double(src[a]));
  v.file_bytes = v.voxel_count() * bytes_of(storage);
  detail::VolumeSetWriter writer(v, dir, stem);
  std::vector<T> result(std::uint64_t(d[0]) * d[1]);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  for (std::uint32_t k = 0; k < d[2]; ++k) {
    const Tap z = tz[k];
    // Loading the upper slice evicts the older buffer, which holds a slice below the lower one.
    const T* s0 = load_until(z.i0);
    const T* s1 = src[2] > 1 ? load_until(z.i0 + 1) : s0;
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t)
      pool.emplace_back([&, t] {
        resample_slice(s0, s1, z.f, src, tx, ty, result.data(), d[1] * t / threads, d[1] * (t + 1) / threads);
      });
    resample_slice(s0, s1, z.f, src, tx, ty, result.data(), 0, d[1] / threads);
    for (auto& p : pool) p.join();
    Slab s;
    s.first_row = std::uint64_t(k) * d[1], s.rows = d[1], s.row_length = d[0], s.ny = d[1], s.storage = storage;
    if constexpr (sizeof(T) == 1) s.data8 = result.data();
    else s.data16 = result.data();
    writer.add(s);
  }
  // The source must be read to its end: a file that holds more or less than its header says is bad input.
  while (reader.next(slab, held[0].data())) {
  }
  return writer.finish();
}

}  // namespace

GeneratedFiles resample(const Header& h, std::array<std::uint32_t, 3> d, const std::string& dir, const std::string& stem) {
  for (std::uint32_t n : d)
    if (n == 0 || n > max_dimension) fail_usage("resample dimensions must be 1.." + std::to_string(max_dimension) + " per axis");
  if (std::uint64_t(d[0]) * d[1] * d[2] > max_voxels) fail_usage("resample dimensions exceed 2^36 voxels");
  if (h.type == ValueType::UInt8) return run<std::uint8_t>(h, d, dir, stem, ValueType::UInt8);
  return run<std::uint16_t>(h, d, dir, stem, ValueType::UInt16);
}

}  // namespace volperf::volume
