// Rough edges of the command line a user meets (issue 15): each one a usage error with the right words,
// or the output the flag asks for.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

std::string collected_db(const test::TempDir& dir) {
  const std::string db = dir.file("v.sqlite");
  auto d = store::Database::open(db);
  test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}}, {{"small", "", 32, 32, 32}},
                          [](std::size_t, std::size_t) { return 40.0; }, 256, 256);
  return db;
}

}  // namespace

TEST_CASE("db check with --json on a damaged database prints its problems as JSON too", "[cli][db]") {
  test::TempDir dir;
  const std::string db = dir.file("bad.sqlite");
  test::write_file(db, std::string(4096, 'x'));
  const auto r = run_volperf("--db " + db + " --json db check");
  CHECK(r.exit_code == 5);
  const Json j = Json::parse(r.out);
  CHECK(j["ok"] == false);
  REQUIRE(j["problems"].size() == 1);
  CHECK_THAT(j["problems"][0].get<std::string>(), Catch::Contains(db));
  CHECK(test::read_file(db) == std::string(4096, 'x'));
}

TEST_CASE("export with --json is JSON, and with --format csv a usage error", "[cli][export]") {
  test::TempDir dir;
  const std::string db = collected_db(dir);
  const auto r = run_volperf("--db " + db + " --json export --what devices");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(Json::parse(r.out)["rows"][0]["name"] == "pocl-cpu");
  const auto both = run_volperf("--db " + db + " --json export --format csv");
  CHECK(both.exit_code == 2);
  CHECK_THAT(both.err, Catch::Contains("--json and --format csv exclude each other"));
}

TEST_CASE("collect --resume with other settings is refused, naming the run's own", "[cli][collect]") {
  test::TempDir dir;
  const std::string db = collected_db(dir);
  {
    auto d = store::Database::open(db);
    d.exec(R"(UPDATE run SET status = 'partial', parameters = json('{"sequence_version": 1, "seed": 3, "configs": 8,
              "image": [256, 256], "budget_ms": 100, "volumes": [{"path": "vols/a.nhdr", "name": "a", "content_hash": "h"}]}'))");
  }
  const auto r = run_volperf("--db " + db + " collect --resume run-pocl-cpu --image 512x512 --configs 4");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--resume continues run run-pocl-cpu with its own settings (--image 256x256 --configs 8 "
                                    "--seed 3 --budget-ms 100 --volumes vols/a.nhdr); leave out --configs, --image"));
}

TEST_CASE("fit solves a 1e200 column after scaling and drops a constant column, not the intercept", "[cli][model]") {
  test::TempDir dir;
  const std::string csv = dir.file("d.csv");
  test::write_file(csv, "t,a,c\n3.1,1e200,7\n4.9,2e200,7\n7.0,3e200,7\n9.1,4e200,7\n10.9,5e200,7\n");
  const auto big = run_volperf("--json fit --csv " + csv + " --target t --features a");
  INFO(big.err);
  REQUIRE(big.exit_code == 0);
  const Json b = Json::parse(big.out);
  CHECK(b["rank"] == 2);
  CHECK(b["condition_number"].get<double>() < 100);
  CHECK(b["coefficients"][1].get<double>() == Approx(1.98e-200).epsilon(1e-9));
  CHECK(b["coefficients"][0].get<double>() == Approx(1.06).epsilon(1e-9));

  const auto constant = run_volperf("--json fit --csv " + csv + " --target t --features a,c");
  INFO(constant.err);
  REQUIRE(constant.exit_code == 0);
  const Json c = Json::parse(constant.out);
  CHECK(c["rank"] == 2);
  CHECK(c["coefficients"][0].get<double>() == Approx(1.06).epsilon(1e-9));  // the intercept stays
  CHECK(c["coefficients"][2].is_null());                                   // the constant column goes
  CHECK_THAT(constant.err, Catch::Contains("column 'c' is constant") &&
                               Catch::Contains("the coefficient of 'c' cannot be identified (not estimated: 'aliased' "
                                               "in the table, null in --json)"));
  CHECK_THAT(run_volperf("fit --help").out, Catch::Contains("R^2 is then taken about zero"));
}

TEST_CASE("volumes generate: disk space needed before writing, no path in --name", "[cli][volume]") {
  test::TempDir dir;
  // 2^36 uint16 voxels, 128 GiB: more than any test machine's free disk (the generator holds one slab in memory).
  const auto huge = run_volperf("volumes generate --kind sphere --dims 4096 4096 4096 --type uint16 --out " + dir.file("v/w"));
  CHECK(huge.exit_code == 2);
  CHECK_THAT(huge.err, Catch::Contains("volumes generate --dims 4096x4096x4096 uint16 needs 128.00 GiB of disk for its .raw "
                                       "file, more than the ") && Catch::Contains(" free in " + dir.path().string()));
  CHECK_FALSE(std::filesystem::exists(dir.file("v")));
  for (const char* name : {"../escape", "a/b", "..", "x\\\\y"}) {
    const auto r = run_volperf(std::string("volumes generate --kind sphere --dims 4 4 4 --out ") + dir.file("v") + " --name '" + name + "'");
    INFO(name);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("must be a file stem without a path"));
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("escape.raw")));
  CHECK_THAT(run_volperf("volumes generate --help").out, Catch::Contains("created with any missing parents"));
}

TEST_CASE("catalog --catalog: an unknown flag is exit 3, a directory says so", "[cli][catalog]") {
  test::TempDir dir;
  const std::string file = dir.file("c.csv");
  std::string csv = test::catalog_csv({{"NVIDIA", "Test A", 300, 8, 300}});
  test::write_file(file, csv.substr(0, csv.size() - 2) + "no_such_flag,\n");  // the flags cell, before notes
  const auto r = run_volperf("catalog --catalog " + file);
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::Contains(file + ":2: column 'flags': 'no_such_flag' is not a known flag"));
  const auto d = run_volperf("catalog --catalog " + dir.path().string());
  CHECK(d.exit_code == 3);
  CHECK_THAT(d.err, Catch::Contains(dir.path().string() + ": is a directory, not a catalog CSV file"));
}

TEST_CASE("db init and export --out name the path and the operating system's reason", "[cli][db]") {
  test::TempDir dir;
  const std::string db = collected_db(dir);
  const auto out = run_volperf("--db " + db + " export --out " + dir.file("no/such/dir/x.csv"));
  CHECK(out.exit_code == 1);
  CHECK_THAT(out.err, Catch::Contains(dir.file("no/such/dir/x.csv") + ": cannot create: No such file or directory"));
  std::filesystem::create_directories(dir.file("taken.sqlite/inner"));
  const auto init = run_volperf("--db " + dir.file("taken.sqlite") + " db init");
  CHECK(init.exit_code == 5);
  CHECK_THAT(init.err, Catch::Contains(dir.file("taken.sqlite") + ": is a directory"));
}

TEST_CASE("quiet with verbose is a usage error, quiet keeps warnings, every subcommand's help has an example", "[cli]") {
  const auto both = run_volperf("-q -v db info");
  CHECK(both.exit_code == 2);
  CHECK_THAT(both.err, Catch::Contains("--quiet") || Catch::Contains("--verbose"));
  CHECK_THAT(run_volperf("--help").out, Catch::Contains("warnings and errors still appear"));
  for (const char* sub : {"devices", "bench", "collect", "render", "frame", "plan", "catalog", "volumes inspect",
                          "volumes generate", "volumes add", "volumes list", "db init", "db info", "db check", "export",
                          "import", "merge", "fit", "report logo", "report lovo", "report summary"}) {
    const auto r = run_volperf(std::string(sub) + " --help");
    INFO(sub);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("Example:\n  volperf "));
  }
  CHECK_THAT(run_volperf("collect --help").out, Catch::Contains("130  stopped by SIGINT, 143 by SIGTERM"));
}

TEST_CASE("export --what averages has the image size and the spread collect prints", "[cli][export]") {
  test::TempDir dir;
  const std::string db = collected_db(dir);
  {
    auto d = store::Database::open(db);
    d.exec("UPDATE config_result SET mad_ms = 0.5");  // n = 5 per configuration, two configurations
  }
  const auto r = run_volperf("--db " + db + " --json export --what averages");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json row = Json::parse(r.out)["rows"][0];
  CHECK(row["image_width"] == 256);
  CHECK(row["image_height"] == 256);
  // 1.96 x the standard error of the mean of two medians, each 1.2533 x 1.4826 x MAD / sqrt(n); no drift probes.
  const double se = 1.2533 * 1.4826 * 0.5 / std::sqrt(5.0);
  CHECK(row["spread_ms"].get<double>() == Approx(1.96 * std::sqrt(2 * se * se) / 2));
  const auto csv = run_volperf("--db " + db + " export --what averages");
  CHECK_THAT(csv.out, Catch::StartsWith("run,host,") && Catch::Contains(",image_width,image_height,mean_ms,configs,spread_ms\n"));
}
