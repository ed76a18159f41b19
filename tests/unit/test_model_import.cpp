// volperf import: error cases leave the database byte-for-byte as it was; the AIWC files import.
#include <catch2/catch.hpp>
#include <sstream>
#include <nlohmann/json.hpp>

#include "store/database.hpp"
#include "support.hpp"

using volperf::test::read_file;
using volperf::test::run_volperf;
using volperf::test::TempDir;
using volperf::test::write_file;

namespace {

const std::string devices_header = "device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,fp32_gflops\n";
const std::string good_devices = devices_header +
                                 "g1,NVIDIA,GPU One,gpu,2560,320,1733,8873\n"
                                 "g2,AMD,GPU Two,gpu,2816,320,1000,5632\n";
const std::string good_timings = "device,workload,time_ms,workload_bytes\ng1,k/small,1.5,1000\ng2,k/small,2.5,1000\n";

std::string aiwc(const std::string& file) { return std::string(VOLPERF_SOURCE_DIR) + "/db/external/aiwc/" + file; }

}  // namespace

TEST_CASE("import errors exit 3 naming file, line and value, and leave the database unchanged", "[model]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite"), devices = dir.file("devices.csv"), timings = dir.file("timings.csv");
  write_file(devices, good_devices);
  write_file(timings, good_timings);
  REQUIRE(run_volperf("--db " + db + " import --devices " + devices + " --timings " + timings + " --source first").exit_code == 0);
  const std::string before = read_file(db);

  struct Case {
    std::string devices, timings, message;
  };
  const std::vector<Case> cases = {
      {good_devices, good_timings + "g3,k/small,1.0,1000\n", timings + ":4: column 'device': 'g3' has no row in " + devices},
      {good_devices + "g1,NVIDIA,Again,gpu,1,1,1,1\n", good_timings, devices + ":4: column 'device': duplicate device 'g1' (first defined on line 2)"},
      {good_devices, good_timings + "g1,k/large,0,9000\n", timings + ":4: column 'time_ms': '0' is not positive"},
      {good_devices, good_timings + "g1,k/large,-2.5,9000\n", timings + ":4: column 'time_ms': '-2.5' is not positive"},
      {good_devices, good_timings + "g1,k/large,fast,9000\n", timings + ":4: column 'time_ms': 'fast' is not a number"},
      {devices_header + "g1,NVIDIA,GPU One,gpu,many,320,1733,8873\n", good_timings,
       devices + ":2: column 'stream_processors': 'many' is not a number"},
      {good_devices, good_timings + "g1,k/small,3.0,1000\n", timings + ":4: column 'workload': a second timing of workload 'k/small' on device 'g1' (first on line 2)"},
      {good_devices, "device,time_ms\ng1,1\n", timings + ":1: missing column 'workload'"},
      {good_devices, "device,workload,time_ms,workload_bytes\n",
       timings + ": no timings: the file has a header but no data rows; nothing was imported"},
      {good_devices + "G1,NVIDIA,Shouting,gpu,1,1,1,1\n", good_timings,
       devices + ":4: column 'device': device 'G1' differs from 'g1' (line 2) only in case; give each device one spelling"},
  };
  for (const auto& c : cases) {
    write_file(devices, c.devices);
    write_file(timings, c.timings);
    const auto r = run_volperf("--db " + db + " import --devices " + devices + " --timings " + timings + " --source second");
    INFO(c.message);
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + c.message));
    CHECK(read_file(db) == before);
  }
  // A name already imported is refused as a whole, too.
  write_file(devices, good_devices);
  write_file(timings, good_timings);
  const auto again = run_volperf("--db " + db + " import --devices " + devices + " --timings " + timings + " --source first");
  CHECK(again.exit_code == 3);
  CHECK_THAT(again.err, Catch::Contains("source 'first' was already imported"));
  CHECK(read_file(db) == before);
  // An import that fails never creates a missing database.
  write_file(timings, good_timings + "nope,k,1,1\n");
  CHECK(run_volperf("--db " + dir.file("new.sqlite") + " import --devices " + devices + " --timings " + timings).exit_code == 3);
  CHECK_FALSE(std::filesystem::exists(dir.file("new.sqlite")));
}

TEST_CASE("import keeps sources apart, fingerprints devices by source and replaces on request", "[model]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite"), devices = dir.file("d.csv"), timings = dir.file("t.csv");
  write_file(devices, devices_header.substr(0, devices_header.size() - 1) + ",architecture,vram_gb,price_usd\n" +
                          "g1,NVIDIA,GPU One,gpu,2560,320,1733,8873,Pascal,8,599\n");
  write_file(timings, "device,workload,time_ms\ng1,w,1.5\n");
  REQUIRE(run_volperf("--db " + db + " import --devices " + devices + " --timings " + timings + " --source s").exit_code == 0);
  write_file(timings, "device,workload,time_ms\ng1,w,2.5\ng1,v,3\n");
  const auto r = run_volperf("--db " + db + " --json import --devices " + devices + " --timings " + timings + " --source s --replace");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["devices_updated"] == 1);
  CHECK(j["timings"] == 2);
  auto handle = volperf::store::Database::open(db, {.create = false, .read_only = true});
  CHECK(handle.scalar_int("SELECT count(*) FROM external_timing") == 2);
  CHECK(handle.scalar_int("SELECT count(*) FROM device WHERE fingerprint = 'import:s:g1' AND origin = 'import' "
                          "AND architecture = 'Pascal' AND price_usd = 599") == 1);
}

TEST_CASE("the AIWC files import with --format aiwc, skipping devices without spec rows", "[model]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite");
  const std::string files = " --devices " + aiwc("aiwc-devices.csv") + " --timings " + aiwc("aiwc-kernel-times.csv");
  const auto r = run_volperf("--db " + db + " --json import --format aiwc" + files);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["source"] == "aiwc");
  CHECK(j["devices_added"] == 15);  // 11 GPUs and 4 CPUs
  CHECK(j["timings"] == 15 * 104);
  CHECK(j["warnings"].empty());
  {  // the same devices file without its CPU rows: their timings are skipped with one warning each
    std::string without_cpus, line;
    std::istringstream in(volperf::test::read_file(aiwc("aiwc-devices.csv")));
    while (std::getline(in, line))
      if (line.find(",cpu,") == std::string::npos) without_cpus += line + "\n";
    volperf::test::write_file(dir.file("gpus.csv"), without_cpus);
    const auto g = run_volperf("--db " + dir.file("g.sqlite") + " --json import --format aiwc --devices " +
                               dir.file("gpus.csv") + " --timings " + aiwc("aiwc-kernel-times.csv"));
    REQUIRE(g.exit_code == 0);
    CHECK(nlohmann::json::parse(g.out)["warnings"].size() == 4);
    CHECK_THAT(g.err, Catch::Contains("skipped 104 timings of device 'knl'"));
  }
  auto handle = volperf::store::Database::open(db, {.create = false, .read_only = true});
  CHECK(handle.scalar_int("SELECT count(DISTINCT workload) FROM external_timing") == 104);
  CHECK(handle.scalar_int("SELECT count(*) FROM external_timing WHERE workload = 'kmeans/invert_mapping/tiny' "
                          "AND workload_bytes = 5760") == 15);

  const auto plain = run_volperf("--db " + dir.file("p.sqlite") + " import" + files);
  CHECK(plain.exit_code == 3);
  CHECK_THAT(plain.err, Catch::Contains("missing column 'workload'"));
}
