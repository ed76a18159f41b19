// Runs against the real OpenCL installation (PoCL in CI).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "collect/records.hpp"
#include "core/error.hpp"
#include "device/discovery.hpp"
#include "store/database.hpp"
#include "store/records.hpp"
#include "support.hpp"

using namespace volperf;

TEST_CASE("discovery finds a device with derived stream processors", "[device]") {
  const auto devices = device::discover();
  REQUIRE_FALSE(devices.empty());
  for (const auto& d : devices) {
    INFO(d.name);
    CHECK(d.compute_units > 0);
    CHECK(d.cores.stream_processors >= d.compute_units);
    CHECK_FALSE(d.cores.rule.empty());
    CHECK_FALSE(d.fingerprint.empty());
    CHECK(d.global_mem_bytes > 0);
  }
  // Fingerprints are stable: a second enumeration gives the same identities.
  const auto again = device::discover();
  REQUIRE(again.size() == devices.size());
  for (std::size_t i = 0; i < devices.size(); ++i) CHECK(again[i].fingerprint == devices[i].fingerprint);
}

TEST_CASE("device selection", "[device]") {
  const auto devices = device::discover();
  CHECK(device::select(devices, "").size() == 1);
  CHECK(device::select(devices, "all").size() == devices.size());
  CHECK(device::select(devices, "0:0").front().name == devices.front().name);
  CHECK(device::select(devices, devices.front().fingerprint).size() >= 1);
  try {
    device::select(devices, "no-such-device-xyz");
    FAIL("selection of a missing device succeeded");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Usage);
  }
}

TEST_CASE("devices are stored once per fingerprint", "[device][store]") {
  test::TempDir dir;
  auto db = store::Database::open(dir.file("d.sqlite"));
  const auto d = device::discover().front();
  const auto id1 = collect::upsert_device(db, d);
  const auto id2 = collect::upsert_device(db, d);
  CHECK(id1 == id2);
  CHECK(db.scalar_int("SELECT count(*) FROM device") == 1);
  CHECK(db.scalar_int("SELECT stream_processors FROM device") == d.cores.stream_processors);
}

TEST_CASE("volperf devices --json shows the device and the rule used", "[device][cli]") {
  const auto r = test::run_volperf("devices --json --check");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["schema_version"] == 1);
  REQUIRE(j["devices"].size() >= 1);
  const auto& d = j["devices"][0];
  CHECK(d["stream_processors"].get<int>() > 0);
  CHECK_FALSE(d["stream_processor_rule"].get<std::string>().empty());
  CHECK(d["usable"] == true);
  for (const char* field : {"platform", "vendor", "name", "device_type", "driver_version", "opencl_version",
                            "compute_units", "max_clock_mhz", "global_mem_bytes", "local_mem_bytes",
                            "max_alloc_bytes", "image_support", "fingerprint"})
    CHECK(d.contains(field));
}

TEST_CASE("no OpenCL platform is exit 4 with what to install", "[device][cli]") {
  test::TempDir empty_vendors;
  const auto r = test::run_volperf("devices", "OCL_ICD_VENDORS=" + empty_vendors.path().string());
  CHECK(r.exit_code == 4);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: no OpenCL platform") && Catch::Contains("pocl-opencl-icd"));
}
