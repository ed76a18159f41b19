// The collector on the real PoCL device with small generated volumes: completeness, crash safety
// (SIGINT and SIGKILL at random points, then --resume), concurrency and merging of real collections.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "collect/collector.hpp"
#include "collect/interleave.hpp"
#include "scene/sequence.hpp"
#include "core/error.hpp"
#include "store/database.hpp"
#include "store/merge.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

extern char** environ;

using namespace volperf;

namespace {

// Two small volumes of different shape, written as real files the collector reads. Also points the
// device locks of every collector this test starts at the test's own directory: ctest runs tests in
// parallel, and each test's collectors must only meet each other.
std::string write_volumes(const test::TempDir& dir) {
  setenv("VOLPERF_LOCK_DIR", dir.path().c_str(), 1);
  const std::string vdir = dir.file("volumes");
  std::filesystem::create_directories(vdir);
  volume::write_volume_set(volume::generate("sphere", {24, 24, 24}, 1), vdir, "sphere");
  volume::write_volume_set(volume::generate("phantom", {28, 20, 16}, 2), vdir, "phantom");
  return vdir;
}

std::string quick_args(const std::string& db, const std::string& volumes, int configs, int budget_ms) {
  return "--db " + db + " collect --no-bench --volumes " + volumes + " --configs " + std::to_string(configs) +
         " --image 40x32 --budget-ms " + std::to_string(budget_ms) + " --min-reps 2 --warmup 0 --seed 11";
}

std::int64_t count(const std::string& db, const std::string& sql) {
  auto handle = store::Database::open(db, {.create = false, .read_only = true});
  return handle.scalar_int(sql);
}

// Starts volperf in the background; stdout and stderr go to files.
pid_t spawn_volperf(const std::string& args, const std::string& out, const std::string& env = "") {
  const std::string cmd = env + " exec " + std::string(VOLPERF_BINARY) + " " + args + " >" + out + " 2>" + out + ".err";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) == 0);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Waits until the collector has taken its device lock and created its run (it does both before timing).
void wait_for_run(const std::string& db) {
  for (int i = 0; i < 600; ++i) {
    try {
      if (std::filesystem::exists(db) && count(db, "SELECT count(*) FROM run") > 0) return;
    } catch (const Error&) {
      // created but not yet migrated, or locked by the migration: try again
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  FAIL("no run appeared in " << db);
}

std::string only_run_uuid(const std::string& db) {
  auto handle = store::Database::open(db, {.create = false, .read_only = true});
  auto s = handle.prepare("SELECT uuid FROM run WHERE kind = 'collect'");
  REQUIRE(s.step());
  return s.text(0);
}

}  // namespace

TEST_CASE("the configuration sequence depends only on its seed", "[collect]") {
  const auto a = scene::configuration_sequence({20, 5, 64, 64});
  const auto b = scene::configuration_sequence({20, 5, 64, 64});
  const auto c = scene::configuration_sequence({20, 6, 64, 64});
  REQUIRE(a.size() == 20);
  std::set<std::string> hashes, transfer_functions;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(scene::config_hash(a[i]) == scene::config_hash(b[i]));
    hashes.insert(scene::config_hash(a[i]));
    transfer_functions.insert(a[i].tf.name());
    CHECK(a[i].rotate_x_deg >= 0);
    CHECK(a[i].rotate_x_deg <= 360);
    CHECK(a[i].distance >= 1.5);
    CHECK(a[i].distance <= 3.0);
  }
  CHECK(hashes.size() == 20);
  CHECK(transfer_functions.size() >= 3);
  CHECK(scene::config_hash(a[0]) != scene::config_hash(c[0]));
  // A fixed value of the generator guards against an accidental change of the sequence.
  scene::Random r(1);
  CHECK(r.next() == 0x910a2dec89025cc1ULL);
}

TEST_CASE("a collection stores every configuration of every volume with its samples", "[collect]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto db = dir.file("c.sqlite");
  const auto r = test::run_volperf("--json " + quick_args(db, volumes, 4, 0));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["status"] == "complete");
  CHECK(j["run_id"].get<std::string>().size() == 36);
  REQUIRE(j["averages"].size() == 2);
  for (const auto& a : j["averages"]) {
    CHECK(a["configs"] == 4);
    CHECK(a["mean_ms"].get<double>() > 0);
    CHECK(a["spread_ms"].get<double>() >= 0);
    CHECK_FALSE(a["device"].get<std::string>().empty());
  }
  CHECK(count(db, "SELECT count(*) FROM config_result WHERE status = 'ok'") == 8);
  CHECK(count(db, "SELECT count(*) FROM configuration") == 4);  // one sequence for both volumes
  CHECK(count(db, "SELECT min(n) FROM config_result") >= 2);
  CHECK(count(db, "SELECT count(*) FROM sample") == count(db, "SELECT sum(n) FROM config_result"));
  CHECK(count(db, "SELECT count(*) FROM config_result WHERE samples_taken > 0") == 8);
  // Provenance of the probe's choice: every result names its kernel variant and volume path.
  CHECK(count(db, "SELECT count(*) FROM config_result WHERE kernel_variant IN ('scalar', 'packet') AND "
                  "volume_path IN ('plain', 'pairs', 'image') AND tf_path IN ('table', 'segments')") == 8);
  CHECK(count(db, "SELECT count(*) FROM volume") == 2);
  CHECK(count(db, "SELECT count(*) FROM volume_average") == 2);
  // The empty frame (collect/empty_frame.hpp): once per run, verified to take no sample, in ms.
  CHECK(count(db, "SELECT count(*) FROM device_measurement WHERE metric = 'empty_frame' AND status = 'ok' AND "
                  "unit = 'ms' AND value > 0 AND n >= 10 AND min_value <= value AND value <= max_value") == 1);
  CHECK(test::run_volperf("db check --db " + db).exit_code == 0);
}

TEST_CASE("volumes are timed together in groups within the memory limit, a larger one alone", "[collect]") {
  using collect::interleave_groups;
  using Groups = std::vector<std::vector<std::size_t>>;
  CHECK(interleave_groups({}, 100).empty());
  CHECK(interleave_groups({10, 20, 30}, 100) == Groups{{0, 1, 2}});
  CHECK(interleave_groups({60, 50, 40, 10}, 100) == Groups{{0}, {1, 2, 3}});
  CHECK(interleave_groups({10, 500, 10}, 100) == Groups{{0}, {1}, {2}});  // too large: alone, as before
  CHECK(interleave_groups({100, 1}, 100) == Groups{{0}, {1}});
  CHECK(collect::interleave_limit_bytes(8ull << 30) == 1ull << 30);
  CHECK(collect::interleave_limit_bytes(1ull << 30) == 1ull << 28);
}

TEST_CASE("timing in rounds: every configuration gets a slice per round, anchors after each round", "[collect]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto db = dir.file("r.sqlite"), one = dir.file("one.sqlite");
  const auto r = test::run_volperf("--json " + quick_args(db, volumes, 3, 0) + " --rounds 4");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& a : j["averages"]) CHECK(a["anchors"] == 5);  // the first configuration and 4 probes
  CHECK(count(db, "SELECT count(*) FROM config_result WHERE status = 'ok'") == 6);
  CHECK(count(db, "SELECT min(n) FROM config_result") >= 4);  // at least one timed frame per slice
  CHECK(count(db, "SELECT count(*) FROM anchor_result") == 8);
  CHECK(count(db, "SELECT max(after_seq) FROM anchor_result") == 4 * 3 - 1);
  CHECK(count(db, "SELECT count(*) FROM run WHERE json_extract(parameters, '$.rounds') = 4") == 1);
  // The two volumes are timed together (collect/interleave.hpp): both volumes' probes after the first round
  // came before any configuration was stored (which happens in the last round). Volume by volume, the second
  // volume's first probe would come after every configuration of the first.
  CHECK(count(db, "SELECT count(*) FROM anchor_result WHERE after_seq = 2 AND finished_at <= "
                  "(SELECT min(finished_at) FROM config_result)") == 2);
  // One round is the thesis's way: anchors after every fourth configuration and after the last.
  REQUIRE(test::run_volperf(quick_args(one, volumes, 5, 0) + " --rounds 1").exit_code == 0);
  CHECK(count(one, "SELECT count(*) FROM anchor_result") == 4);  // after 3 and 4, for each volume
  CHECK(test::run_volperf(quick_args(one, volumes, 5, 0) + " --rounds 0").exit_code == 2);
}

TEST_CASE("SIGINT stops after the configuration, --resume completes the run", "[collect][crash]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto db = dir.file("i.sqlite");
  std::random_device rd;
  const int delay_ms = int(rd() % 1200);
  INFO("SIGINT after " << delay_ms << " ms");
  const pid_t pid = spawn_volperf(quick_args(db, volumes, 6, 120), dir.file("out"));
  wait_for_run(db);
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  kill(pid, SIGINT);
  const int code = wait_exit(pid);
  CHECK((code == 130 || code == 0));  // 0 when it had already finished
  REQUIRE(test::run_volperf("db check --db " + db).exit_code == 0);
  const auto uuid = only_run_uuid(db);
  if (code == 130) {
    CHECK(count(db, "SELECT count(*) FROM run WHERE status = 'partial'") == 1);
    CHECK_THAT(test::read_file(dir.file("out.err")), Catch::Contains("--resume " + uuid));
    const auto resumed = test::run_volperf("--db " + db + " collect --resume " + uuid);
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
  }
  CHECK(count(db, "SELECT count(*) FROM run WHERE status = 'complete'") == 1);
  CHECK(count(db, "SELECT count(*) FROM config_result") == 12);
  CHECK(count(db, "SELECT count(DISTINCT volume_id || '/' || seq) FROM config_result") == 12);
  CHECK(count(db, "SELECT count(*) FROM device_measurement WHERE metric = 'empty_frame'") == 1);  // not again on resume
}

TEST_CASE("SIGKILL at random points leaves a sound database that --resume completes", "[collect][crash]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto db = dir.file("k.sqlite");
  std::random_device rd;
  // Three kills at random moments of the same run; each time the database must pass the check.
  const pid_t first = spawn_volperf(quick_args(db, volumes, 6, 120), dir.file("out"));
  wait_for_run(db);
  std::this_thread::sleep_for(std::chrono::milliseconds(rd() % 900));
  kill(first, SIGKILL);
  wait_exit(first);
  REQUIRE(test::run_volperf("db check --db " + db).exit_code == 0);
  for (int round = 0; round < 2; ++round) {
    const int delay = 50 + int(rd() % 700);
    INFO("kill during resume after " << delay << " ms");
    const pid_t pid = spawn_volperf("--db " + db + " collect --resume latest", dir.file("out"));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    kill(pid, SIGKILL);
    wait_exit(pid);
    REQUIRE(test::run_volperf("db check --db " + db).exit_code == 0);
  }
  if (count(db, "SELECT count(*) FROM run") == 1 && count(db, "SELECT count(*) FROM run WHERE status = 'complete'") == 0) {
    const auto resumed = test::run_volperf("--db " + db + " collect --resume latest");
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
  }
  CHECK(count(db, "SELECT count(*) FROM run") == 1);
  CHECK(count(db, "SELECT count(*) FROM run WHERE status = 'complete'") == 1);
  CHECK(count(db, "SELECT count(*) FROM config_result") == 12);
  CHECK(count(db, "SELECT count(*) FROM sample") == count(db, "SELECT sum(n) FROM config_result"));
}

TEST_CASE("a second collector on the same device is refused, the database stays sound", "[collect]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto db = dir.file("two.sqlite");
  const pid_t first = spawn_volperf(quick_args(db, volumes, 4, 150), dir.file("first"));
  wait_for_run(db);
  const auto second = test::run_volperf(quick_args(db, volumes, 4, 150));
  const int first_code = wait_exit(first);
  CHECK(first_code == 0);
  // The first holds the device lock from before its run row exists until it ends (~1.2 s of timing).
  CHECK(second.exit_code == 1);
  CHECK_THAT(second.err, Catch::Contains("another volperf collection is measuring"));
  CHECK(test::run_volperf("db check --db " + db).exit_code == 0);
  CHECK(count(db, "SELECT count(*) FROM run WHERE status = 'complete'") >= 1);
}

TEST_CASE("bad collection input stops before anything is written", "[collect]") {
  test::TempDir dir;
  const auto db = dir.file("bad.sqlite");
  REQUIRE(test::run_volperf("db init --db " + db).exit_code == 0);
  const std::string before = test::read_file(db);
  test::write_file(dir.file("broken.nhdr"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"
                                            "data file: broken.raw\n");
  test::write_file(dir.file("broken.raw"), std::string(10, 'x'));
  const auto r = test::run_volperf("--db " + db + " collect --no-bench --volumes " + dir.file("broken.nhdr"));
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::Contains("broken"));
  CHECK(test::read_file(db) == before);
  CHECK(test::run_volperf("--db " + db + " collect --configs 0 --volumes " + dir.file("broken.nhdr")).exit_code == 2);
  CHECK(test::run_volperf("--db " + db + " collect --resume 00000000-0000-4000-8000-000000000000").exit_code == 2);
}

TEST_CASE("merging two real collections twice gives the counts of merging once", "[collect][merge]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const auto a = dir.file("a.sqlite"), b = dir.file("b.sqlite"), all = dir.file("all.sqlite");
  REQUIRE(test::run_volperf(quick_args(a, volumes, 2, 0)).exit_code == 0);
  REQUIRE(test::run_volperf(quick_args(b, volumes, 3, 0)).exit_code == 0);
  REQUIRE(test::run_volperf("merge --db " + all + " " + a + " " + b).exit_code == 0);
  const auto runs = count(all, "SELECT count(*) FROM run"), results = count(all, "SELECT count(*) FROM config_result");
  const auto samples = count(all, "SELECT count(*) FROM sample");
  CHECK(runs == 2);
  CHECK(results == 10);
  CHECK(count(all, "SELECT count(*) FROM device") == 1);  // same machine, same device
  CHECK(count(all, "SELECT count(*) FROM volume") == 2);
  REQUIRE(test::run_volperf("merge --db " + all + " " + b + " " + a).exit_code == 0);
  CHECK(count(all, "SELECT count(*) FROM run") == runs);
  CHECK(count(all, "SELECT count(*) FROM config_result") == results);
  CHECK(count(all, "SELECT count(*) FROM sample") == samples);
  CHECK(test::run_volperf("db check --db " + all).exit_code == 0);
}

TEST_CASE("scripts/nightly collects non-interactively, logs, and never overlaps", "[collect][nightly]") {
  test::TempDir dir;
  const auto volumes = write_volumes(dir);
  const std::string script = std::string(VOLPERF_SOURCE_DIR) + "/scripts/nightly";
  const std::string env = "VOLPERF_BIN=" + std::string(VOLPERF_BINARY) + " VOLPERF_DB=" + dir.file("n.sqlite") +
                          " VOLPERF_VOLUMES=" + volumes + " VOLPERF_LOG_DIR=" + dir.file("logs") +
                          " VOLPERF_COLLECT_ARGS='--no-bench --configs 2 --image 32x32 --budget-ms 0 --min-reps 1 --warmup 0'";
  REQUIRE(std::system((env + " " + script + " >/dev/null 2>&1").c_str()) == 0);
  CHECK(count(dir.file("n.sqlite"), "SELECT count(*) FROM run WHERE status = 'complete'") == 1);
  std::size_t logs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.file("logs")))
    if (entry.path().extension() == ".log") {
      ++logs;
      CHECK_THAT(test::read_file(entry.path().string()), Catch::Contains("exit code 0"));
    }
  CHECK(logs == 1);

  // While another nightly run holds the lock, a second one does not start (exit 75).
  const int fd = open(dir.file("logs/nightly.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  REQUIRE(fd >= 0);
  REQUIRE(flock(fd, LOCK_EX | LOCK_NB) == 0);
  const int status = std::system((env + " " + script + " 2>/dev/null").c_str());
  close(fd);
  CHECK(WEXITSTATUS(status) == 75);
  CHECK(count(dir.file("n.sqlite"), "SELECT count(*) FROM run") == 1);
}

TEST_CASE("collect --ladder makes every rung once, collects them all, and refuses rungs the kernels cannot address", "[collect][cli]") {
  test::TempDir dir;
  const std::string db = dir.file("l.sqlite"), rungs = dir.file("ladder");
  const std::string source = std::string(VOLPERF_SOURCE_DIR) + "/db/volumes/neghip_64x64x64_uint8.nhdr";
  const std::string args = "--db " + db + " collect --quick --no-bench --configs 2 --budget-ms 5 --ladder --ladder-dir " +
                           rungs + " --ladder-edges 20,28 --ladder-kinds cloud --ladder-sources " + source;
  const auto first = run_volperf(args);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  CHECK_THAT(first.err, Catch::Contains("ladder: 4 rungs in " + rungs + " (4 written now"));
  for (const char* stem : {"cloud_20x20x20_uint8", "cloud_28x28x28_uint8", "neghip_64x64x64_uint8_to_20x20x20",
                           "neghip_64x64x64_uint8_to_28x28x28"})
    CHECK(std::filesystem::exists(rungs + "/" + stem + ".nhdr"));
  {
    auto d = store::Database::open(db, {.create = false, .read_only = true});
    // The ladder's four volumes beside the default set (db/volumes is not collected with --ladder alone).
    CHECK(d.scalar_int("SELECT count(DISTINCT volume_id) FROM config_result") == 4);
    CHECK(d.scalar_int("SELECT count(*) FROM volume WHERE name = 'neghip_64x64x64_uint8_to_28x28x28' AND dim_x = 28") == 1);
  }
  // Again: found, not made.
  const auto second = run_volperf(args);
  CHECK(second.exit_code == 0);
  CHECK_THAT(second.err, Catch::Contains("(0 written now"));
  // Beyond what the kernels address, or ladder options without --ladder: usage errors, nothing collected.
  const auto big = run_volperf("--db " + db + " collect --quick --ladder --ladder-dir " + rungs + " --ladder-edges 2048");
  CHECK(big.exit_code == 2);
  CHECK_THAT(big.err, Catch::Contains("each edge must be 2..1290 voxels"));
  CHECK(run_volperf("--db " + db + " collect --quick --ladder-edges 64").exit_code == 2);
  CHECK(run_volperf("--db " + db + " collect --quick --ladder --ladder-kinds blob").exit_code == 2);
}
