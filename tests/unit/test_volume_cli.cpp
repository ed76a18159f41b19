// volperf volumes through the real binary: exact error messages and exit codes, inspect, generate, add.
#include <zlib.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "collect/records.hpp"
#include "store/database.hpp"
#include "store/volumes.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

using namespace volperf;
using nlohmann::json;
using test::read_file;
using test::run_volperf;
using test::TempDir;
using test::write_file;
using volume::ValueType;
using volume::Volume;

namespace {

std::string gzip_file_bytes(const std::string& data) {
  uLongf size = compressBound(uLong(data.size())) + 64;
  std::string out(size, '\0');
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string noisy_bytes(std::size_t n) {  // poorly compressible, so a cut gzip stream is really cut short
  std::string s(n, '\0');
  std::uint32_t x = 12345;
  for (auto& c : s) c = char((x = x * 1664525u + 1013904223u) >> 24);
  return s;
}

std::string nhdr(const std::string& sizes, const std::string& data_file, const std::string& encoding = "raw") {
  return "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding +
         "\ndata file: " + data_file + "\n";
}

std::string dat(const std::string& raw, const std::string& res, const std::string& format = "UCHAR") {
  return "ObjectFileName: " + raw + "\nResolution: " + res + "\nSliceThickness: 1 1 1\nFormat: " + format + "\n";
}

// Runs inspect and checks exit 3, no output and exactly this one-line error.
void expect_input_error(const std::string& args, const std::string& message) {
  INFO(args);
  const auto r = run_volperf("volumes inspect " + args);
  CHECK(r.exit_code == 3);
  CHECK(r.out.empty());
  CHECK(r.err == "volperf: error: " + message + "\n");
}

std::string shipped_dir() { return std::string(VOLPERF_SOURCE_DIR) + "/db/volumes"; }

}  // namespace

TEST_CASE("each bad volume file gives its exact message and exit 3", "[volume][cli]") {
  TempDir dir;
  const std::string d = dir.path().string() + "/";
  write_file(d + "a.raw", std::string(60, '\1'));
  write_file(d + "a.dat", dat("a.raw", "4 4 4"));
  expect_input_error(d + "a.dat", d + "a.dat: size does not match the header: expected 64 bytes (4x4x4 uint8) in " +
                                      d + "a.raw, found 60");
  write_file(d + "long.raw", std::string(70, '\1'));
  write_file(d + "long.nhdr", nhdr("4 4 4", "long.raw"));
  expect_input_error(d + "long.nhdr", d + "long.nhdr: size does not match the header: expected 64 bytes (4x4x4 "
                                          "uint8) in " + d + "long.raw, found 70");
  write_file(d + "t.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" + std::string(10, '\2'));
  expect_input_error(d + "t.nrrd", d + "t.nrrd: truncated data: expected 64 bytes (4x4x4 uint8) after the header, found 10");

  write_file(d + "x.raw", std::string(64, '\0'));
  expect_input_error(d + "x.raw --dims 4 4 4 --type uint16",
                     d + "x.raw: size does not match --dims/--type: expected 128 bytes (4x4x4 uint16), found 64");
  write_file(d + "v.xyz", "whatever");
  expect_input_error(d + "v.xyz", d + "v.xyz: unknown volume format '.xyz'; expected .dat, .nhdr, .nrrd, or a raw "
                                      "file with --dims and --type");
  write_file(d + "f.dat", dat("a.raw", "4 4 4", "INT"));
  expect_input_error(d + "f.dat", d + "f.dat:4: unknown Format 'INT'; expected UCHAR, USHORT or FLOAT");
  write_file(d + "e.nhdr", nhdr("4 4 4", "a.raw", "bzip2"));
  expect_input_error(d + "e.nhdr", d + "e.nhdr:5: unsupported NRRD encoding 'bzip2'; expected raw or gzip");
  write_file(d + "m.dat", dat("nothere.raw", "4 4 4"));
  expect_input_error(d + "m.dat", d + "m.dat: missing raw file " + d + "nothere.raw");
  expect_input_error(d + "nope.dat", d + "nope.dat: does not exist");
  write_file(d + "z.dat", dat("a.raw", "0 4 4"));
  expect_input_error(d + "z.dat", d + "z.dat:2: zero dimension 0x4x4 in Resolution");
  write_file(d + "big.dat", dat("a.raw", "100000 4 4"));
  expect_input_error(d + "big.dat", d + "big.dat:2: absurd dimensions 100000x4x4 in Resolution (at most 65536 per "
                                        "axis and 2^36 voxels)");
  write_file(d + "huge.nhdr", nhdr("65536 65536 65536", "a.raw"));
  expect_input_error(d + "huge.nhdr", d + "huge.nhdr:4: absurd dimensions 65536x65536x65536 in sizes (at most 65536 "
                                          "per axis and 2^36 voxels)");
  const float nan_data[3] = {1.0f, 2.0f, std::numeric_limits<float>::quiet_NaN()};
  write_file(d + "n.raw", std::string(reinterpret_cast<const char*>(nan_data), sizeof nan_data));
  expect_input_error(d + "n.raw --dims 3 1 1 --type float", d + "n.raw: float data holds NaN at voxel (2, 0, 0)");
}

TEST_CASE("truncated, oversized and corrupt gzip data are refused", "[volume][cli]") {
  TempDir dir;
  const std::string d = dir.path().string() + "/";
  const std::string gz = gzip_file_bytes(noisy_bytes(4096));
  write_file(d + "g.raw.gz", gz.substr(0, gz.size() / 2));
  write_file(d + "g.nhdr", nhdr("16 16 16", "g.raw.gz", "gzip"));
  const auto r = run_volperf("volumes inspect " + d + "g.nhdr");
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + d + "g.nhdr: truncated gzip data in " + d +
                                      "g.raw.gz: the stream ends after ") &&
                        Catch::EndsWith(" of 4096 expected bytes\n"));
  write_file(d + "m.raw.gz", gz);
  write_file(d + "m.nhdr", nhdr("8 16 16", "m.raw.gz", "gzip"));
  expect_input_error(d + "m.nhdr", d + "m.nhdr: size does not match the header: expected 2048 bytes (8x16x16 uint8), "
                                       "gzip data in " + d + "m.raw.gz holds more");
  write_file(d + "s.nhdr", nhdr("32 16 16", "m.raw.gz", "gzip"));
  expect_input_error(d + "s.nhdr", d + "s.nhdr: size does not match the header: expected 8192 bytes (32x16x16 uint8), "
                                       "gzip data in " + d + "m.raw.gz holds 4096");
  // A header promising far more than the file holds fails on the data, without trying to allocate 64 GiB.
  write_file(d + "h.nhdr", nhdr("65536 65536 16", "m.raw.gz", "gzip"));
  expect_input_error(d + "h.nhdr", d + "h.nhdr: size does not match the header: expected 68719476736 bytes "
                                       "(65536x65536x16 uint8), gzip data in " + d + "m.raw.gz holds 4096");
  write_file(d + "c.raw.gz", "XY" + gz.substr(2));
  write_file(d + "c.nhdr", nhdr("16 16 16", "c.raw.gz", "gzip"));
  expect_input_error(d + "c.nhdr", d + "c.nhdr: corrupt gzip data in " + d + "c.raw.gz: incorrect header check");
}

TEST_CASE("raw-file options on a header, or a bare raw without them, are usage errors", "[volume][cli]") {
  TempDir dir;
  write_file(dir.file("x.raw"), std::string(64, '\0'));
  write_file(dir.file("x.dat"), dat("x.raw", "4 4 4"));
  auto r = run_volperf("volumes inspect " + dir.file("x.raw"));
  CHECK(r.exit_code == 2);
  CHECK(r.err == "volperf: error: " + dir.file("x.raw") +
                     ": a bare raw file needs --dims X Y Z and --type uint8|uint16|float\n");
  r = run_volperf("volumes inspect " + dir.file("x.dat") + " --dims 4 4 4 --type uint8");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("only for bare raw files"));
  CHECK(run_volperf("volumes inspect " + dir.file("x.raw") + " --dims 4 4 4 --type uint8").exit_code == 0);
}

TEST_CASE("volumes inspect --json describes a shipped volume", "[volume][cli]") {
  const auto r = run_volperf("volumes inspect " + shipped_dir() + "/neghip_64x64x64_uint8.nhdr --json");
  REQUIRE(r.exit_code == 0);
  const auto j = json::parse(r.out);
  CHECK(j["schema_version"] == 1);
  CHECK(j["dims"] == json({64, 64, 64}));
  CHECK(j["bits"] == 8);
  CHECK(j["file_bytes"] == 262144);
  CHECK(j["disk_bytes"] == std::filesystem::file_size(shipped_dir() + "/neghip_64x64x64_uint8.raw.gz"));
  CHECK(j["format"] == "nrrd");
  CHECK(j["encoding"] == "gzip");
  CHECK(j["fill_fraction"].get<double>() == 45767.0 / 262144);
  CHECK(j["brick_occupancy"].get<double>() == 54.0 / 64);
  CHECK(j["noise_threshold"] == 0.1);
  CHECK(j["spacing"] == json({1.0, 1.0, 1.0}));
  CHECK(j["value_min"] == 0);
  CHECK(j["value_max"] == 255);
  CHECK(j["histogram"]["bins"] == 256);
  CHECK_FALSE(j["histogram"].contains("counts"));
  const auto full = json::parse(run_volperf("volumes inspect " + shipped_dir() + "/neghip_64x64x64_uint8.nhdr "
                                            "--json --histogram --noise-threshold 0").out);
  CHECK(full["histogram"]["counts"].size() == 256);
  CHECK(full["fill_fraction"].get<double>() == 1.0 - full["histogram"]["counts"][0].get<double>() / 262144);
}

TEST_CASE("volumes generate writes .raw, .dat and .nhdr that inspect reads back", "[volume][cli]") {
  TempDir dir;
  const std::string out = dir.file("gen");
  const auto g = run_volperf("volumes generate --kind phantom --dims 32 24 16 --seed 9 --out " + out + " --json");
  REQUIRE(g.exit_code == 0);
  const auto gj = json::parse(g.out);
  CHECK(std::filesystem::file_size(gj["files"]["raw"].get<std::string>()) == 32 * 24 * 16);
  for (const char* header : {"dat", "nhdr"}) {
    const auto r = run_volperf("volumes inspect " + gj["files"][header].get<std::string>() + " --json");
    REQUIRE(r.exit_code == 0);
    const auto j = json::parse(r.out);
    CHECK(j["content_hash"] == gj["content_hash"]);
    CHECK(j["dims"] == json({32, 24, 16}));
  }
  CHECK(json::parse(run_volperf("volumes inspect " + out + "/phantom_32x24x16_uint8.nhdr --json").out)["generator"] ==
        json({{"kind", "phantom"}, {"seed", 9}}));
  const std::string first = read_file(out + "/phantom_32x24x16_uint8.raw");
  REQUIRE(run_volperf("volumes generate --kind phantom --dims 32 24 16 --seed 9 --out " + out).exit_code == 0);
  CHECK(read_file(out + "/phantom_32x24x16_uint8.raw") == first);
  REQUIRE(run_volperf("volumes generate --kind shell --dims 8 8 8 --type uint16 --out " + out).exit_code == 0);
  CHECK(std::filesystem::file_size(out + "/shell_8x8x8_uint16.raw") == 1024);
  CHECK(run_volperf("volumes generate --kind nothing --dims 8 8 8 --out " + out).exit_code == 2);
  CHECK(run_volperf("volumes generate --kind sphere --dims 0 8 8 --out " + out).exit_code == 2);
}

TEST_CASE("a streamed generation equals the in-memory one, and every core computes the same bits", "[volume][cli]") {
  TempDir dir;
  for (const char* kind : {"phantom", "cloud", "shell", "marschner-lobb", "sphere"})
    for (auto type : {volume::ValueType::UInt8, volume::ValueType::UInt16}) {
      INFO(kind << " " << volume::to_string(type));
      // Odd extents, and more rows than one slab holds at uint16 (16 MiB: 257 x 1025 rows of 33 x 2 bytes).
      const std::array<std::uint32_t, 3> dims{33, 257, type == volume::ValueType::UInt8 ? 9u : 1025u};
      const auto made = volume::write_generated(kind, dims, 7, type, dir.file(kind), "v");
      const volume::Volume memory = volume::generate(kind, dims, 7, type);
      CHECK(made.content_hash == volume::content_hash(memory));
      CHECK(volume::content_hash(volume::load(made.files.nhdr)) == made.content_hash);
      const volume::Volume back = volume::load(made.files.nhdr);
      CHECK(back.value_min == memory.value_min);
      CHECK(back.value_max == memory.value_max);
    }
}

TEST_CASE("volumes resample: trilinear, streamed, exact where the grids coincide", "[volume][cli]") {
  TempDir dir;
  // A linear ramp along x and y resamples to the same ramp: every result voxel is its exact trilinear value.
  Volume ramp;
  ramp.dims = {5, 3, 2};
  ramp.storage = ramp.source_type = ValueType::UInt16;
  for (std::uint32_t z = 0; z < 2; ++z)
    for (std::uint32_t y = 0; y < 3; ++y)
      for (std::uint32_t x = 0; x < 5; ++x) ramp.data16.push_back(std::uint16_t(1000 * x + 100 * y + 7 * z));
  const auto src = volume::write_volume_set(ramp, dir.path().string(), "ramp");
  const auto r = run_volperf("--json volumes resample " + src.nhdr + " --dims 9 5 3 --out " + dir.file("out"));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = json::parse(r.out);
  const Volume up = volume::load(j["files"]["nhdr"].get<std::string>());
  CHECK(up.dims == std::array<std::uint32_t, 3>{9, 5, 3});
  CHECK(j["content_hash"] == volume::content_hash(up));
  for (std::uint32_t z = 0; z < 3; ++z)
    for (std::uint32_t y = 0; y < 5; ++y)
      for (std::uint32_t x = 0; x < 9; ++x) {
        const double expected = 1000 * (x * 4.0 / 8) + 100 * (y * 2.0 / 4) + 7 * (z * 1.0 / 2);
        CHECK(up.data16[up.index(x, y, z)] == std::lround(expected));
      }
  CHECK(up.spacing[0] == Approx(0.5));  // the extent stays: 4 source steps = 8 result steps
  // To its own dimensions: the same voxels, the same content hash.
  const auto shipped = std::string(VOLPERF_SOURCE_DIR) + "/db/volumes/neghip_64x64x64_uint8.nhdr";
  const auto same = run_volperf("--json volumes resample " + shipped + " --dims 64 64 64 --out " + dir.file("same"));
  REQUIRE(same.exit_code == 0);
  CHECK(json::parse(same.out)["content_hash"] == volume::content_hash(volume::load(shipped)));
  // Bad requests: usage for the dims, bad input for the file, nothing written.
  CHECK(run_volperf("volumes resample " + shipped + " --dims 0 4 4 --out " + dir.file("bad")).exit_code == 2);
  write_file(dir.file("short.raw"), std::string(10, '\0'));
  write_file(dir.file("short.nhdr"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: short.raw\n");
  const auto bad = run_volperf("volumes resample " + dir.file("short.nhdr") + " --dims 8 8 8 --out " + dir.file("bad"));
  CHECK(bad.exit_code == 3);
  CHECK_FALSE(std::filesystem::exists(dir.file("bad/short_resampled_8x8x8.raw")));
}

TEST_CASE("volumes add stores each volume once and a bad file adds nothing", "[volume][cli][store]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite");
  auto r = run_volperf("--db " + db + " volumes add " + shipped_dir() + " --json");
  REQUIRE(r.exit_code == 0);
  auto first = json::parse(r.out)["volumes"];
  REQUIRE(first.size() == 3);
  for (const auto& v : first) CHECK(v["status"] == "added");
  r = run_volperf("--db " + db + " volumes add " + shipped_dir() + " --json");
  REQUIRE(r.exit_code == 0);
  auto again = json::parse(r.out)["volumes"];
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(again[i]["status"] == "updated");
    CHECK(again[i]["volume_id"] == first[i]["volume_id"]);
  }
  {
    auto handle = store::Database::open(db);
    CHECK(handle.scalar_int("SELECT count(*) FROM volume") == 3);
    CHECK(handle.scalar_int("SELECT json_array_length(histogram) FROM volume WHERE name LIKE 'fuel%'") == 256);
    CHECK(handle.scalar_int("SELECT file_bytes FROM volume WHERE name LIKE 'hydrogen%'") == 2097152);
  }
  const auto list = json::parse(run_volperf("--db " + db + " volumes list --json").out);
  CHECK(list["volumes"].size() == 3);

  // One good and one bad file: nothing is written, not even the good one.
  write_file(dir.file("bad.raw"), std::string(10, '\0'));
  write_file(dir.file("bad.dat"), dat("bad.raw", "4 4 4"));
  REQUIRE(run_volperf("volumes generate --kind sphere --dims 8 8 8 --out " + dir.file("g")).exit_code == 0);
  const std::string before = read_file(db);
  r = run_volperf("--db " + db + " volumes add " + dir.file("g/sphere_8x8x8_uint8.nhdr") + " " + dir.file("bad.dat"));
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + dir.file("bad.dat") + ": size does not match"));
  CHECK(read_file(db) == before);
  const std::string fresh = dir.file("fresh.sqlite");
  CHECK(run_volperf("--db " + fresh + " volumes add " + dir.file("bad.dat")).exit_code == 3);
  CHECK_FALSE(std::filesystem::exists(fresh));
}

TEST_CASE("upsert_volume is idempotent and records statistics and generator", "[volume][store]") {
  TempDir dir;
  auto db = store::Database::open(dir.file("u.sqlite"));
  const volume::Volume v = volume::generate("cloud", {16, 16, 16}, 4);
  const auto stats = volume::compute_stats(v);
  const auto id = collect::upsert_volume(db, v, stats);
  CHECK(collect::upsert_volume(db, v, stats) == id);
  CHECK(db.scalar_int("SELECT count(*) FROM volume") == 1);
  CHECK(store::find_volume(db, volume::content_hash(v)) == id);
  auto q = db.prepare("SELECT fill_fraction, brick_size, generator, format, bits FROM volume");
  REQUIRE(q.step());
  CHECK(q.real(0) == stats.fill_fraction);
  CHECK(q.int64(1) == 16);
  CHECK(json::parse(q.text(2)) == json({{"kind", "cloud"}, {"seed", 4}}));
  CHECK(q.text(3) == "generated");
  CHECK(q.int64(4) == 8);
}

TEST_CASE("a small volume fits the first device", "[volume][cli][device]") {
  const auto devices = json::parse(run_volperf("devices --json").out)["devices"];
  REQUIRE(devices.size() >= 1);
  TempDir dir;
  write_file(dir.file("small.raw"), std::string(64, '\0'));
  auto ok = run_volperf("volumes inspect " + dir.file("small.raw") + " --dims 4 4 4 --type uint8 --json --device " +
                        devices[0]["selector"].get<std::string>());
  REQUIRE(ok.exit_code == 0);
  CHECK(json::parse(ok.out)["device"]["fits"] == true);
}

// A device without image support has no 3D image limit to exceed: the test exits 77, which CTest reports as
// skipped (the tag is hidden from discovery; CMakeLists.txt registers it with SKIP_RETURN_CODE 77).
TEST_CASE("a volume over the device's 3D image limit is refused with exit 3", "[.][volume][cli][device][image-limit]") {
  const auto devices = json::parse(run_volperf("devices --json").out)["devices"];
  REQUIRE(devices.size() >= 1);
  const auto& d = devices[0];
  if (!d["image_support"].get<bool>()) {
    std::cerr << "SKIPPED: device '" << d["name"].get<std::string>() << "' has no image support; the image-limit case cannot be exercised\n";
    std::exit(77);
  }
  TempDir dir;
  const std::uint64_t depth = d["image3d_max"][2].get<std::uint64_t>() + 1;
  write_file(dir.file("tall.raw"), std::string(depth, '\0'));
  const auto r = run_volperf("volumes inspect " + dir.file("tall.raw") + " --dims 1 1 " + std::to_string(depth) +
                             " --type uint8 --device " + d["selector"].get<std::string>());
  CHECK(r.exit_code == 3);
  const auto& m = d["image3d_max"];
  CHECK(r.err == "volperf: error: " + dir.file("tall.raw") + ": volume 1x1x" + std::to_string(depth) +
                     " exceeds the 3D image limit " + m[0].dump() + "x" + m[1].dump() + "x" + m[2].dump() +
                     " of device '" + d["name"].get<std::string>() + "' (" + d["selector"].get<std::string>() + ")\n");
}
