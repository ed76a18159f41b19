// Renamed commands answer under their new names, and the old spellings still work for existing scripts.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "support.hpp"

using volperf::test::run_volperf;

TEST_CASE("loo-speed times the leave-one-out shortcuts and bench-loo is its alias", "[cli]") {
  for (const char* name : {"loo-speed", "bench-loo"}) {
    const auto r = run_volperf(std::string("--json ") + name + " --devices 12 --workloads 4 --repeats 1");
    INFO(name << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j.at("devices") == 12);
    CHECK(j.at("leave_one_device_out_ms").at("median").get<double>() >= 0);
  }
}
