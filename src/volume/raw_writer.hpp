#pragma once
// Internal to src/volume: a raw voxel file written slab by slab (by the generators and the resampler), and
// the volume set (.raw, .dat, .nhdr) it completes.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/output.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/slabs.hpp"
#include "volume/stats.hpp"

namespace volperf::volume::detail {

// The raw file written slab by slab; removed again when anything fails before close(), so a full disk leaves
// no half-written volume behind.
class RawWriter {
 public:
  explicit RawWriter(std::string path) : path_(std::move(path)), file_(output::open_file(path_)) {}
  ~RawWriter() {
    if (!file_) return;
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  void write(const void* data, std::size_t bytes) {
    errno = 0;
    if (std::fwrite(data, 1, bytes, file_) != bytes)
      throw Error(ErrorKind::Runtime, path_ + ": cannot write: " + (errno ? std::strerror(errno) : "write error"));
  }
  void close() {
    std::FILE* f = file_;
    file_ = nullptr;
    try {
      output::close_file(f, path_);
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(path_, ec);
      throw;
    }
  }

 private:
  std::string path_;
  std::FILE* file_;
};

// lo/hi widened to the range of n values (min/max loops the compiler vectorises at -O3;
// std::minmax_element is not).
template <class T>
void widen_range(const T* values, std::uint64_t n, std::uint64_t& lo, std::uint64_t& hi) {
  T a = std::numeric_limits<T>::max(), b = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    a = std::min(a, values[i]);
    b = std::max(b, values[i]);
  }
  lo = std::min<std::uint64_t>(lo, a);
  hi = std::max<std::uint64_t>(hi, b);
}

// A volume written slab by slab as DIR/STEM.raw (little-endian compact values, in order), its content hash and
// value range taken on the way, and STEM.dat and STEM.nhdr written when it is complete (finish). The raw file
// is removed when finish is not reached.
class VolumeSetWriter {
 public:
  // `volume`: the descriptor the headers describe (dims, spacing, storage, generator); value range set here.
  VolumeSetWriter(Volume volume, const std::string& dir, std::string stem)
      : volume_(std::move(volume)), dir_(dir), stem_(std::move(stem)), raw_(open(dir, stem_)),
        hasher_(volume_.dims, volume_.source_type, volume_.storage), start_(std::chrono::steady_clock::now()) {}

  void add(const Slab& slab) {
    if (slab.storage == ValueType::UInt8) {
      widen_range(slab.data8, slab.values(), lo_, hi_);
      raw_.write(slab.data8, slab.values());
    } else {
      widen_range(slab.data16, slab.values(), lo_, hi_);
      raw_.write(slab.data16, slab.values() * 2);  // little-endian on the hosts volperf builds for
    }
    hasher_.add(slab);
  }

  GeneratedFiles finish() {
    raw_.close();
    volume_.value_min = double(lo_), volume_.value_max = double(hi_);
    GeneratedFiles out;
    out.files.raw = (std::filesystem::path(dir_) / (stem_ + ".raw")).string();
    out.files.dat = (std::filesystem::path(dir_) / (stem_ + ".dat")).string();
    out.files.nhdr = (std::filesystem::path(dir_) / (stem_ + ".nhdr")).string();
    write_qvis_header(volume_, out.files.dat, stem_ + ".raw");
    write_nrrd_header(volume_, out.files.nhdr, stem_ + ".raw");
    out.content_hash = hasher_.finish();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return out;
  }

 private:
  static std::string open(const std::string& dir, const std::string& stem) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(ErrorKind::Runtime, at(dir, "cannot create directory: " + ec.message()));
    return (std::filesystem::path(dir) / (stem + ".raw")).string();
  }

  Volume volume_;
  std::string dir_, stem_;
  RawWriter raw_;
  ContentHasher hasher_;
  std::chrono::steady_clock::time_point start_;
  std::uint64_t lo_ = ~std::uint64_t(0), hi_ = 0;
};

}  // namespace volperf::volume::detail
