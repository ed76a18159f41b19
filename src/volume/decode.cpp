// Byte order, float checks and the float -> uint16 mapping the renderer relies on.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "volume/header_parsing.hpp"
#include "volume/voxel_bytes.hpp"

namespace volperf::volume::detail {

namespace {

constexpr bool host_big_endian = std::endian::native == std::endian::big;

std::vector<std::uint16_t> uint16_words(const std::vector<std::uint8_t>& bytes, bool big_endian) {
  std::vector<std::uint16_t> words(bytes.size() / 2);
  std::memcpy(words.data(), bytes.data(), words.size() * 2);
  if (big_endian != host_big_endian)
    for (auto& w : words) w = std::uint16_t((w >> 8) | (w << 8));
  return words;
}

std::string voxel_position(const Header& h, std::uint64_t i) {
  const std::uint64_t x = i % h.dims[0], y = (i / h.dims[0]) % h.dims[1], z = i / (std::uint64_t(h.dims[0]) * h.dims[1]);
  return "(" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + ")";
}

// The i-th float of the data in host order; read in place so a float volume costs no extra copy.
float float_at(const std::vector<std::uint8_t>& bytes, std::uint64_t i, bool swap) {
  std::uint32_t w;
  std::memcpy(&w, bytes.data() + 4 * i, 4);
  if (swap) w = __builtin_bswap32(w);
  float f;
  std::memcpy(&f, &w, 4);
  return f;
}

void decode_float(const Header& h, const std::vector<std::uint8_t>& bytes, Volume& v) {
  const bool swap = h.big_endian != host_big_endian;
  const std::uint64_t n = bytes.size() / 4;
  float lo = INFINITY, hi = -INFINITY;
  for (std::uint64_t i = 0; i < n; ++i) {
    const float f = float_at(bytes, i, swap);
    if (!std::isfinite(f)) {
      const std::string what = std::isnan(f) ? "NaN" : f > 0 ? "Inf" : "-Inf";
      const std::string in = h.data_path == h.header_path ? "" : " in " + h.data_path;
      fail_input(h.header_path, "float data" + in + " holds " + what + " at voxel " + voxel_position(h, i));
    }
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  v.value_min = lo;
  v.value_max = hi;
  v.storage = ValueType::UInt16;
  v.data16.resize(n);
  // A constant field maps to 0; otherwise min -> 0 and max -> 65535, rounded to nearest.
  const double scale = hi > lo ? 65535.0 / (double(hi) - double(lo)) : 0.0;
  for (std::uint64_t i = 0; i < n; ++i)
    v.data16[i] = std::uint16_t(std::lround((double(float_at(bytes, i, swap)) - lo) * scale));
}

}  // namespace

Volume decode(const Header& h, std::vector<std::uint8_t>&& bytes) {
  Volume v;
  v.source_type = h.type;
  if (h.type == ValueType::UInt8) {
    v.storage = ValueType::UInt8;
    v.data8 = std::move(bytes);
    const auto [lo, hi] = std::minmax_element(v.data8.begin(), v.data8.end());
    v.value_min = *lo;
    v.value_max = *hi;
  } else if (h.type == ValueType::UInt16) {
    v.storage = ValueType::UInt16;
    v.data16 = uint16_words(bytes, h.big_endian);
    const auto [lo, hi] = std::minmax_element(v.data16.begin(), v.data16.end());
    v.value_min = *lo;
    v.value_max = *hi;
  } else {
    decode_float(h, bytes, v);
  }
  return v;
}

}  // namespace volperf::volume::detail
