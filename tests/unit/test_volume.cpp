// Volume readers, writers, statistics and generators, on files written at test time and on the shipped set.
#include <zlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "core/error.hpp"
#include "device/discovery.hpp"
#include "support.hpp"
#include "render/device_fit.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

using namespace volperf;
using namespace volperf::volume;
using test::TempDir;
using test::write_file;

namespace {

std::string bytes_of_u16(const std::vector<std::uint16_t>& values, bool big_endian) {
  std::string s;
  for (std::uint16_t v : values) {
    const char lo = char(v & 0xff), hi = char(v >> 8);
    s += big_endian ? std::string{hi, lo} : std::string{lo, hi};
  }
  return s;
}

std::string bytes_of_float(const std::vector<float>& values, bool big_endian) {
  std::string s(values.size() * 4, '\0');
  std::memcpy(s.data(), values.data(), s.size());
  if (big_endian)
    for (std::size_t i = 0; i < s.size(); i += 4) std::swap(s[i], s[i + 3]), std::swap(s[i + 1], s[i + 2]);
  return s;
}

std::string gzip(const std::string& data) {
  uLongf size = compressBound(uLong(data.size())) + 64;
  std::string out(size, '\0');
  z_stream z{};
  REQUIRE(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);  // gzip wrapper
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  REQUIRE(deflate(&z, Z_FINISH) == Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string shipped(const std::string& name) { return std::string(VOLPERF_SOURCE_DIR) + "/db/volumes/" + name; }

}  // namespace

TEST_CASE("every generator kind round-trips through .raw, .dat and .nhdr", "[volume]") {
  TempDir dir;
  for (const auto& kind : generator_kinds())
    for (ValueType type : {ValueType::UInt8, ValueType::UInt16}) {
      INFO(kind << " " << to_string(type));
      Volume v = generate(kind, {24, 20, 12}, 7, type);
      v.spacing = {0.5, 1.25, 2.0};
      const auto files = write_volume_set(v, dir.path().string(), kind + "_" + to_string(type));
      const Volume dat = load(files.dat), nhdr = load(files.nhdr);
      const Volume raw = load(files.raw, RawSpec{{24, 20, 12}, type, false, {1, 1, 1}});
      for (const Volume* r : {&dat, &nhdr, &raw}) {
        CHECK(r->dims == v.dims);
        CHECK(r->storage == type);
        CHECK(r->data8 == v.data8);
        CHECK(r->data16 == v.data16);
        CHECK(r->file_bytes == 24u * 20 * 12 * bytes_of(type));
        CHECK(r->value_max == v.value_max);
        CHECK(content_hash(*r) == content_hash(v));
      }
      CHECK(dat.format == "qvis");
      CHECK(nhdr.format == "nrrd");
      CHECK(raw.format == "raw");
      CHECK(dat.spacing == v.spacing);
      CHECK(nhdr.spacing == v.spacing);
      CHECK(nhdr.generator_kind == kind);
      CHECK(nhdr.generator_seed == 7);
    }
}

TEST_CASE("a big-endian uint16 file reads to the same values as its little-endian twin", "[volume]") {
  TempDir dir;
  std::vector<std::uint16_t> values(3 * 4 * 5);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = std::uint16_t(i * 1031 + 7);  // both bytes vary
  write_file(dir.file("le.raw"), bytes_of_u16(values, false));
  write_file(dir.file("be.raw"), bytes_of_u16(values, true));
  write_file(dir.file("le.dat"), "ObjectFileName: le.raw\nResolution: 3 4 5\nSliceThickness: 1 1 1\nFormat: USHORT\n");
  write_file(dir.file("be.dat"),
             "ObjectFileName: be.raw\nResolution: 3 4 5\nSliceThickness: 1 1 1\nFormat: USHORT\nEndianness: BIG\n");
  write_file(dir.file("be.nhdr"),
             "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 3 4 5\nendian: big\nencoding: raw\ndata file: be.raw\n");
  const Volume le = load(dir.file("le.dat"));
  REQUIRE(le.data16 == values);
  CHECK(load(dir.file("be.dat")).data16 == values);
  CHECK(load(dir.file("be.nhdr")).data16 == values);
  CHECK(load(dir.file("be.raw"), RawSpec{{3, 4, 5}, ValueType::UInt16, true, {1, 1, 1}}).data16 == values);
  CHECK(le.value_min == 7);
  CHECK(le.value_max == 59 * 1031 + 7);
}

TEST_CASE("NRRD and QVis headers for the same raw data load identically", "[volume]") {
  TempDir dir;
  std::string data(6 * 5 * 4, '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = char(i * 37 % 251);
  write_file(dir.file("d.raw"), data);
  write_file(dir.file("d.dat"), "ObjectFileName: d.raw\nTaggedFileName: ---\nResolution: 6 5 4\n"
                                "SliceThickness: 0.5 0.5 2\nFormat: UCHAR\nObjectModel: I\n");
  write_file(dir.file("d.nhdr"), "NRRD0005\n# a comment\ntype: unsigned char\ndimension: 3\nsizes: 6 5 4\n"
                                 "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\nencoding: raw\ndata file: d.raw\n");
  const Volume q = load(dir.file("d.dat")), n = load(dir.file("d.nhdr"));
  CHECK(q.dims == n.dims);
  CHECK(q.spacing == n.spacing);
  CHECK(n.spacing == std::array<double, 3>{0.5, 0.5, 2});
  CHECK(q.data8 == n.data8);
  CHECK(std::string(q.data8.begin(), q.data8.end()) == data);
  CHECK(content_hash(q) == content_hash(n));
  CHECK(q.file_bytes == n.file_bytes);
}

TEST_CASE("gzip and attached NRRD encodings, including multi-member gzip", "[volume]") {
  TempDir dir;
  const Volume v = generate("cloud", {16, 12, 10}, 3, ValueType::UInt16);
  const std::string bytes = bytes_of_u16(v.data16, false);
  write_raw_gzip(v, dir.file("v.raw.gz"));
  write_nrrd_header(v, dir.file("v.nhdr"), "v.raw.gz", "gzip");
  const Volume gz = load(dir.file("v.nhdr"));
  CHECK(gz.data16 == v.data16);
  CHECK(gz.encoding == "gzip");
  CHECK(gz.disk_bytes == std::filesystem::file_size(dir.file("v.raw.gz")));
  CHECK(gz.file_bytes == bytes.size());

  const std::string header = "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 16 12 10\nendian: little\n";
  write_file(dir.file("raw.nrrd"), header + "encoding: raw\n\n" + bytes);
  write_file(dir.file("gz.nrrd"), header + "encoding: gzip\n\n" + gzip(bytes));
  const std::size_t half = bytes.size() / 2;
  write_file(dir.file("two.nrrd"), header + "encoding: gzip\n\n" + gzip(bytes.substr(0, half)) + gzip(bytes.substr(half)));
  for (const char* f : {"raw.nrrd", "gz.nrrd", "two.nrrd"}) {
    INFO(f);
    CHECK(load(dir.file(f)).data16 == v.data16);
  }
  CHECK(load(dir.file("v.raw.gz"), RawSpec{{16, 12, 10}, ValueType::UInt16, false, {1, 1, 1}}).data16 == v.data16);
}

TEST_CASE("float data is mapped to uint16 over its range and NaN/Inf are refused", "[volume]") {
  TempDir dir;
  const std::vector<float> values = {-2.0f, 0.0f, 6.0f, 1.5f};
  for (bool big : {false, true}) {
    write_file(dir.file("f.raw"), bytes_of_float(values, big));
    const Volume v = load(dir.file("f.raw"), RawSpec{{4, 1, 1}, ValueType::Float32, big, {1, 1, 1}});
    CHECK(v.source_type == ValueType::Float32);
    CHECK(v.storage == ValueType::UInt16);
    CHECK(v.value_min == -2.0);
    CHECK(v.value_max == 6.0);
    CHECK(v.file_bytes == 16);
    // (f - min) / (max - min) * 65535, rounded: 0 -> 16383.75, 1.5 -> 28671.5625.
    CHECK(v.data16 == std::vector<std::uint16_t>{0, 16384, 65535, 28672});
  }
  write_file(dir.file("c.raw"), bytes_of_float({3.0f, 3.0f}, false));
  const Volume c = load(dir.file("c.raw"), RawSpec{{2, 1, 1}, ValueType::Float32, false, {1, 1, 1}});
  CHECK(c.data16 == std::vector<std::uint16_t>{0, 0});
  CHECK(c.value_min == 3.0);

  write_file(dir.file("n.raw"), bytes_of_float({1.0f, 2.0f, 3.0f, std::nanf(""), 1.0f, 1.0f}, false));
  write_file(dir.file("n.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 1 2\nendian: little\n"
                                 "encoding: raw\ndata file: n.raw\n");
  try {
    load(dir.file("n.nhdr"));
    FAIL("NaN accepted");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Input);
    CHECK(std::string(e.what()) == dir.file("n.nhdr") + ": float data in " + dir.file("n.raw") +
                                       " holds NaN at voxel (0, 0, 1)");
  }
  write_file(dir.file("i.raw"), bytes_of_float({1.0f, -INFINITY}, false));
  CHECK_THROWS_WITH(load(dir.file("i.raw"), RawSpec{{2, 1, 1}, ValueType::Float32, false, {1, 1, 1}}),
                    dir.file("i.raw") + ": float data holds -Inf at voxel (1, 0, 0)");
}

TEST_CASE("fill counts voxels strictly above the threshold, partial edge bricks count", "[volume]") {
  Volume v;
  v.dims = {20, 17, 3};  // bricks of 16: a 2 x 2 x 1 grid, three of them partial
  v.data8.assign(v.voxel_count(), 0);
  v.data8[v.index(0, 0, 0)] = 25;     // 25/255 < 0.1: noise
  v.data8[v.index(19, 16, 2)] = 26;   // 26/255 > 0.1: in the partial corner brick
  const VolumeStats s = compute_stats(v, 0.1, 16);
  CHECK(s.voxels_above == 1);
  CHECK(s.fill_fraction == Approx(1.0 / 1020));
  CHECK(s.bricks == std::array<std::uint32_t, 3>{2, 2, 1});
  CHECK(s.bricks_occupied == 1);
  CHECK(s.brick_occupancy == 0.25);
  CHECK(s.histogram[0] == 1018);
  CHECK(s.histogram[25] == 1);
  CHECK(s.histogram[26] == 1);
  const BrickGrid g = brick_maxima(v, 16);
  CHECK(g.max == std::vector<std::uint16_t>{25, 0, 0, 26});
  CHECK(compute_stats(v, 0.0).voxels_above == 2);

  Volume w;
  w.dims = {2, 1, 1};
  w.storage = ValueType::UInt16;
  w.data16 = {6553, 6554};  // floor(0.1 * 65535) = 6553 is not above the threshold
  CHECK(compute_stats(w, 0.1).voxels_above == 1);
  CHECK(compute_stats(w, 0.1).histogram[25] == 2);  // 6553 >> 8 = 6554 >> 8 = 25
  CHECK_THROWS_AS(compute_stats(w, 1.0), Error);
  CHECK_THROWS_AS(compute_stats(w, 0.1, 0), Error);
}

TEST_CASE("the shipped volumes have their file sizes and independently counted fill", "[volume]") {
  // Voxel counts above 25 (0.1 x 255) and occupied 16^3 bricks were counted with a separate Python script
  // from the gunzipped raw files.
  struct Expect {
    const char* file;
    std::uint32_t n;
    std::uint64_t above, bricks;
  };
  for (const Expect& e : {Expect{"neghip_64x64x64_uint8.nhdr", 64, 45767, 54},
                          Expect{"fuel_64x64x64_uint8.nhdr", 64, 4924, 16},
                          Expect{"hydrogen_atom_128x128x128_uint8.nhdr", 128, 61234, 80}}) {
    INFO(e.file);
    const Volume v = load(shipped(e.file));
    const std::uint64_t voxels = std::uint64_t(e.n) * e.n * e.n;
    CHECK(v.dims == std::array<std::uint32_t, 3>{e.n, e.n, e.n});
    CHECK(v.file_bytes == voxels);
    CHECK(v.encoding == "gzip");
    std::string gz = shipped(e.file);
    gz.replace(gz.size() - 5, 5, ".raw.gz");
    CHECK(v.disk_bytes == std::filesystem::file_size(gz));
    const VolumeStats s = compute_stats(v);
    CHECK(s.voxels_above == e.above);
    CHECK(s.fill_fraction == double(e.above) / double(voxels));
    CHECK(s.bricks_occupied == e.bricks);
  }
  CHECK(find_volumes(std::string(VOLPERF_SOURCE_DIR) + "/db/volumes").size() == 3);
}

TEST_CASE("generators are deterministic and have their designed character", "[volume]") {
  const std::array<std::uint32_t, 3> d{48, 48, 48};
  for (const auto& kind : generator_kinds()) CHECK(generate(kind, d, 5).data8 == generate(kind, d, 5).data8);
  CHECK(generate("phantom", d, 1).data8 != generate("phantom", d, 2).data8);
  CHECK(generate("cloud", d, 1).data8 != generate("cloud", d, 2).data8);

  const auto cloud = compute_stats(generate("cloud", d, 1));
  CHECK(cloud.fill_fraction == 1.0);
  CHECK(cloud.brick_occupancy == 1.0);
  const Volume phantom = generate("phantom", {64, 64, 64}, 1);
  const auto ps = compute_stats(phantom);
  CHECK(ps.fill_fraction > 0.1);
  CHECK(ps.fill_fraction < 0.35);
  CHECK(ps.brick_occupancy < 0.8);
  CHECK(phantom.normalized(0, 0, 0) < 0.05f);  // air corner: noise only
  const Volume shell = generate("shell", {64, 64, 64}, 1);
  const auto ss = compute_stats(shell);
  CHECK(ss.fill_fraction < 0.1);
  CHECK(ss.brick_occupancy > 0.5);  // thin, yet in most bricks: empty-space skipping gains little
  CHECK(shell.data8[shell.index(32, 32, 32)] == 0);

  // Sphere: exactly the voxels whose centres lie within the radius, about 4/3 pi r^3 of them.
  const Volume sphere = generate("sphere", {40, 36, 30}, 1);
  const double r = sphere_radius_voxels(sphere.dims);
  CHECK(r == 12.0);
  std::uint64_t inside = 0, wrong = 0;
  for (std::uint32_t z = 0; z < 30; ++z)
    for (std::uint32_t y = 0; y < 36; ++y)
      for (std::uint32_t x = 0; x < 40; ++x) {
        const double dx = x + 0.5 - 20, dy = y + 0.5 - 18, dz = z + 0.5 - 15;
        const bool in = dx * dx + dy * dy + dz * dz <= r * r;
        inside += in;
        wrong += sphere.data8[sphere.index(x, y, z)] != (in ? 255 : 0);
      }
  CHECK(wrong == 0);
  CHECK(double(inside) == Approx(4.0 / 3.0 * std::numbers::pi * r * r * r).epsilon(0.02));
}

TEST_CASE("Marschner-Lobb follows the paper's definition on the classic 41^3 lattice", "[volume]") {
  const Volume ml = generate("marschner-lobb", {41, 41, 41}, 1);
  // rho(x,y,z) = (1 - sin(pi z / 2) + alpha (1 + rho_r(r))) / (2 (1 + alpha)),
  // rho_r(r) = cos(2 pi f_M cos(pi r / 2)), f_M = 6, alpha = 0.25, on [-1, 1]^3.
  CHECK(ml.data8[ml.index(20, 20, 0)] == 255);  // x = y = 0, z = -1: (1 + 1 + 0.5) / 2.5 = 1
  CHECK(ml.data8[ml.index(20, 20, 40)] == 51);  // z = 1: 0.5 / 2.5 = 0.2
  for (auto [i, j, k] : {std::array<std::uint32_t, 3>{3, 17, 29}, {40, 0, 11}, {9, 33, 20}}) {
    const double x = -1 + i / 20.0, y = -1 + j / 20.0, z = -1 + k / 20.0;
    const double rho_r = std::cos(2 * std::numbers::pi * 6 * std::cos(std::numbers::pi * std::sqrt(x * x + y * y) / 2));
    const double rho = (1 - std::sin(std::numbers::pi * z / 2) + 0.25 * (1 + rho_r)) / 2.5;
    CHECK(ml.data8[ml.index(i, j, k)] == std::lround(rho * 255));
  }
}

TEST_CASE("the content hash depends on dims and type, not on the file", "[volume]") {
  Volume a = generate("cloud", {8, 8, 8}, 1), b = a;
  b.dims = {64, 8, 1};
  CHECK(content_hash(a) != content_hash(b));
  Volume c = a;
  c.source_type = ValueType::Float32;
  CHECK(content_hash(a) != content_hash(c));
  c = a;
  c.name = "other";
  c.source_path = "/elsewhere.nhdr";
  CHECK(content_hash(a) == content_hash(c));
  CHECK(content_hash(a).size() == 16);
}

TEST_CASE("check_fits_device names the volume, the limit and the device", "[volume]") {
  device::DeviceInfo d;  // a described device, not a rendering one: only the limits are read
  d.name = "Small GPU";
  d.image_support = true;
  d.image3d_max[0] = d.image3d_max[1] = d.image3d_max[2] = 2048;
  d.max_alloc_bytes = 4096;
  d.global_mem_bytes = 1 << 20;
  Volume tall;
  tall.source_path = "tall.nhdr";
  tall.dims = {1, 1, 4096};
  CHECK_THROWS_WITH(render::check_fits_device(tall, d),
                    "tall.nhdr: volume 1x1x4096 exceeds the 3D image limit 2048x2048x2048 of device 'Small GPU' (0:0)");
  render::check_fits_device(tall, d, false);  // a buffer-based renderer only needs the allocation
  Volume big;
  big.name = "cloud";
  big.dims = {16, 16, 16};
  big.storage = ValueType::UInt16;
  try {
    render::check_fits_device(big, d);
    FAIL("an 8192-byte volume fitted a 4096-byte allocation");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Input);
    CHECK(std::string(e.what()) == "cloud: volume 16x16x16 needs 8192 bytes as uint16 but device 'Small GPU' "
                                   "(0:0) allows at most 4096 bytes in one allocation");
  }
}
