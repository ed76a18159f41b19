// plan --volume reads a file once: what the pass found is cached by the files' identity and the content
// hash (plan/volume_file.hpp), and a later call answers without reading the voxels; and plan answers every
// valid size with exit 0.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "plan_support.hpp"
#include "core/util.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using namespace volperf;
using Json = nlohmann::json;

namespace {

struct Collected : test::CpuGpuCollection {
  Collected()
      : CpuGpuCollection({{"v32", "", 32, 32, 32}, {"v48", "", 48, 48, 48}, {"v64", "", 64, 64, 64}},
                         [](std::size_t dev, std::size_t v) { return (1.0 + double(v)) * (dev == 0 ? 10 : 1); }) {}
  Json plan(const std::string& volume) const {
    const auto r = test::run_volperf("--db " + db + " --json plan --volume " + volume + " --fps 30 --catalog " + catalog);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return Json::parse(r.out);
  }
  std::int64_t count(const std::string& table) const {
    return store::Database::open(db, {.create = false, .read_only = true}).scalar_int("SELECT count(*) FROM " + table);
  }
};

std::vector<double> times(const Json& j) {
  std::vector<double> out;
  for (const auto& row : j["rows"]) out.push_back(row["predicted_ms"]);
  return out;
}

}  // namespace

TEST_CASE("plan --volume reads a file once: later calls answer from the pass cache, keyed by identity and content", "[plan][cli]") {
  Collected c;
  const auto set = volume::write_volume_set(volume::generate("phantom", {40, 36, 30}, 4), c.dir.path().string(), "p");
  const Json first = c.plan(set.nhdr);
  CHECK(first["volume_file"]["pass_cached"] == false);
  CHECK(first["volume_file"]["work_cached"] == false);
  CHECK(first["basis"]["volume_basis"].is_string());
  const std::string hash = first["volume_file"]["content_hash"];
  CHECK(hash == volume::content_hash(volume::load(set.nhdr)));
  CHECK(c.count("file_pass") == 1);
  CHECK(c.count("brick_summary") == 1);
  CHECK(c.count("work_estimate") == 1);

  // Unchanged: nothing read, the same answer.
  const Json second = c.plan(set.nhdr);
  CHECK(second["volume_file"]["pass_cached"] == true);
  CHECK(second["volume_file"]["work_cached"] == true);
  CHECK(second["volume_file"]["content_hash"] == hash);
  CHECK(times(second) == times(first));

  // Another estimate (the work's key is not found): from the cached brick summary, without a pass.
  store::Database::open(c.db).exec("DELETE FROM work_estimate");
  const Json from_summary = c.plan(set.nhdr);
  CHECK(from_summary["volume_file"]["pass_cached"] == true);
  CHECK(from_summary["volume_file"]["summary_cached"] == true);
  CHECK(times(from_summary) == times(first));

  // A damaged summary is a miss: the file is read again, the answer the same.
  {
    auto db = store::Database::open(c.db);
    db.exec("DELETE FROM work_estimate");
    db.exec("UPDATE brick_summary SET summary = x'0011223344556677'");
  }
  const Json repaired = c.plan(set.nhdr);
  CHECK(repaired["volume_file"]["pass_cached"] == false);
  CHECK(times(repaired) == times(first));

  // The same voxels under another name: read (its identity is new), the same content hash and answer.
  const auto copy = volume::write_volume_set(volume::load(set.nhdr), c.dir.path().string(), "copy");
  const Json copied = c.plan(copy.nhdr);
  CHECK(copied["volume_file"]["pass_cached"] == false);
  CHECK(copied["volume_file"]["content_hash"] == hash);

  // New voxels in the same file, same size: its identity changed, so it is read and hashed anew.
  volume::write_raw(volume::generate("phantom", {40, 36, 30}, 9), set.raw);
  const Json rewritten = c.plan(set.nhdr);
  CHECK(rewritten["volume_file"]["pass_cached"] == false);
  CHECK(rewritten["volume_file"]["content_hash"] != hash);
  CHECK(rewritten["volume_file"]["content_hash"] == volume::content_hash(volume::load(set.nhdr)));
}

TEST_CASE("plan never exits 2 for a valid size: a time where a model reaches, else the memory rows", "[plan][cli]") {
  Collected c;
  for (const char* size : {"1", "1000", "262144", "100000000", "60000000000", "256000000000", "1000000000000000000"}) {
    const auto r = test::run_volperf("--db " + c.db + " --json plan --file-size " + std::string(size) + " --fps 25 --catalog " + c.catalog);
    INFO(size << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const Json j = Json::parse(r.out);
    CHECK(j["rows"].size() >= 2);
    if (j["memory_only"] == true) {
      CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("to predict times, collect a volume"));
    } else {
      CHECK(j["rows"][0]["predicted_ms"].is_number());
    }
  }
  // The 60 GB question of the issue: every catalog GPU with its memory answer.
  const auto r = test::run_volperf("--db " + c.db + " --json plan --file-size 60000000000 --fps 25 --catalog " + c.catalog);
  const Json j = Json::parse(r.out);
  CHECK(j["memory_only"] == true);
  std::size_t catalog_rows = 0;
  for (const auto& row : j["rows"]) catalog_rows += row["source"] == "catalog";
  CHECK(catalog_rows == 2);
}

TEST_CASE("a volume larger than the address-space limit is inspected and planned in bounded memory", "[plan][cli]") {
  // 600 x 600 x 640 uint8 = 230.4 MB, read under a limit of 200 MiB (209.7 MB) of address space (prlimit,
  // util-linux): a reader that held the volume could not even allocate it. (Within x1000 of the fixture's
  // largest collected volume, 262 kB, so plan's time models reach it and plan reads the file.)
  Collected c;
  const std::uint32_t nx = 600, ny = 600, nz = 640;
  const std::string raw = c.dir.file("big.raw"), nhdr = c.dir.file("big.nhdr");
  std::string head = "volperf-volume\n600x600x640\nuint8\nuint8\n";
  std::uint64_t expected = util::fnv1a64(head);
  {
    std::ofstream out(raw, std::ios::binary);
    std::string row(nx, '\0');
    for (std::uint32_t z = 0; z < nz; ++z)
      for (std::uint32_t y = 0; y < ny; ++y) {
        // A ball of structure in empty space, so bricks differ.
        for (std::uint32_t x = 0; x < nx; ++x) {
          const int dx = int(x) - 300, dy = int(y) - 300, dz = int(z) - 320;
          row[x] = dx * dx + dy * dy + dz * dz < 250 * 250 ? char((x * 7 + y * 13 + z * 29) & 0xff) : '\0';
        }
        out.write(row.data(), std::streamsize(row.size()));
        expected = util::fnv1a64(row, expected);
      }
  }
  test::write_file(nhdr, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 600 600 640\nencoding: raw\ndata file: big.raw\n");
  const std::string limit = "prlimit --as=" + std::to_string(200u << 20) + " ";
  const auto inspected = test::run_volperf_shell("--json volumes inspect " + nhdr + " --work --collect-sequence", "", limit);
  INFO(inspected.err);
  REQUIRE(inspected.exit_code == 0);
  const Json j = Json::parse(inspected.out);
  CHECK(j["content_hash"] == util::hex64(expected));
  CHECK(j["value_max"] == 255.0);
  CHECK(j["work"]["samples"].get<double>() > 0);
  const auto planned = test::run_volperf_shell("--db " + c.db + " --json plan --volume " + nhdr + " --fps 10 --catalog " + c.catalog, "", limit);
  INFO(planned.err);
  REQUIRE(planned.exit_code == 0);
  const Json p = Json::parse(planned.out);
  CHECK(p["volume_file"]["content_hash"] == util::hex64(expected));
  CHECK(p["volume_file"]["voxel_bytes"] == 230400000);
  // Split over GPUs: the parts' work would need the whole volume in memory, which the limit forbids; the
  // parts are timed by size instead, and the answer says so (it used to load the volume and fail).
  const auto split = test::run_volperf_shell("--db " + c.db + " --json plan --volume " + nhdr + " --fps 10 --gpus 2 --catalog " +
                                             c.catalog, "", limit);
  INFO(split.err);
  REQUIRE(split.exit_code == 0);
  CHECK_THAT(split.err, Catch::Contains("timed by the size model at its own size"));
  CHECK(Json::parse(split.out)["rows"].size() > 0);
}

TEST_CASE("plan --volume far beyond the collected sizes answers with memory rows without reading the file", "[plan][cli]") {
  Collected c;
  // A header for 4000^3 voxels (64 GB) over a raw file of 1 kB: reading it would fail, but a size no time
  // model reaches needs only the header's size.
  test::write_file(c.dir.file("huge.raw"), std::string(1000, '\x01'));
  test::write_file(c.dir.file("huge.nhdr"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4000 4000 4000\nencoding: raw\ndata file: huge.raw\n");
  const auto r = test::run_volperf("--db " + c.db + " --json -v plan --volume " + c.dir.file("huge.nhdr") + " --fps 10 --catalog " + c.catalog);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out);
  CHECK(j["memory_only"] == true);
  CHECK_FALSE(j.contains("volume_file"));
  CHECK_THAT(r.err, Catch::Contains("the file is not read"));
  CHECK(c.count("file_pass") == 0);
}
