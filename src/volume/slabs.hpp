#pragma once
// Reading a volume file in slabs of whole rows, in bounded memory: every pass over a file (loading it,
// its statistics, its content hash, the work pre-pass) goes through SlabReader, so a volume larger than
// the host's memory can be checked and summarised, and a loaded volume is exactly the streamed one.
#include <cstdint>
#include <memory>
#include <vector>

#include "volume/io.hpp"

namespace volperf::volume {

// Rows r .. r + rows - 1 of the volume (row r is y = r % ny of slice z = r / ny, x fastest), as compact
// values: uint8, or uint16 in host order (float sources mapped to uint16 over their range, as load does).
struct Slab {
  std::uint64_t first_row = 0;
  std::uint64_t rows = 0;
  std::uint32_t row_length = 0;  // nx
  std::uint32_t ny = 0;          // rows per slice
  ValueType storage = ValueType::UInt8;
  const std::uint8_t* data8 = nullptr;    // storage == UInt8: rows * row_length values
  const std::uint16_t* data16 = nullptr;  // storage == UInt16

  std::uint64_t values() const { return std::uint64_t(rows) * row_length; }
  std::uint32_t y_of(std::uint64_t row) const { return std::uint32_t(row % ny); }
  std::uint32_t z_of(std::uint64_t row) const { return std::uint32_t(row / ny); }
};

// A volume in memory as one slab of all its rows.
Slab whole_volume(const Volume& volume);

// Memory a reader keeps besides the caller's: about this much per slab (at least one row).
inline constexpr std::uint64_t default_slab_bytes = std::uint64_t(16) << 20;

class SlabReader {
 public:
  // Opens the data file of a checked header (volume::read_header). A raw file whose size does not match the
  // header fails here; gzip data fails when it is read (next or finish). Float data is read twice: once here
  // for its range (NaN and Inf are bad input), once to map it. Throws Error(Input) naming the header file.
  explicit SlabReader(const Header& header, std::uint64_t slab_bytes = default_slab_bytes);
  ~SlabReader();
  SlabReader(const SlabReader&) = delete;
  SlabReader& operator=(const SlabReader&) = delete;

  const Header& header() const { return header_; }
  ValueType storage() const { return storage_; }
  std::uint32_t rows_per_slab() const { return rows_per_slab_; }

  // The next slab in `slab`, held by the reader until the next call; false after the last row (the data
  // was then checked to end there). `into`, when given, receives the values instead (rows_per_slab() rows).
  bool next(Slab& slab, void* into = nullptr);

  // After the last slab: the value range of the source (uint: of the values read; float: of the floats),
  // and the bytes the voxels took on disk (the compressed size for gzip).
  double value_min() const { return value_min_; }
  double value_max() const { return value_max_; }
  std::uint64_t disk_bytes() const { return disk_bytes_; }

  class Source;  // raw or gzip bytes (slabs.cpp)

 private:
  void float_range();

  Header header_;
  ValueType storage_;
  std::uint32_t rows_per_slab_ = 1;
  std::uint64_t rows_total_ = 0, next_row_ = 0, disk_bytes_ = 0;
  std::unique_ptr<Source> source_;
  std::vector<std::uint8_t> bytes_;  // source bytes of one slab (float, byte-swapped uint16)
  std::vector<std::uint8_t> values8_;
  std::vector<std::uint16_t> values16_;
  double value_min_ = 0, value_max_ = 0;
  double float_lo_ = 0, float_scale_ = 0;  // float -> uint16 mapping
  std::uint64_t seen_min_ = ~std::uint64_t(0), seen_max_ = 0;
};

}  // namespace volperf::volume
