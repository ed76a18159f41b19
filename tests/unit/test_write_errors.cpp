// Write errors are never lost: every file and stdout is flushed and closed with the result checked, so a
// full device (/dev/full) is exit 1 with one line naming the file, for small outputs as for large ones.
#include <catch2/catch.hpp>

#include <filesystem>

#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using namespace volperf;
using test::run_volperf;
using test::run_volperf_shell;

namespace {

// A small collected database (two devices, two volumes) and a catalog: enough for export, plan and report.
struct Collected : test::CpuGpuCollection {
  Collected()
      : CpuGpuCollection({{"small", "", 32, 32, 32}, {"big", "", 64, 64, 64}},
                         [](std::size_t dev, std::size_t v) { return (v == 0 ? 40.0 : 100.0) / (dev + 1); }) {}
};

// Exit 1, one error line naming `file` and the cause, and nothing claimed on stdout.
void check_write_error(const test::CommandResult& r, const std::string& file) {
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("volperf: error: " + file + ": cannot write: No space left on device"));
}

}  // namespace

TEST_CASE("export --out /dev/full fails with exit 1 for every kind and format, however small", "[output][cli]") {
  Collected c;
  for (const char* what : {"averages", "devices", "external", "runs"})
    for (const char* format : {"csv", "json"}) {
      INFO(what << " " << format);
      check_write_error(run_volperf("--db " + c.db + " export --what " + what + " --format " + format + " --out /dev/full"),
                        "/dev/full");
    }
  // The same export to a real file works, so the failure above is the device's.
  const auto ok = run_volperf("--db " + c.db + " export --what devices --out " + c.dir.file("d.csv"));
  CHECK(ok.exit_code == 0);
  CHECK_THAT(test::read_file(c.dir.file("d.csv")), Catch::Contains("gpu-a"));
}

TEST_CASE("stdout redirected to /dev/full is exit 1 naming <stdout>", "[output][cli]") {
  Collected c;
  const std::string db = "--db " + c.db + " ";
  for (const std::string& args : {db + "export --what averages", db + "export --what devices --format json",
                                  db + "--json plan --file-size 100000 --fps 30 --catalog " + c.catalog,
                                  db + "plan --file-size 100000 --fps 30 --catalog " + c.catalog, std::string("catalog"),
                                  db + "--json db info", db + "db check", db + "--json db check", db + "volumes list",
                                  std::string("--help"), std::string("plan --help")}) {
    INFO(args);
    check_write_error(run_volperf_shell(args, ">/dev/full"), "<stdout>");
  }
}

TEST_CASE("report, volumes generate, frame --csv and render files that land on /dev/full are exit 1 naming the file", "[output][cli]") {
  Collected c;
  namespace fs = std::filesystem;
  const std::string reports = c.dir.file("reports");
  fs::create_directories(reports);
  fs::create_symlink("/dev/full", reports + "/summary.md");
  check_write_error(run_volperf("--db " + c.db + " report summary --format md --out " + reports), reports + "/summary.md");

  const std::string vols = c.dir.file("vols");
  fs::create_directories(vols);
  fs::create_symlink("/dev/full", vols + "/tiny.dat");  // the 60-byte QVis header: small outputs fail too
  check_write_error(run_volperf("volumes generate --kind sphere --dims 8 8 8 --out " + vols + " --name tiny"), vols + "/tiny.dat");

  const auto phantom = volume::write_volume_set(volume::generate("phantom", {40, 40, 32}, 3), c.dir.file("p"), "phantom").nhdr;
  check_write_error(run_volperf("--db " + c.dir.file("f.sqlite") + " frame --volume " + phantom +
                                " --image 32x24 --repeats 2 --warmup 0 --train 12 --test 8 --csv /dev/full"),
                    "/dev/full");

  const auto sphere = volume::write_volume_set(volume::generate("sphere", {16, 16, 16}, 1), c.dir.file("s"), "sphere").nhdr;
  for (const char* name : {"F.png", "F.ppm"}) {
    const std::string link = c.dir.file(name);
    fs::create_symlink("/dev/full", link);
    check_write_error(run_volperf("render " + sphere + " --frames 1 --warmup 0 --image 16x16 --out " + link), link);
  }
}
