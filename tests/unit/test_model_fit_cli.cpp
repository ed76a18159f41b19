// volperf fit through the real binary.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "model_support.hpp"
#include "support.hpp"

using volperf::test::run_volperf;
using volperf::test::TempDir;
using volperf::test::write_file;

TEST_CASE("fit --json on NIST Longley gives the certified figures and every documented field", "[model]") {
  const std::string csv = std::string(VOLPERF_TEST_DATA) + "/nist/longley.csv";
  const auto r = run_volperf("fit --csv " + csv + " --target y --features x1,x2,x3,x4,x5,x6 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* field : {"coefficients", "std_errors", "residual_sd", "r_squared", "rank", "condition_number", "warnings"})
    CHECK(j.contains(field));
  REQUIRE(j["coefficients"].size() == 7);
  CHECK(volperf::test::digits(j["coefficients"][0].get<double>(), -3482258.63459582) >= 10);
  CHECK(volperf::test::digits(j["std_errors"][6].get<double>(), 455.478499142212) >= 10);
  CHECK(volperf::test::digits(j["residual_sd"].get<double>(), 304.854073561965) >= 10);
  CHECK(j["rank"] == 7);
  CHECK(j["condition_number"].get<double>() < 1e6);  // scaled: about 5e4 (the raw design is ~1e9)
  CHECK(j["warnings"].empty());
  CHECK(j["names"][0] == "(intercept)");
}

TEST_CASE("fit prints a table and warns about a duplicated feature", "[model]") {
  TempDir dir;
  write_file(dir.file("d.csv"), "t,a,b\n1,1,1\n2,2,2\n2.9,3,3\n4.2,4,4\n");
  const auto r = run_volperf("fit --csv " + dir.file("d.csv") + " --target t --features a,b");
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("(intercept)") && Catch::Contains("aliased") && Catch::Contains("rank 2"));
  CHECK_THAT(r.err, Catch::Contains("column 'b' duplicates column 'a'"));
  const auto origin = run_volperf("fit --csv " + dir.file("d.csv") + " --target t --features a --no-intercept --json");
  REQUIRE(origin.exit_code == 0);
  CHECK(nlohmann::json::parse(origin.out)["coefficients"].size() == 1);
}

TEST_CASE("fit rejects bad cells, unknown columns and too few rows with exit 3, naming file, line and column", "[model]") {
  TempDir dir;
  const std::string f = dir.file("bad.csv");
  struct Case {
    std::string content, features, message;
  };
  const std::vector<Case> cases = {
      {"t,a\n1,2\n2,nan\n3,4\n", "a", f + ":3: column 'a': 'nan' is not a finite number"},
      {"t,a\n1,2\n2,Inf\n3,4\n", "a", f + ":3: column 'a': 'Inf' is not a finite number"},
      {"t,a\n1,2\n2,4\n3,fast\n", "a", f + ":4: column 'a': 'fast' is not a number"},
      {"t,a\n1,2\n2,4\n", "a,zz", f + ":1: missing column 'zz'"},
      {"t,a,b\n1,2,3\n2,4,5\n", "a,b", f + ": 2 data rows for 3 coefficients"},
  };
  for (const auto& c : cases) {
    write_file(f, c.content);
    const auto r = run_volperf("fit --csv " + f + " --target t --features " + c.features);
    INFO(c.content);
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + c.message));
    CHECK(r.out.empty());
  }
  CHECK(run_volperf("fit --csv " + dir.file("missing.csv") + " --target t --features a").exit_code == 3);
  CHECK(run_volperf("fit --csv " + f + " --target t --features t").exit_code == 2);
}
