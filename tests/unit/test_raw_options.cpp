// The one parser of --dims/--type/--endian/--spacing (src/cli/raw_options.hpp), directly and through every
// command that reads a bare raw volume: render and volumes inspect/add refuse the same bad values alike.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/raw_options.hpp"
#include "core/error.hpp"
#include "support.hpp"

using volperf::test::run_volperf;

namespace {

std::string usage_error(const volperf::cli::RawOptions& o) {
  try {
    volperf::cli::raw_spec(o);
  } catch (const volperf::Error& e) {
    CHECK(e.kind() == volperf::ErrorKind::Usage);
    return e.what();
  }
  FAIL("accepted");
  return "";
}

}  // namespace

TEST_CASE("raw_spec: nothing given is no raw file, and a spacing must be positive and finite", "[volume]") {
  using volperf::cli::RawOptions;
  CHECK_FALSE(volperf::cli::raw_spec(RawOptions{}).has_value());
  const auto spec = volperf::cli::raw_spec({{4, 5, 6}, "uint16", "big", {0.5, 1, 2}});
  REQUIRE(spec.has_value());
  CHECK(spec->dims == std::array<std::uint32_t, 3>{4, 5, 6});
  CHECK(spec->type == volperf::volume::ValueType::UInt16);
  CHECK(spec->big_endian);
  CHECK(spec->spacing == std::array<double, 3>{0.5, 1, 2});
  CHECK(volperf::cli::raw_spec({{4, 5, 6}, "uint8", "", {}})->spacing == std::array<double, 3>{1, 1, 1});
  CHECK_THAT(usage_error({{4, 4, 4}, "uint8", "", {1, 0, 1}}), Catch::Contains("--spacing values must be positive"));
  CHECK_THAT(usage_error({{4, 4, 4}, "uint8", "", {1, -2, 1}}), Catch::Contains("--spacing values must be positive"));
  CHECK_THAT(usage_error({{4, 4, 4}, "uint8", "", {1, 1, INFINITY}}), Catch::Contains("finite"));
  CHECK_THAT(usage_error({{4, 4, 4}, "uint8", "", {NAN, 1, 1}}), Catch::Contains("--spacing values must be positive"));
  CHECK_THAT(usage_error({{}, "", "big", {}}), Catch::Contains("needs both --dims X Y Z and --type T"));
  CHECK_THAT(usage_error({{}, "", "", {1, 1, 1}}), Catch::Contains("needs both --dims X Y Z and --type T"));
  CHECK_THAT(usage_error({{4, 4, 4}, "", "", {}}), Catch::Contains("needs both --dims X Y Z and --type T"));
}

TEST_CASE("render and volumes inspect/add check --spacing and the raw options alike", "[volume][render][cli]") {
  volperf::test::TempDir dir;
  const std::string raw = dir.file("x.raw");
  std::string voxels(8 * 8 * 8, '\0');
  for (std::size_t i = 0; i < voxels.size(); ++i) voxels[i] = char(i % 251);
  volperf::test::write_file(raw, voxels);
  const std::string described = raw + " --dims 8 8 8 --type uint8";
  const std::string db = " --db " + dir.file("v.sqlite");
  const std::vector<std::string> commands = {"render --image 16x16 --frames 1 --warmup 0 ", "volumes inspect ",
                                             db + " volumes add "};
  for (const auto& command : commands) {
    INFO(command);
    for (const char* bad : {"0 1 1", "1 -2 1", "1 1 0"}) {
      const auto r = run_volperf(command + described + " --spacing " + bad);
      CHECK(r.exit_code == 2);
      CHECK_THAT(r.err, Catch::Contains("--spacing values must be positive"));
    }
    const auto endian_only = run_volperf(command + raw + " --endian big");
    CHECK(endian_only.exit_code == 2);
    CHECK_THAT(endian_only.err, Catch::Contains("needs both --dims X Y Z and --type T"));
    const auto good = run_volperf(command + described + " --spacing 1 1 2.5");
    INFO(good.err);
    CHECK(good.exit_code == 0);
  }
  const auto j = nlohmann::json::parse(run_volperf("--json volumes inspect " + described + " --spacing 1 1 2.5").out);
  CHECK(j["spacing"] == nlohmann::json({1.0, 1.0, 2.5}));
}
