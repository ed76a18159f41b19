// Read-only commands on a database they may not write: in a read-only folder, a 0444 file owned by another
// user, a WAL left by a killed writer. Root ignores file modes, so as root these tests run the binary as
// 'nobody' (setpriv); where no unprivileged path exists they exit 77, which CTest reports as skipped (the
// [readonly] tag is hidden from discovery and registered by CMakeLists.txt with SKIP_RETURN_CODE 77).
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

using namespace volperf;
namespace fs = std::filesystem;

namespace {

const std::string as_nobody = "setpriv --reuid=nobody --regid=nogroup --clear-groups";

// A copy of the binary in a folder every user may enter: the checkout may lie in a folder only its owner can
// (mktemp -d makes 0700 ones), where 'nobody' cannot execute the built binary.
const std::string& readable_binary() {
  static test::TempDir dir;
  static const std::string copy = [] {
    const std::string path = dir.file("volperf");
    fs::copy_file(VOLPERF_BINARY, path, fs::copy_options::overwrite_existing);
    fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                    fs::perms::others_read | fs::perms::others_exec);
    fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                              fs::perms::others_exec);
    return path;
  }();
  return copy;
}

// The built binary run with `prefix` (another user), through the readable copy.
test::CommandResult run_volperf_shell(const std::string& args, const std::string& redirect, const std::string& prefix) {
  return test::run_volperf_shell(args, redirect, prefix, readable_binary());
}

// The prefix that runs a command as a user bound by file modes, or exits 77 (skipped) when there is none.
std::string unprivileged_prefix(const std::string& read_only_dir) {
  const std::string probe = read_only_dir + "/probe";
  const std::string prefix = geteuid() == 0 ? as_nobody : "";
  // The probe runs the way the tests do (through env), so it cannot pass where they would fail.
  const int can_run = run_volperf_shell("--version", "", prefix).exit_code;
  const int can_write = std::system((prefix + " sh -c 'echo x >" + probe + "' 2>/dev/null").c_str());
  std::error_code ec;
  fs::remove(probe, ec);
  if (can_run != 0 || can_write == 0) {
    std::cerr << "SKIPPED: no user bound by file modes (" << (can_run != 0 ? "setpriv --reuid=nobody failed" : "the folder is writable")
              << ")\n";
    std::exit(77);
  }
  return prefix;
}

std::set<std::string> listing(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

void populate(const std::string& db) {
  auto d = store::Database::open(db);
  test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}},
                          {{"small", "", 32, 32, 32}, {"big", "", 64, 64, 64}},
                          [](std::size_t, std::size_t v) { return v == 0 ? 40.0 : 100.0; }, 256, 256);
}

// A populated database in a folder nobody may write once lock() is called, and a one-GPU catalog in `out`,
// where the commands write their reports (writable by the unprivileged user).
struct ReadOnlyFolder {
  test::TempDir dir, out;
  std::string folder = dir.file("ro"), db = folder + "/v.sqlite", catalog = out.file("catalog.csv");
  ReadOnlyFolder() {
    fs::create_directories(folder);
    populate(db);
    test::write_file(catalog, test::catalog_csv({{"NVIDIA", "Test A", 300, 8, 300}}));
  }
  void lock() const {
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
    fs::permissions(out.path(), fs::perms::all);
  }
};

}  // namespace

TEST_CASE("read-only commands work on a database in a read-only folder and leave it as it was", "[.][readonly]") {
  ReadOnlyFolder ro;
  const std::string &folder = ro.folder, &db = ro.db, &catalog = ro.catalog;
  ro.lock();
  const std::string prefix = unprivileged_prefix(folder);
  const std::string bytes = test::read_file(db);
  const auto files = listing(folder);

  for (const std::string& args : std::vector<std::string>{"db info", "--json db check", "volumes list", "export --what averages",
                                  "export --what devices --format json", "-v plan --file-size 100000 --fps 30 --catalog " + catalog,
                                  "report summary --format md --out " + ro.out.file("reports")}) {
    INFO(args);
    const auto r = run_volperf_shell("--db " + db + " " + args, "", prefix);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.err, !Catch::Contains("readonly database"));
    if (args.rfind("-v plan", 0) == 0) CHECK_THAT(r.err, Catch::Contains("not cached"));
  }
  CHECK(listing(folder) == files);  // no -wal, no -shm
  CHECK(test::read_file(db) == bytes);

  // A write needs write access: refused with the path, the file as it was.
  const auto init = run_volperf_shell("--db " + db + " db init", "", prefix);
  CHECK(init.exit_code == 5);
  CHECK_THAT(init.err, Catch::Contains(db));
  CHECK(test::read_file(db) == bytes);
}

TEST_CASE("plan --volume on a database it may not write reads the file each time and stores nothing", "[.][readonly]") {
  ReadOnlyFolder ro;
  const std::string &folder = ro.folder, &db = ro.db, &catalog = ro.catalog;
  const auto set = volume::write_volume_set(volume::generate("phantom", {40, 40, 40}, 2), ro.out.path().string(), "p");
  for (const auto& f : {catalog, set.nhdr, set.raw, set.dat}) fs::permissions(f, fs::perms::owner_all | fs::perms::others_read);
  ro.lock();
  const std::string prefix = unprivileged_prefix(folder);
  const std::string bytes = test::read_file(db);
  const auto files = listing(folder);
  for (int call = 0; call < 2; ++call) {
    const auto r = run_volperf_shell("--db " + db + " --json plan --volume " + set.nhdr + " --fps 30 --catalog " + catalog, "", prefix);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.err, Catch::Contains("the database is not writable here") && Catch::Contains("was not stored"));
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["volume_file"]["pass_cached"] == false);  // nothing was stored, so the second call reads it again
    CHECK(j["volume_file"]["content_hash"] == volume::content_hash(volume::load(set.nhdr)));
  }
  CHECK(listing(folder) == files);
  CHECK(test::read_file(db) == bytes);
}

TEST_CASE("a 0444 database owned by another user in a writable folder is read without creating files", "[.][readonly]") {
  test::TempDir dir;
  const std::string folder = dir.file("rw"), db = folder + "/v.sqlite";
  fs::create_directories(folder);
  populate(db);
  fs::permissions(db, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(folder, fs::perms::all);
  // A folder the unprivileged user may write cannot bind it: probe with a read-only sibling instead.
  const std::string ro = dir.file("probe-ro");
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read | fs::perms::others_exec);
  const std::string prefix = unprivileged_prefix(ro);
  const std::string bytes = test::read_file(db);
  const auto files = listing(folder);
  for (const char* args : {"db info", "db check", "export --what runs"}) {
    const auto r = run_volperf_shell("--db " + db + " " + args, "", prefix);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 0);
  }
  CHECK(listing(folder) == files);
  CHECK(test::read_file(db) == bytes);
}

TEST_CASE("a WAL left by a killed writer is read from a read-only folder, with its last transaction", "[.][readonly]") {
  test::TempDir dir;
  const std::string live = dir.file("live.sqlite"), folder = dir.file("ro"), db = folder + "/v.sqlite";
  fs::create_directories(folder);
  populate(live);
  {
    // The writer's last transaction is only in the log: copy the three files while it is still open.
    auto writer = store::Database::open(live);
    writer.exec("PRAGMA wal_autocheckpoint = 0");
    writer.exec("UPDATE device SET name = 'renamed-in-the-log'");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::copy_file(live + suffix, db + suffix);
  }
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read | fs::perms::others_exec);
  const std::string prefix = unprivileged_prefix(folder);
  const auto files = listing(folder);
  const auto r = run_volperf_shell("--db " + db + " export --what devices", "", prefix);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("renamed-in-the-log"));
  CHECK(listing(folder) == files);

  // Without its -shm the log cannot be read without creating one: refused, naming the file, exit 5.
  fs::permissions(folder, fs::perms::all);
  fs::remove(db + "-shm");
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read | fs::perms::others_exec);
  const auto refused = run_volperf_shell("--db " + db + " db info", "", prefix);
  CHECK(refused.exit_code == 5);
  CHECK_THAT(refused.err, Catch::Contains(db + ": has a write-ahead log"));
}

TEST_CASE("merge reads a source in a read-only folder and creates nothing beside it", "[.][readonly]") {
  test::TempDir dir;
  const std::string folder = dir.file("ro"), source = folder + "/source.sqlite", target_dir = dir.file("rw");
  fs::create_directories(folder);
  fs::create_directories(target_dir);
  populate(source);
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(target_dir, fs::perms::all);
  const std::string prefix = unprivileged_prefix(folder);
  const std::string bytes = test::read_file(source);
  const auto files = listing(folder);
  const auto r = run_volperf_shell("--db " + target_dir + "/all.sqlite --json merge " + source, "", prefix);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("\"run\": 1"));
  CHECK(listing(folder) == files);
  CHECK(test::read_file(source) == bytes);
}
