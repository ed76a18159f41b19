#include "render/layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"
#include "core/host_memory.hpp"

namespace volperf::render {

namespace {

constexpr std::size_t kPadding = 8;

std::string name_of(const volume::Volume& v) { return v.source_path.empty() ? v.name : v.source_path; }

void check_alloc(device::Session& s, const volume::Volume& v, std::uint64_t bytes, const std::string& what) {
  const std::uint64_t limit = s.info().max_alloc_bytes;
  if (limit && bytes > limit)
    fail_input(name_of(v), "the " + what + " volume needs one " + std::to_string(bytes) +
                               "-byte buffer, more than the device's largest allocation (" + std::to_string(limit) +
                               " bytes)");
}

[[noreturn]] void upload_failed(const volume::Volume& v, std::uint64_t bytes, const cl::Error& e) {
  throw Error(ErrorKind::Runtime, "cannot upload volume '" + v.name + "' (" + std::to_string(bytes) +
                                      " bytes) to the device: " + device::cl_error_name(e.err()));
}

void CL_CALLBACK free_host_block(cl_mem, void* block) { host::free_huge(block); }

// On a CPU device the device's memory is the host's: the layout is built once, in memory this process
// allocates in huge pages (core/host_memory.hpp), and the buffer uses it in place (CL_MEM_USE_HOST_PTR), so
// neither a staging copy nor the runtime's own allocation (first touched at 4 KiB pages) is paid. The
// memory is freed when the runtime destroys the buffer.
template <class Fill>
cl::Buffer host_layout(device::Session& s, std::uint64_t bytes, Fill&& fill) {
  void* block = host::allocate_huge(bytes);
  try {
    fill(static_cast<std::uint8_t*>(block));
    cl::Buffer b(s.context(), CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, bytes, block);
    b.setDestructorCallback(free_host_block, block);
    return b;
  } catch (...) {
    host::free_huge(block);
    throw;
  }
}

bool on_cpu(device::Session& s) { return s.info().type == device::DeviceType::Cpu; }

// Rows [first, first + n) of the uint8 y-pairs layout into `out`.
void pair_rows(const volume::Volume& v, std::uint64_t first, std::uint64_t n, std::uint16_t* out) {
  const std::uint32_t nx = v.dims[0], ny = v.dims[1];
  const auto& d = v.data8;
  for (std::uint64_t r = 0; r < n; ++r) {
    const std::uint64_t row_index = first + r;
    const std::uint32_t y = std::uint32_t(row_index % ny);
    const std::uint64_t row = row_index * nx, next = y + 1 < ny ? row + nx : row;
    std::uint16_t* o = out + r * nx;
    for (std::uint32_t x = 0; x < nx; ++x) o[x] = std::uint16_t(d[row + x] | d[next + x] << 8);
  }
}

const void* raw_data(const volume::Volume& v) {
  return v.storage == volume::ValueType::UInt8 ? static_cast<const void*>(v.data8.data())
                                               : static_cast<const void*>(v.data16.data());
}

}  // namespace

std::string to_string(VolumePath p) {
  switch (p) {
    case VolumePath::Plain: return "plain";
    case VolumePath::Pairs: return "pairs";
    case VolumePath::Image: return "image";
  }
  return "?";
}

VolumePath parse_volume_path(const std::string& t) {
  for (VolumePath p : {VolumePath::Plain, VolumePath::Pairs, VolumePath::Image})
    if (t == to_string(p)) return p;
  throw std::invalid_argument("volume path must be plain, pairs or image, got '" + t + "'");
}

int bytes_per_voxel(VolumePath p, volume::ValueType storage) {
  const int stored = int(volume::storage_bytes_per_voxel(storage));
  return p == VolumePath::Pairs ? 2 * stored : stored;
}

cl::Buffer upload_plain(device::Session& s, const volume::Volume& v, std::uint64_t& bytes) {
  const std::uint64_t data = v.storage_bytes();
  bytes = data + kPadding;
  check_alloc(s, v, bytes, "plain");
  try {
    if (on_cpu(s))
      return host_layout(s, bytes, [&](std::uint8_t* out) {
        std::memcpy(out, raw_data(v), data);
        std::memset(out + data, 0, kPadding);
      });
    cl::Buffer b(s.context(), CL_MEM_READ_ONLY, bytes);
    const std::uint8_t zeros[kPadding] = {};
    s.queue().enqueueWriteBuffer(b, CL_TRUE, 0, data, raw_data(v));
    s.queue().enqueueWriteBuffer(b, CL_TRUE, data, kPadding, zeros);
    return b;
  } catch (const cl::Error& e) {
    upload_failed(v, bytes, e);
  }
}

cl::Buffer upload_pairs(device::Session& s, const volume::Volume& v, std::uint64_t& bytes) {
  if (v.storage != volume::ValueType::UInt8) fail_input(name_of(v), "the pairs layout is for uint8 volumes");
  bytes = (v.voxel_count() + kPadding / 2) * sizeof(std::uint16_t);
  check_alloc(s, v, bytes, "pairs");
  const std::uint32_t nx = v.dims[0];
  const std::uint64_t rows = std::uint64_t(v.dims[1]) * v.dims[2];
  try {
    if (on_cpu(s))
      return host_layout(s, bytes, [&](std::uint8_t* out) {
        auto* words = reinterpret_cast<std::uint16_t*>(out);
        pair_rows(v, 0, rows, words);
        std::fill(words + rows * nx, words + rows * nx + kPadding / 2, std::uint16_t(0));
      });
    // Elsewhere built and written a few MiB of rows at a time: the host holds the volume and this staging
    // block, never a second copy of the layout (a 1 GiB volume's pairs are 2 GiB).
    const std::uint64_t rows_per_block = std::max<std::uint64_t>(1, (std::uint64_t(8) << 20) / nx);
    std::vector<std::uint16_t> block(std::min(rows, rows_per_block) * nx);
    cl::Buffer b(s.context(), CL_MEM_READ_ONLY, bytes);
    for (std::uint64_t first = 0; first < rows; first += rows_per_block) {
      const std::uint64_t n = std::min(rows_per_block, rows - first);
      pair_rows(v, first, n, block.data());
      s.queue().enqueueWriteBuffer(b, CL_TRUE, first * nx * sizeof(std::uint16_t), n * nx * sizeof(std::uint16_t), block.data());
    }
    const std::uint16_t zeros[kPadding / 2] = {};
    s.queue().enqueueWriteBuffer(b, CL_TRUE, rows * nx * sizeof(std::uint16_t), kPadding, zeros);
    return b;
  } catch (const cl::Error& e) {
    upload_failed(v, bytes, e);
  }
}

TfTable kernel_tf_table(std::vector<float> rgba, bool packed) {
  TfTable t;
  if (!packed) {
    t.rgba = std::move(rgba);
    return t;
  }
  const std::size_t n = rgba.size() / 4;
  t.packed.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int ch = 0; ch < 4; ++ch)
      t.packed[i] |= cl_ulong(std::lround(std::clamp(double(rgba[4 * i + ch]), 0.0, 1.0) * 65535.0)) << (16 * ch);
  std::size_t first = 0;
  while (first < n && (t.packed[first] >> 48) == 0) ++first;
  t.floor = first == 0 ? -1.0f : first == n ? 2.0f : float((double(first) - 0.5) / double(n - 1));
  return t;
}

std::string to_string(TfPath p) { return p == TfPath::Segments ? "segments" : "table"; }

TfPath parse_tf_path(const std::string& t) {
  for (TfPath p : {TfPath::Table, TfPath::Segments})
    if (t == to_string(p)) return p;
  throw std::invalid_argument("transfer-function path must be table or segments, got '" + t + "'");
}

TfSegments kernel_tf_segments(const scene::TransferFunction& tf) {
  const auto& k = tf.points();
  auto channel = [](const scene::ControlPoint& p, int ch) { return ch == 0 ? p.r : ch == 1 ? p.g : ch == 2 ? p.b : p.a; };
  const double first = k.front().value, last = k.back().value;
  struct Term {
    double knot, d;
    bool step;
  };
  std::array<std::vector<Term>, 4> terms;
  std::vector<double> knots;  // above `first`, sorted, distinct
  for (int ch = 0; ch < 4; ++ch) {
    double slope = 0;
    for (std::size_t i = 0; i + 1 < k.size(); ++i) {
      const double p = channel(k[i], ch), q = channel(k[i + 1], ch), w = k[i + 1].value - k[i].value;
      if (w <= 0) {
        if (q != p) terms[ch].push_back({k[i].value, q - p, true});
        continue;
      }
      // `slope` is the one the terms so far represent; a change below 1e-6 per unit of value (the merged
      // presets' rounding) is left out, so the function is off by less than 1e-6 (the table: 7.6e-6).
      const double next = (q - p) / w;
      if (std::abs(next - slope) > 1e-6) {
        terms[ch].push_back({k[i].value, next - slope, false});
        slope = next;
      }
    }
    for (const Term& t : terms[ch])
      if (t.step || t.knot > first) knots.push_back(t.knot);
  }
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());

  TfSegments out;
  out.knots = int(knots.size());
  out.values = {float(k.front().r), float(k.front().g), float(k.front().b), float(k.front().a), float(first), float(last)};
  for (double x : knots) out.values.push_back(float(x));
  std::string lists[4];
  for (int ch = 0; ch < 4; ++ch) {
    for (const Term& t : terms[ch]) {
      const int d = int(out.values.size());
      out.values.push_back(float(t.d));
      const int at = int(std::lower_bound(knots.begin(), knots.end(), t.knot) - knots.begin());
      // Hinge 0 is s' - first; hinge i >= 1 is max(s' - knot i, 0). A step compares with its knot's value.
      lists[ch] += t.step ? "J(" + std::to_string(6 + at) + "," + std::to_string(d) + ")"
                          : "T(" + std::to_string(t.knot > first ? at + 1 : 0) + "," + std::to_string(d) + ")";
      ++out.terms;
    }
  }
  std::string hinges;  // hinge i >= 1 at values[5 + i]
  for (int i = 1; i <= out.knots; ++i) hinges += "H(" + std::to_string(i) + "," + std::to_string(5 + i) + ")";
  out.options = " -D TF_SEGMENTS -D TF_HINGES=" + (hinges.empty() ? std::string("TF_NONE") : hinges);
  const char* names[4] = {"TF_R", "TF_G", "TF_B", "TF_A"};
  for (int ch = 0; ch < 4; ++ch) out.options += std::string(" -D ") + names[ch] + "=" + (lists[ch].empty() ? "TF_NONE" : lists[ch]);
  // Opacity is piecewise linear and non-negative: zero up to the point where it first leaves zero.
  if (k.front().a > 0) {
    out.floor = -1;
  } else {
    out.floor = 2;
    for (std::size_t i = 0; i + 1 < k.size(); ++i)
      if (k[i + 1].a > 0) {
        out.floor = float(k[i].value);
        break;
      }
  }
  return out;
}

cl::Image3D upload_image(device::Session& s, const volume::Volume& v, std::uint64_t& bytes) {
  bytes = v.storage_bytes();
  const cl::ImageFormat format(CL_R, v.storage == volume::ValueType::UInt8 ? CL_UNORM_INT8 : CL_UNORM_INT16);
  try {
    return cl::Image3D(s.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, format, v.dims[0], v.dims[1], v.dims[2],
                       0, 0, const_cast<void*>(raw_data(v)));
  } catch (const cl::Error& e) {
    upload_failed(v, bytes, e);
  }
}

}  // namespace volperf::render
