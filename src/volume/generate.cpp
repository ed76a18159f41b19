#include "volume/generate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <thread>

#include "core/error.hpp"
#include "core/output.hpp"
#include "volume/io.hpp"
#include "volume/noise.hpp"
#include "volume/phantom.hpp"
#include "volume/raw_writer.hpp"
#include "volume/slabs.hpp"
#include "volume/stats.hpp"

namespace volperf::volume {

namespace {

// Normalised coordinate of voxel i's centre on an axis of n voxels: (-1, 1).
double centred(std::uint32_t i, std::uint32_t n) { return (2.0 * i + 1.0) / n - 1.0; }

// sum[x] += w * (noise::value's trilinear blend) for the voxels [begin, end) of one lattice cell: corners a,
// differences d (b - a) and the smoothed offsets tx per voxel, ty and tz for the row. In noise::value's order
// of operations. Compiled for AVX2 too (4 doubles a vector instead of SSE2's 2; no FMA, so the same bits),
// chosen at run time where the CPU has it.
// `first`: the octave is the first, so sum[x] = w * value (noise::fractal's 0 + w * value, the same bits)
// without clearing the row first.
[[gnu::target_clones("avx2", "default")]] void blend_cell(const double (&a)[2][2], const double (&d)[2][2], const double* tx,
                                                          double ty, double tz, double w, std::uint32_t begin,
                                                          std::uint32_t end, double* sum, bool first) {
  auto value = [&](std::uint32_t x) {
    const double c00 = a[0][0] + d[0][0] * tx[x], c01 = a[0][1] + d[0][1] * tx[x];
    const double c10 = a[1][0] + d[1][0] * tx[x], c11 = a[1][1] + d[1][1] * tx[x];
    const double lo = c00 + (c01 - c00) * ty, hi = c10 + (c11 - c10) * ty;
    return lo + (hi - lo) * tz;
  };
  if (first)
    for (std::uint32_t x = begin; x < end; ++x) sum[x] = w * value(x);
  else
    for (std::uint32_t x = begin; x < end; ++x) sum[x] += w * value(x);
}

// What one thread keeps between rows: sums, the texture and Marschner-Lobb rows, and per fractal and octave
// the lattice corners of the last (iy, iz) (rows in the same lattice cell share them).
struct Scratch {
  std::vector<double> sum, texture, rho;
  struct Corners {
    bool valid = false;
    std::int64_t iy = 0, iz = 0;
    std::vector<std::array<double, 8>> cells;  // a[dz][dy] then d[dz][dy] per cell
  };
  std::vector<Corners> lattice;  // per octave of the one fractal a field has
};

// noise::fractal(a x + b, ...) along one row at a time: the same value at every voxel as the per-voxel
// call, bit for bit (the same operations in the same order), but each octave's lattice values are hashed
// once per cell of the row instead of eight times per voxel, and the voxels of a cell are a loop the
// compiler vectorises.
class RowFractal {
 public:
  // The noise at (scale * c(x) + offset[0], scale * c(y) + offset[1], scale * c(z) + offset[2]) where c is
  // `coordinate` of the voxel index.
  RowFractal(std::array<std::uint32_t, 3> dims, double (*coordinate)(std::uint32_t, std::uint32_t), double scale,
             std::array<double, 3> offset, std::uint64_t seed, int octaves)
      : dims_(dims), coordinate_(coordinate), scale_(scale), offset_(offset) {
    double weight = 1, f = 1;
    for (int o = 0; o < octaves; ++o) {
      Octave oc;
      oc.f = f;
      oc.weight = weight;
      oc.seed = seed + std::uint64_t(o) * 0x632be59bd9b4e019ULL;
      oc.tx.resize(dims[0]);
      for (std::uint32_t x = 0; x < dims[0]; ++x) {
        const double xo = axis(x, 0) * f, fx = std::floor(xo);
        const auto ix = std::int64_t(fx);
        oc.tx[x] = smooth(xo - fx);
        if (oc.cells.empty() || oc.cells.back().ix != ix) oc.cells.push_back({ix, x, x + 1});
        else oc.cells.back().end = x + 1;
      }
      total_ += weight;
      weight *= 0.5;
      f *= 2;
      octaves_data_.push_back(std::move(oc));
    }
  }

  // out[x] = fractal(...) for voxel row (y, z); `scratch` is the caller's (one per thread).
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch& scratch) const {
    scratch.sum.resize(dims_[0]);  // every voxel is written by the first octave (blend_cell's `first`)
    scratch.lattice.resize(octaves_data_.size());
    double* sum = scratch.sum.data();
    for (std::size_t o = 0; o < octaves_data_.size(); ++o) {
      const Octave& oc = octaves_data_[o];
      const double yo = axis(y, 1) * oc.f, zo = axis(z, 2) * oc.f;
      const double fy = std::floor(yo), fz = std::floor(zo);
      const auto iy = std::int64_t(fy), iz = std::int64_t(fz);
      const double ty = smooth(yo - fy), tz = smooth(zo - fz);
      Scratch::Corners& corners = scratch.lattice[o];
      if (!corners.valid || corners.iy != iy || corners.iz != iz) {
        // noise::value's corners: a at ix, b at ix + 1, for (dz, dy) in its loop order; d = b - a.
        corners.cells.resize(oc.cells.size());
        for (std::size_t k = 0; k < oc.cells.size(); ++k) {
          auto& c = corners.cells[k];
          for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy) {
              const double a = noise::lattice(oc.cells[k].ix, iy + dy, iz + dz, oc.seed);
              c[2 * dz + dy] = a;
              c[4 + 2 * dz + dy] = noise::lattice(oc.cells[k].ix + 1, iy + dy, iz + dz, oc.seed) - a;
            }
        }
        corners.valid = true, corners.iy = iy, corners.iz = iz;
      }
      for (std::size_t k = 0; k < oc.cells.size(); ++k) {
        const auto& c = corners.cells[k];
        const double a[2][2] = {{c[0], c[1]}, {c[2], c[3]}}, d[2][2] = {{c[4], c[5]}, {c[6], c[7]}};
        blend_cell(a, d, oc.tx.data(), ty, tz, oc.weight, oc.cells[k].begin, oc.cells[k].end, sum, o == 0);
      }
    }
    for (std::uint32_t x = 0; x < dims_[0]; ++x) out[x] = sum[x] / total_;
  }

 private:
  struct Cell {
    std::int64_t ix;
    std::uint32_t begin, end;  // voxels [begin, end) of the row lie in lattice cell ix
  };
  struct Octave {
    double f = 1, weight = 1;
    std::uint64_t seed = 0;
    std::vector<double> tx;  // smoothed offset in the cell, per voxel of a row
    std::vector<Cell> cells;
  };
  static double smooth(double t) { return t * t * (3 - 2 * t); }
  double axis(std::uint32_t i, int a) const { return scale_ * coordinate_(i, dims_[a]) + offset_[a]; }

  std::array<std::uint32_t, 3> dims_;
  double (*coordinate_)(std::uint32_t, std::uint32_t);
  double scale_;
  std::array<double, 3> offset_;
  double total_ = 0;
  std::vector<Octave> octaves_data_;
};

// One kind's field, a row at a time: values in [0, 1] before quantisation (clamped by the caller).
class Field {
 public:
  virtual ~Field() = default;
  virtual void row(std::uint32_t y, std::uint32_t z, double* out, Scratch& scratch) const = 0;
};

// 1.5 (c + 1) on every axis: the cloud's noise coordinates.
double cloud_axis(std::uint32_t i, std::uint32_t n) { return centred(i, n) + 1; }

class CloudField final : public Field {
 public:
  CloudField(std::array<std::uint32_t, 3> d, std::uint64_t seed) : noise_(d, cloud_axis, 1.5, {0, 0, 0}, seed, 5), nx_(d[0]) {}
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch& scratch) const override {
    noise_.row(y, z, out, scratch);
    for (std::uint32_t x = 0; x < nx_; ++x)
      out[x] = 0.15 + 0.85 * std::clamp((out[x] - 0.5) * 2.5 + 0.5, 0.0, 1.0);  // stretch the octave sum's bell
  }

 private:
  RowFractal noise_;
  std::uint32_t nx_;
};

class PhantomField final : public Field {
 public:
  PhantomField(std::array<std::uint32_t, 3> d, std::uint64_t seed)
      : d_(d), phantom_(seed), texture_(d, centred, 6, {11, 17, 23}, seed, 3) {}
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch& scratch) const override {
    // The shapes the row can meet; then the texture row (phantom.cpp's fractal at 6 c + (11, 17, 23)) where it
    // meets the body, and each voxel's value.
    const detail::Phantom::Row row = phantom_.row(centred(y, d_[1]), centred(z, d_[2]));
    if (!row.body) {
      for (std::uint32_t x = 0; x < d_[0]; ++x) out[x] = phantom_.air(centred(x, d_[0]), row);
      return;
    }
    std::vector<double>& texture = scratch.texture;
    texture.resize(d_[0]);
    texture_.row(y, z, texture.data(), scratch);
    for (std::uint32_t x = 0; x < d_[0]; ++x) out[x] = phantom_.value(centred(x, d_[0]), row, texture[x]);
  }

 private:
  std::array<std::uint32_t, 3> d_;
  detail::Phantom phantom_;
  RowFractal texture_;
};

// Distance of voxel centres from the volume's centre, a row at a time.
class RadialField : public Field {
 public:
  explicit RadialField(std::array<std::uint32_t, 3> d) : d_(d), c_{d[0] / 2.0, d[1] / 2.0, d[2] / 2.0} {}

 protected:
  // Squared distance of voxel (x, y, z)'s centre from the centre, with dy^2 + dz^2 given.
  double square(std::uint32_t x, double yz) const {
    const double dx = x + 0.5 - c_[0];
    return dx * dx + yz;
  }
  double yz(std::uint32_t y, std::uint32_t z) const {
    const double dy = y + 0.5 - c_[1], dz = z + 0.5 - c_[2];
    return dy * dy + dz * dz;
  }
  std::array<std::uint32_t, 3> d_;
  std::array<double, 3> c_;
};

class ShellField final : public RadialField {
 public:
  explicit ShellField(std::array<std::uint32_t, 3> d)
      : RadialField(d), r_(sphere_radius_voxels(d)), half_(std::max(1.5, 0.03 * std::min({d[0], d[1], d[2]})) / 2) {}
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch&) const override {
    // Solid within half - 0.5 voxels of the radius, with a one-voxel ramp on both sides against aliasing.
    const double s = yz(y, z);
    for (std::uint32_t x = 0; x < d_[0]; ++x) out[x] = half_ + 0.5 - std::abs(std::sqrt(square(x, s)) - r_);
  }

 private:
  double r_, half_;
};

class SphereField final : public RadialField {
 public:
  explicit SphereField(std::array<std::uint32_t, 3> d) : RadialField(d), r2_(sphere_radius_voxels(d) * sphere_radius_voxels(d)) {}
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch&) const override {
    const double s = yz(y, z);
    for (std::uint32_t x = 0; x < d_[0]; ++x) out[x] = square(x, s) <= r2_ ? 1.0 : 0.0;
  }

 private:
  double r2_;
};

// Marschner-Lobb: rho_r depends on (x, y) only, so a slice of it is computed once (when it is no larger than
// 64 MiB; else per row) and every z reuses it.
class MarschnerLobbField final : public Field {
 public:
  explicit MarschnerLobbField(std::array<std::uint32_t, 3> d) : d_(d) {
    if (std::uint64_t(d[0]) * d[1] * sizeof(double) <= (std::uint64_t(64) << 20)) {
      slice_.resize(std::size_t(d[0]) * d[1]);
      for (std::uint32_t y = 0; y < d[1]; ++y) rho_row(y, slice_.data() + std::size_t(y) * d[0]);
    }
  }
  void row(std::uint32_t y, std::uint32_t z, double* out, Scratch& scratch) const override {
    constexpr double alpha = 0.25, pi = std::numbers::pi;
    const double* rho = slice_.empty() ? nullptr : slice_.data() + std::size_t(y) * d_[0];
    if (!rho) {
      scratch.rho.resize(d_[0]);
      rho_row(y, scratch.rho.data());
      rho = scratch.rho.data();
    }
    const double sz = std::sin(pi * lattice(z, d_[2]) / 2);
    for (std::uint32_t x = 0; x < d_[0]; ++x) out[x] = (1 - sz + alpha * (1 + rho[x])) / (2 * (1 + alpha));
  }

 private:
  static double lattice(std::uint32_t i, std::uint32_t n) { return n > 1 ? -1.0 + 2.0 * i / (n - 1) : 0.0; }
  void rho_row(std::uint32_t y, double* out) const {
    constexpr double f_m = 6, pi = std::numbers::pi;
    const double ly = lattice(y, d_[1]);
    for (std::uint32_t x = 0; x < d_[0]; ++x) {
      const double lx = lattice(x, d_[0]), r = std::sqrt(lx * lx + ly * ly);
      out[x] = std::cos(2 * pi * f_m * std::cos(pi * r / 2));
    }
  }
  std::array<std::uint32_t, 3> d_;
  std::vector<double> slice_;
};

std::unique_ptr<Field> make_field(const std::string& kind, std::array<std::uint32_t, 3> d, std::uint64_t seed) {
  if (kind == "phantom") return std::make_unique<PhantomField>(d, seed);
  if (kind == "cloud") return std::make_unique<CloudField>(d, seed);
  if (kind == "shell") return std::make_unique<ShellField>(d);
  if (kind == "marschner-lobb") return std::make_unique<MarschnerLobbField>(d);
  return std::make_unique<SphereField>(d);
}

void check_request(const std::string& kind, std::array<std::uint32_t, 3> d, ValueType type) {
  const auto& kinds = generator_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    fail_usage("unknown generator kind '" + kind + "'; expected phantom, cloud, shell, marschner-lobb or sphere");
  if (type == ValueType::Float32) fail_usage("generated volumes are uint8 or uint16, not float");
  for (std::uint32_t n : d)
    if (n == 0 || n > max_dimension)
      fail_usage("generator dimensions must be 1.." + std::to_string(max_dimension) + " per axis");
  if (std::uint64_t(d[0]) * d[1] * d[2] > max_voxels) fail_usage("generator dimensions exceed 2^36 voxels");
}

Volume descriptor_of(const std::string& kind, std::array<std::uint32_t, 3> d, std::uint64_t seed, ValueType type) {
  Volume v;
  v.name = kind;
  v.format = "generated";
  v.dims = d;
  v.source_type = v.storage = type;
  v.file_bytes = v.voxel_count() * bytes_of(type);
  v.generator_kind = kind;
  v.generator_seed = seed;
  return v;
}

// Rows [first, first + rows) of the field, quantised to T, on `threads` threads (each a contiguous share).
template <class T>
void fill_rows(const Field& field, std::array<std::uint32_t, 3> d, std::uint64_t first, std::uint64_t rows, T* out,
               unsigned threads) {
  const double top = sizeof(T) == 1 ? 255.0 : 65535.0;
  auto work = [&](std::uint64_t begin, std::uint64_t end) {
    std::vector<double> values(d[0]);
    Scratch scratch;
    for (std::uint64_t r = begin; r < end; ++r) {
      const std::uint64_t row = first + r;
      field.row(std::uint32_t(row % d[1]), std::uint32_t(row / d[1]), values.data(), scratch);
      T* o = out + r * d[0];
      for (std::uint32_t x = 0; x < d[0]; ++x) o[x] = T(noise::round_half_away(std::clamp(values[x], 0.0, 1.0) * top));
    }
  };
  threads = unsigned(std::clamp<std::uint64_t>(threads, 1, rows));
  if (threads == 1) return work(0, rows);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back(work, rows * t / threads, rows * (t + 1) / threads);
  for (auto& th : pool) th.join();
}

unsigned cores() { return std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace

const std::vector<std::string>& generator_kinds() {
  static const std::vector<std::string> kinds = {"phantom", "cloud", "shell", "marschner-lobb", "sphere"};
  return kinds;
}

double sphere_radius_voxels(std::array<std::uint32_t, 3> d) { return 0.4 * std::min({d[0], d[1], d[2]}); }

Volume generate(const std::string& kind, std::array<std::uint32_t, 3> d, std::uint64_t seed, ValueType type) {
  check_request(kind, d, type);
  Volume v = descriptor_of(kind, d, seed, type);
  const auto field = make_field(kind, d, seed);
  const std::uint64_t rows = std::uint64_t(d[1]) * d[2];
  const unsigned threads = v.voxel_count() >= (1u << 18) ? cores() : 1;
  std::uint64_t lo = ~std::uint64_t(0), hi = 0;
  if (type == ValueType::UInt8) {
    v.data8.resize(v.voxel_count());
    fill_rows(*field, d, 0, rows, v.data8.data(), threads);
    detail::widen_range(v.data8.data(), v.voxel_count(), lo, hi);
  } else {
    v.data16.resize(v.voxel_count());
    fill_rows(*field, d, 0, rows, v.data16.data(), threads);
    detail::widen_range(v.data16.data(), v.voxel_count(), lo, hi);
  }
  v.value_min = double(lo), v.value_max = double(hi);
  return v;
}

GeneratedFiles write_generated(const std::string& kind, std::array<std::uint32_t, 3> d, std::uint64_t seed, ValueType type,
                               const std::string& dir, const std::string& stem) {
  check_request(kind, d, type);
  const auto field = make_field(kind, d, seed);
  detail::VolumeSetWriter writer(descriptor_of(kind, d, seed, type), dir, stem);
  const std::uint64_t rows = std::uint64_t(d[1]) * d[2], row_bytes = std::uint64_t(d[0]) * bytes_of(type);
  const std::uint64_t rows_per_slab = std::clamp<std::uint64_t>(default_slab_bytes / row_bytes, 1, rows);
  // Two slabs: while the cores compute the next, this thread hashes and writes the last.
  std::array<std::vector<std::uint8_t>, 2> slab8;
  std::array<std::vector<std::uint16_t>, 2> slab16;
  auto compute = [&](std::uint64_t first, int b) {
    const std::uint64_t n = std::min(rows_per_slab, rows - first);
    if (type == ValueType::UInt8) {
      slab8[b].resize(n * d[0]);
      fill_rows(*field, d, first, n, slab8[b].data(), cores());
    } else {
      slab16[b].resize(n * d[0]);
      fill_rows(*field, d, first, n, slab16[b].data(), cores());
    }
  };
  auto emit = [&](std::uint64_t first, int b) {
    Slab s;
    s.first_row = first, s.rows = std::min(rows_per_slab, rows - first), s.row_length = d[0], s.ny = d[1], s.storage = type;
    if (type == ValueType::UInt8) s.data8 = slab8[b].data();
    else s.data16 = slab16[b].data();
    writer.add(s);
  };
  compute(0, 0);
  for (std::uint64_t first = 0, b = 0; first < rows; first += rows_per_slab, b ^= 1) {
    const std::uint64_t next = first + rows_per_slab;
    std::thread ahead;
    if (next < rows) ahead = std::thread(compute, next, int(b ^ 1));
    try {
      emit(first, int(b));
    } catch (...) {
      if (ahead.joinable()) ahead.join();
      throw;
    }
    if (ahead.joinable()) ahead.join();
  }
  return writer.finish();
}

}  // namespace volperf::volume
