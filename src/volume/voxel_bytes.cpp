// Reads exactly the voxel bytes a header promises, raw or gzip, or fails saying what the file holds.
#include <zlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "volume/header_parsing.hpp"
#include "volume/voxel_bytes.hpp"

namespace volperf::volume::detail {

namespace {

namespace fs = std::filesystem;

std::string expected_text(const Header& h) {
  return "expected " + std::to_string(h.voxel_bytes()) + " bytes (" + describe(h) + ")";
}

bool attached(const Header& h) { return h.data_path == h.header_path && h.format == "nrrd"; }

// The header the user named, with the data file when that is another file.
std::string data_clause(const Header& h) { return h.data_path == h.header_path ? "" : " in " + h.data_path; }

std::vector<std::uint8_t> read_raw(const Header& h, std::uint64_t file_size, std::uint64_t& disk_bytes) {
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
  std::ifstream in(h.data_path, std::ios::binary);
  in.seekg(std::streamoff(offset));
  std::vector<std::uint8_t> bytes(expected);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(expected));
  if (std::uint64_t(in.gcount()) != expected)
    fail_input(h.header_path, "truncated data: " + expected_text(h) + data_clause(h) + ", read " +
                                  std::to_string(in.gcount()));
  disk_bytes = expected;
  return bytes;
}

class Inflater {
 public:
  Inflater() {
    // 15 + 32: accept gzip and zlib streams alike (both occur in files labelled gzip).
    if (inflateInit2(&z_, 15 + 32) != Z_OK) throw Error(ErrorKind::Runtime, "zlib inflateInit2 failed");
  }
  ~Inflater() { inflateEnd(&z_); }
  z_stream& z() { return z_; }

 private:
  z_stream z_{};
};

std::vector<std::uint8_t> read_gzip(const Header& h, std::uint64_t file_size, std::uint64_t& disk_bytes) {
  const std::uint64_t expected = h.voxel_bytes();
  std::ifstream in(h.data_path, std::ios::binary);
  in.seekg(std::streamoff(h.data_offset));
  disk_bytes = file_size > h.data_offset ? file_size - h.data_offset : 0;
  // The buffer grows with the data, so a header promising more than a small file holds fails on the data,
  // not on allocating what the header claims.
  std::vector<std::uint8_t> out(std::min<std::uint64_t>(expected, 64u << 20)), chunk(1 << 20);
  std::uint8_t spare[64];
  Inflater inflater;
  z_stream& z = inflater.z();
  z.next_out = out.data();
  z.avail_out = 0;
  std::uint64_t produced = 0;
  bool ended = false;
  const std::string source = "gzip data" + data_clause(h);
  for (;;) {
    if (z.avail_in == 0) {
      in.read(reinterpret_cast<char*>(chunk.data()), std::streamsize(chunk.size()));
      z.next_in = chunk.data();
      z.avail_in = uInt(in.gcount());
      if (z.avail_in == 0) break;
    }
    if (ended) {
      if (produced == expected) break;  // bytes after a complete stream are not voxels
      inflateReset(&z);  // a further gzip member continues the data
      ended = false;
    }
    // Output goes to the voxel buffer until it is full, then to a scratch buffer to detect excess.
    const bool full = produced == expected;
    if (!full && produced == out.size()) out.resize(std::min<std::uint64_t>(expected, 2 * out.size()));
    z.next_out = full ? spare : out.data() + produced;
    z.avail_out = full ? uInt(sizeof spare) : uInt(std::min<std::uint64_t>(out.size() - produced, 1u << 30));
    const uInt before = z.avail_out, before_in = z.avail_in;
    const int rc = inflate(&z, Z_NO_FLUSH);
    const uInt wrote = before - z.avail_out;
    if (rc == Z_BUF_ERROR && wrote == 0 && z.avail_in == before_in) break;  // no progress possible
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR)
      fail_input(h.header_path, "corrupt " + source + ": " + (z.msg ? z.msg : "inflate failed"));
    if (full && wrote > 0)
      fail_input(h.header_path, "size does not match the header: " + expected_text(h) + ", " + source +
                                    " holds more");
    produced += full ? 0 : wrote;
    if (rc == Z_STREAM_END) ended = true;
  }
  if (!ended)
    fail_input(h.header_path, "truncated " + source + ": the stream ends after " + std::to_string(produced) +
                                  " of " + std::to_string(expected) + " expected bytes");
  if (produced != expected)
    fail_input(h.header_path, "size does not match the header: " + expected_text(h) + ", " + source +
                                  " holds " + std::to_string(produced));
  return out;
}

}  // namespace

std::vector<std::uint8_t> read_voxel_bytes(const Header& h, std::uint64_t& disk_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(h.data_path, ec);
  if (ec) fail_input(h.header_path, "cannot read " + h.data_path + ": " + ec.message());
  return h.encoding == "gzip" ? read_gzip(h, size, disk_bytes) : read_raw(h, size, disk_bytes);
}

}  // namespace volperf::volume::detail
