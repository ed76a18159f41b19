// Writers for generated volumes: the compact voxels as .raw (or gzip) and QVis / NRRD headers for them.
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <filesystem>

#include "core/error.hpp"
#include "core/output.hpp"
#include "volume/io.hpp"

namespace volperf::volume {

namespace {

// Shortest text that reads back to the same double.
std::string number(double value) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, end);
}

std::string triple(const std::array<double, 3>& v) { return number(v[0]) + " " + number(v[1]) + " " + number(v[2]); }

std::string triple(const std::array<std::uint32_t, 3>& v) {
  return std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]);
}

std::vector<std::uint8_t> storage_bytes(const Volume& v, bool big_endian) {
  if (v.storage == ValueType::UInt8) return v.data8;
  std::vector<std::uint8_t> bytes(v.data16.size() * 2);
  for (std::size_t i = 0; i < v.data16.size(); ++i) {
    const std::uint16_t w = v.data16[i];
    bytes[2 * i + (big_endian ? 1 : 0)] = std::uint8_t(w & 0xff);
    bytes[2 * i + (big_endian ? 0 : 1)] = std::uint8_t(w >> 8);
  }
  return bytes;
}

void write_text(const std::string& path, const std::string& text) {
  output::write_file(path, text);
}

}  // namespace

void write_raw(const Volume& v, const std::string& path, bool big_endian) {
  const auto bytes = storage_bytes(v, big_endian);
  output::write_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void write_raw_gzip(const Volume& v, const std::string& path) {
  const auto bytes = storage_bytes(v, false);
  gzFile gz = gzopen(path.c_str(), "wb9");
  if (!gz) throw Error(ErrorKind::Runtime, at(path, "cannot write"));
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < bytes.size()) {
    const unsigned n = unsigned(std::min<std::size_t>(bytes.size() - done, 1u << 30));
    ok = gzwrite(gz, bytes.data() + done, n) == int(n);
    done += n;
  }
  if (gzclose(gz) != Z_OK || !ok) throw Error(ErrorKind::Runtime, at(path, "cannot write gzip data"));
}

void write_qvis_header(const Volume& v, const std::string& dat_path, const std::string& raw_name, bool big_endian) {
  std::string text = "ObjectFileName: " + raw_name + "\nResolution: " + triple(v.dims) +
                     "\nSliceThickness: " + triple(v.spacing) +
                     "\nFormat: " + (v.storage == ValueType::UInt8 ? "UCHAR" : "USHORT") + "\n";
  if (big_endian) text += "Endianness: BIG\n";
  write_text(dat_path, text);
}

void write_nrrd_header(const Volume& v, const std::string& nhdr_path, const std::string& data_name,
                       const std::string& encoding, bool big_endian) {
  std::string text = "NRRD0004\n# written by volperf\ntype: " + to_string(v.storage) +
                     "\ndimension: 3\nsizes: " + triple(v.dims) + "\nspacings: " + triple(v.spacing) +
                     "\nendian: " + (big_endian ? "big" : "little") + "\nencoding: " + encoding +
                     "\ndata file: " + data_name + "\n";
  if (!v.generator_kind.empty())
    text += "volperf_generator:=" + v.generator_kind + " seed=" + std::to_string(v.generator_seed) + "\n";
  write_text(nhdr_path, text);
}

WrittenSet write_volume_set(const Volume& v, const std::string& dir, const std::string& stem) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ErrorKind::Runtime, at(dir, "cannot create directory: " + ec.message()));
  const auto base = std::filesystem::path(dir) / stem;
  WrittenSet set{base.string() + ".raw", base.string() + ".dat", base.string() + ".nhdr"};
  write_raw(v, set.raw);
  write_qvis_header(v, set.dat, stem + ".raw");
  write_nrrd_header(v, set.nhdr, stem + ".raw");
  return set;
}

}  // namespace volperf::volume
