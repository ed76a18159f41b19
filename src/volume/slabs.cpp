// The voxels a checked header promises, raw or gzip, slab by slab; what is wrong with a file is said the way
// every volume reader says it (the header file named, what was expected, what was found).
#include "volume/slabs.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "volume/header_parsing.hpp"
#include "volume/raw_writer.hpp"

namespace volperf::volume {

namespace {

namespace fs = std::filesystem;

constexpr bool host_big_endian = std::endian::native == std::endian::big;

std::string expected_text(const Header& h) {
  return "expected " + std::to_string(h.voxel_bytes()) + " bytes (" + detail::describe(h) + ")";
}

bool attached(const Header& h) { return h.data_path == h.header_path && h.format == "nrrd"; }

// The header the user named, with the data file when that is another file.
std::string data_clause(const Header& h) { return h.data_path == h.header_path ? "" : " in " + h.data_path; }

// Appended piece by piece: GCC 12 at -O3 warns falsely (-Wrestrict) on "(" + std::to_string(x) here.
std::string voxel_position(const Header& h, std::uint64_t i) {
  const std::uint64_t x = i % h.dims[0], y = (i / h.dims[0]) % h.dims[1], z = i / (std::uint64_t(h.dims[0]) * h.dims[1]);
  std::string out = "(";
  out.append(std::to_string(x)).append(", ").append(std::to_string(y)).append(", ").append(std::to_string(z));
  return out.append(")");
}

struct File {
  std::FILE* f = nullptr;
  explicit File(const std::string& path) : f(std::fopen(path.c_str(), "rb")) {}
  ~File() {
    if (f) std::fclose(f);
  }
};

}  // namespace

// Exactly the header's voxel bytes, in order: read(out, n) delivers n more or fails; finish() checks that the
// data ends where the header says.
class SlabReader::Source {
 public:
  virtual ~Source() = default;
  virtual void read(std::uint8_t* out, std::uint64_t bytes) = 0;
  virtual void finish() = 0;
};

namespace {

class RawSource final : public SlabReader::Source {
 public:
  RawSource(const Header& h, std::uint64_t file_size, std::uint64_t& disk_bytes) : h_(h), file_(h.data_path) {
    const std::uint64_t expected = h.voxel_bytes();
    std::uint64_t offset = h.data_offset;
    if (h.data_at_end) offset = file_size >= expected ? file_size - expected : 0;
    const std::uint64_t available = file_size > offset ? file_size - offset : 0;
    if (available != expected) {
      const std::string found = ", found " + std::to_string(available);
      if (attached(h) && available < expected)
        fail_input(h.header_path, "truncated data: " + expected_text(h) + " after the header" + found);
      const std::string what = h.format == "raw" ? "does not match --dims/--type" : "does not match the header";
      fail_input(h.header_path, "size " + what + ": " + expected_text(h) + data_clause(h) + found);
    }
    if (!file_.f || fseeko(file_.f, off_t(offset), SEEK_SET) != 0)
      fail_input(h.header_path, "cannot read " + h.data_path + ": " + std::strerror(errno));
    disk_bytes = expected;
  }

  void read(std::uint8_t* out, std::uint64_t bytes) override {
    while (bytes > 0) {
      const std::size_t got = std::fread(out, 1, std::size_t(bytes), file_.f);
      read_ += got;
      if (got == 0)
        fail_input(h_.header_path, "truncated data: " + expected_text(h_) + data_clause(h_) + ", read " +
                                       std::to_string(read_));
      out += got;
      bytes -= got;
    }
  }
  void finish() override {}

 private:
  const Header& h_;
  File file_;
  std::uint64_t read_ = 0;
};

class GzipSource final : public SlabReader::Source {
 public:
  GzipSource(const Header& h, std::uint64_t file_size, std::uint64_t& disk_bytes)
      : h_(h), file_(h.data_path), source_("gzip data" + data_clause(h)), chunk_(1 << 20) {
    if (!file_.f || fseeko(file_.f, off_t(h.data_offset), SEEK_SET) != 0)
      fail_input(h.header_path, "cannot read " + h.data_path + ": " + std::strerror(errno));
    disk_bytes = file_size > h.data_offset ? file_size - h.data_offset : 0;
    // 15 + 32: accept gzip and zlib streams alike (both occur in files labelled gzip).
    if (inflateInit2(&z_, 15 + 32) != Z_OK) throw Error(ErrorKind::Runtime, "zlib inflateInit2 failed");
  }
  ~GzipSource() override { inflateEnd(&z_); }

  void read(std::uint8_t* out, std::uint64_t bytes) override {
    while (bytes > 0) {
      const uInt want = uInt(std::min<std::uint64_t>(bytes, 1u << 30));
      z_.next_out = out;
      z_.avail_out = want;
      while (z_.avail_out > 0 && step(false)) {
      }
      const uInt wrote = want - z_.avail_out;
      produced_ += wrote;
      if (z_.avail_out > 0) {
        if (!ended_)
          fail_input(h_.header_path, "truncated " + source_ + ": the stream ends after " + std::to_string(produced_) +
                                         " of " + std::to_string(h_.voxel_bytes()) + " expected bytes");
        fail_input(h_.header_path, "size does not match the header: " + expected_text(h_) + ", " + source_ +
                                       " holds " + std::to_string(produced_));
      }
      out += wrote;
      bytes -= wrote;
    }
  }

  // Every voxel byte was delivered: the stream must end now (bytes after a complete stream are not voxels).
  void finish() override {
    std::uint8_t spare[64];
    for (;;) {
      z_.next_out = spare;
      z_.avail_out = sizeof spare;
      if (!step(true)) break;
      if (z_.avail_out != sizeof spare)
        fail_input(h_.header_path, "size does not match the header: " + expected_text(h_) + ", " + source_ +
                                       " holds more");
    }
    if (!ended_)
      fail_input(h_.header_path, "truncated " + source_ + ": the stream ends after " + std::to_string(produced_) +
                                     " of " + std::to_string(h_.voxel_bytes()) + " expected bytes");
  }

 private:
  // One inflate call into z_.next_out; false when no more progress is possible (input exhausted, or the stream
  // ended with all voxels delivered). A further gzip member continues the data.
  bool step(bool all_delivered) {
    if (z_.avail_in == 0) {
      z_.next_in = chunk_.data();
      z_.avail_in = uInt(std::fread(chunk_.data(), 1, chunk_.size(), file_.f));
      if (z_.avail_in == 0) return false;
    }
    if (ended_) {
      if (all_delivered) return false;
      inflateReset(&z_);
      ended_ = false;
    }
    const uInt before = z_.avail_out, before_in = z_.avail_in;
    const int rc = inflate(&z_, Z_NO_FLUSH);
    if (rc == Z_BUF_ERROR && z_.avail_out == before && z_.avail_in == before_in) return false;
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR)
      fail_input(h_.header_path, "corrupt " + source_ + ": " + (z_.msg ? z_.msg : "inflate failed"));
    if (rc == Z_STREAM_END) ended_ = true;
    return true;
  }

  const Header& h_;
  File file_;
  std::string source_;
  std::vector<std::uint8_t> chunk_;
  z_stream z_{};
  bool ended_ = false;
  std::uint64_t produced_ = 0;
};

std::unique_ptr<SlabReader::Source> open_source(const Header& h, std::uint64_t& disk_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(h.data_path, ec);
  if (ec) fail_input(h.header_path, "cannot read " + h.data_path + ": " + ec.message());
  if (h.encoding == "gzip") return std::make_unique<GzipSource>(h, size, disk_bytes);
  return std::make_unique<RawSource>(h, size, disk_bytes);
}

float float_at(const std::uint8_t* bytes, std::uint64_t i, bool swap) {
  std::uint32_t w;
  std::memcpy(&w, bytes + 4 * i, 4);
  if (swap) w = __builtin_bswap32(w);
  return std::bit_cast<float>(w);
}

}  // namespace

Slab whole_volume(const Volume& v) {
  Slab s;
  s.rows = std::uint64_t(v.dims[1]) * v.dims[2];
  s.row_length = v.dims[0];
  s.ny = v.dims[1];
  s.storage = v.storage;
  if (v.storage == ValueType::UInt8) s.data8 = v.data8.data();
  else s.data16 = v.data16.data();
  return s;
}

SlabReader::SlabReader(const Header& h, std::uint64_t slab_bytes)
    : header_(h), storage_(h.type == ValueType::UInt8 ? ValueType::UInt8 : ValueType::UInt16) {
  const std::uint64_t row_bytes = std::uint64_t(h.dims[0]) * bytes_of(h.type);
  rows_total_ = std::uint64_t(h.dims[1]) * h.dims[2];
  rows_per_slab_ = std::uint32_t(std::clamp<std::uint64_t>(slab_bytes / std::max<std::uint64_t>(row_bytes, 1), 1,
                                                           std::min<std::uint64_t>(rows_total_, 1u << 30)));
  if (h.type == ValueType::Float32) float_range();
  source_ = open_source(header_, disk_bytes_);
}

SlabReader::~SlabReader() = default;

// The first pass over float data: its range, which maps it to uint16, and the check that every value is finite.
void SlabReader::float_range() {
  std::uint64_t disk = 0;
  auto source = open_source(header_, disk);
  const bool swap = header_.big_endian != host_big_endian;
  const std::uint64_t row_values = header_.dims[0];
  std::vector<std::uint8_t> bytes(rows_per_slab_ * row_values * 4);
  float lo = INFINITY, hi = -INFINITY;
  for (std::uint64_t row = 0; row < rows_total_; row += rows_per_slab_) {
    const std::uint64_t n = std::min<std::uint64_t>(rows_per_slab_, rows_total_ - row) * row_values;
    source->read(bytes.data(), n * 4);
    for (std::uint64_t i = 0; i < n; ++i) {
      const float f = float_at(bytes.data(), i, swap);
      if (!std::isfinite(f)) {
        const std::string what = std::isnan(f) ? "NaN" : f > 0 ? "Inf" : "-Inf";
        fail_input(header_.header_path, "float data" + data_clause(header_) + " holds " + what + " at voxel " +
                                            voxel_position(header_, row * row_values + i));
      }
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
  }
  source->finish();
  value_min_ = lo;
  value_max_ = hi;
  float_lo_ = lo;
  // A constant field maps to 0; otherwise min -> 0 and max -> 65535, rounded to nearest.
  float_scale_ = hi > lo ? 65535.0 / (double(hi) - double(lo)) : 0.0;
}

bool SlabReader::next(Slab& s, void* into) {
  if (next_row_ >= rows_total_) return false;
  const std::uint64_t rows = std::min<std::uint64_t>(rows_per_slab_, rows_total_ - next_row_);
  const std::uint64_t n = std::uint64_t(rows) * header_.dims[0];
  s.first_row = next_row_;
  s.rows = rows;
  s.row_length = header_.dims[0];
  s.ny = header_.dims[1];
  s.storage = storage_;
  s.data8 = nullptr;
  s.data16 = nullptr;
  if (header_.type == ValueType::UInt8) {
    std::uint8_t* out = static_cast<std::uint8_t*>(into);
    if (!out) {
      values8_.resize(std::uint64_t(rows_per_slab_) * header_.dims[0]);
      out = values8_.data();
    }
    source_->read(out, n);
    detail::widen_range(out, n, seen_min_, seen_max_);
    s.data8 = out;
  } else {
    std::uint16_t* out = static_cast<std::uint16_t*>(into);
    if (!out) {
      values16_.resize(std::uint64_t(rows_per_slab_) * header_.dims[0]);
      out = values16_.data();
    }
    if (header_.type == ValueType::UInt16) {
      source_->read(reinterpret_cast<std::uint8_t*>(out), n * 2);
      if (header_.big_endian != host_big_endian)
        for (std::uint64_t i = 0; i < n; ++i) out[i] = std::uint16_t((out[i] >> 8) | (out[i] << 8));
      detail::widen_range(out, n, seen_min_, seen_max_);
    } else {
      bytes_.resize(std::uint64_t(rows_per_slab_) * header_.dims[0] * 4);
      source_->read(bytes_.data(), n * 4);
      const bool swap = header_.big_endian != host_big_endian;
      for (std::uint64_t i = 0; i < n; ++i)
        out[i] = std::uint16_t(std::lround((double(float_at(bytes_.data(), i, swap)) - float_lo_) * float_scale_));
    }
    s.data16 = out;
  }
  next_row_ += rows;
  if (next_row_ == rows_total_) {
    source_->finish();
    if (header_.type != ValueType::Float32) {
      value_min_ = double(seen_min_);
      value_max_ = double(seen_max_);
    }
  }
  return true;
}

}  // namespace volperf::volume
