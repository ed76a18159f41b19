#pragma once
// Internal to src/volume: a raw voxel file written slab by slab (by the generators and the resampler), and
// the .dat and .nhdr headers that describe it once it is complete.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "core/output.hpp"
#include "volume/io.hpp"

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

// DIR/STEM.dat and DIR/STEM.nhdr for the raw file DIR/STEM.raw of `volume`; their paths into `files`.
inline void write_headers(const Volume& volume, const std::string& dir, const std::string& stem, WrittenSet& files) {
  files.dat = (std::filesystem::path(dir) / (stem + ".dat")).string();
  files.nhdr = (std::filesystem::path(dir) / (stem + ".nhdr")).string();
  write_qvis_header(volume, files.dat, stem + ".raw");
  write_nrrd_header(volume, files.nhdr, stem + ".raw");
}

}  // namespace volperf::volume::detail
