// volperf report logo|lovo through the real binary on the imported AIWC data.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "support.hpp"

using volperf::test::read_file;
using volperf::test::run_volperf;
using volperf::test::TempDir;

namespace {

std::string import_aiwc(TempDir& dir) {
  const std::string db = dir.file("aiwc.sqlite"), src = std::string(VOLPERF_SOURCE_DIR) + "/db/external/aiwc/";
  REQUIRE(run_volperf("--db " + db + " import --format aiwc --devices " + src + "aiwc-devices.csv --timings " + src +
                      "aiwc-kernel-times.csv")
              .exit_code == 0);
  return db;
}

std::set<std::string> keys(const nlohmann::json& object) {
  std::set<std::string> out;
  for (const auto& [k, v] : object.items()) out.insert(k);
  return out;
}

}  // namespace

TEST_CASE("report logo --format json has exactly the documented fold and summary fields", "[model]") {
  TempDir dir;
  const std::string db = import_aiwc(dir);
  const auto r = run_volperf("--db " + db + " report logo --format json --model thesis-unseen-gpu,naive-ratio --out " +
                             dir.file("out") + " --no-ablation");
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("wrote " + dir.file("out") + "/logo.json"));
  const auto j = nlohmann::json::parse(read_file(dir.file("out/logo.json")));
  REQUIRE(j["folds"].size() == 2 * 15 * 104);  // 11 GPUs and 4 CPUs
  CHECK(keys(j["folds"][0]) == std::set<std::string>{"model", "device", "workload", "measured_ms", "predicted_ms",
                                                     "low_ms", "high_ms", "rel_error"});
  REQUIRE(j["summary"].size() == 2);
  CHECK(keys(j["summary"][0]) ==
        std::set<std::string>{"model", "median_rel_error", "mean_rel_error", "r2", "coverage_80", "fit_ms"});
  CHECK(j["summary"][0]["model"] == "thesis-unseen-gpu");
  // The summary agrees with the folds it summarises.
  std::vector<double> errors;
  for (const auto& f : j["folds"])
    if (f["model"] == "naive-ratio") errors.push_back(f["rel_error"].get<double>());
  std::sort(errors.begin(), errors.end());
  const double median = 0.5 * (errors[errors.size() / 2 - 1] + errors[errors.size() / 2]);
  CHECK(j["summary"][1]["median_rel_error"].get<double>() == Approx(median));
  CHECK(j["fold_features"].size() == 2 * 15);
  CHECK(j["best_model"] == "thesis-unseen-gpu");  // naive-ratio is a reference, never "best"
}

TEST_CASE("every scheme's JSON carries the intervals and their coverage, transfer predicts only GPUs", "[model]") {
  TempDir dir;
  const std::string db = import_aiwc(dir);
  for (const char* scheme : {"logo", "lovo", "transfer --from cpu --to gpu"}) {
    INFO(scheme);
    const auto r = run_volperf("--db " + db + " report " + scheme + " --format json --model naive-ratio --no-ablation --out " +
                               dir.file("out"));
    REQUIRE(r.exit_code == 0);
    const std::string name = std::string(scheme).substr(0, std::string(scheme).find(' '));
    const auto j = nlohmann::json::parse(read_file(dir.file("out/" + name + ".json")));
    CHECK(j["report"] == name);
    REQUIRE(!j["folds"].empty());
    std::size_t inside = 0, with = 0;
    for (const auto& f : j["folds"]) {
      REQUIRE((f.contains("low_ms") && f.contains("high_ms")));
      if (!f["low_ms"].is_number() || !f["predicted_ms"].is_number()) continue;
      ++with;
      const double lo = f["low_ms"], hi = f["high_ms"], m = f["measured_ms"];
      CHECK(lo <= hi);
      inside += lo <= m && m <= hi;
    }
    REQUIRE(with > 0);
    REQUIRE(j["summary"][0]["coverage_80"].is_number());
    CHECK(j["summary"][0]["coverage_80"].get<double>() == Approx(double(inside) / double(with)));
  }
  const auto t = nlohmann::json::parse(read_file(dir.file("out/transfer.json")));
  CHECK(t["from"] == "cpu");
  CHECK(t["to"] == "gpu");
  CHECK(t["folds"].size() == 11u * 104u);  // every GPU timing, each predicted with its kernel's GPU times held out
  CHECK(run_volperf("--db " + db + " report transfer --from gpu --to gpu --out " + dir.file("out")).exit_code == 2);
  CHECK(run_volperf("--db " + db + " report transfer --from accelerator --out " + dir.file("out")).exit_code == 3);
}

TEST_CASE("report lovo writes self-contained HTML and Markdown with the ablation table", "[model]") {
  TempDir dir;
  const std::string db = import_aiwc(dir);
  const std::string models = " --model thesis-unseen-volume,latency-throughput,naive-ratio --out " + dir.file("out");
  REQUIRE(run_volperf("--db " + db + " report lovo --format html" + models).exit_code == 0);
  const std::string html = read_file(dir.file("out/lovo.html"));
  CHECK_THAT(html, Catch::StartsWith("<!DOCTYPE html>") && Catch::Contains("<svg") && Catch::Contains("Feature ablation"));
  CHECK_THAT(html, !Catch::Contains("<script") && !Catch::Contains("https://") && !Catch::Contains("<link"));
  std::string without_namespace = html;
  for (std::size_t at; (at = without_namespace.find("http://www.w3.org/2000/svg")) != std::string::npos;)
    without_namespace.erase(at, 26);
  CHECK_THAT(without_namespace, !Catch::Contains("http://"));
  REQUIRE(run_volperf("--db " + db + " report lovo --format md" + models).exit_code == 0);
  const std::string md = read_file(dir.file("out/lovo.md"));
  CHECK_THAT(md, Catch::Contains("| latency-throughput |") && Catch::Contains("bw, cores, log_size | linear"));
  CHECK_THAT(md, Catch::Contains("Best model: **latency-throughput**"));
}

TEST_CASE("report refuses unknown models (exit 2) and an empty database (exit 3)", "[model]") {
  TempDir dir;
  const std::string db = dir.file("empty.sqlite");
  REQUIRE(run_volperf("--db " + db + " db init").exit_code == 0);
  const auto empty = run_volperf("--db " + db + " report logo --out " + dir.file("out"));
  CHECK(empty.exit_code == 3);
  CHECK_THAT(empty.err, Catch::Contains("no timings to report on"));
  const auto unknown = run_volperf("--db " + db + " report logo --model magic --out " + dir.file("out"));
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Catch::Contains("unknown model 'magic'"));
}

TEST_CASE("report transfer across suites: AIWC to Blender 2.79 and back, with the shipped data", "[model][transfer]") {
  TempDir dir;
  const std::string db = import_aiwc(dir), blender = std::string(VOLPERF_SOURCE_DIR) + "/db/external/blender279/";
  REQUIRE(run_volperf("--db " + db + " import --source blender279 --devices " + blender + "blender279-devices.csv --timings " +
                      blender + "blender279-timings.csv")
              .exit_code == 0);
  // Blender's GPU timings (269 of its 75 GPUs x 6 scenes exist) and AIWC's (11 GPUs x 104 kernel sizes).
  for (const auto& [train, test, gpu_rows] : std::vector<std::tuple<std::string, std::string, std::size_t>>{
           {"aiwc", "blender279", 269}, {"blender279", "aiwc", 1144}}) {
    INFO(train << " -> " << test);
    const auto r = run_volperf("--db " + db + " report transfer --train-source " + train + " --test-source " + test +
                               " --model pooled-loglog-bw,naive-ratio --format json --out " + dir.file("out"));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_file(dir.file("out/transfer-" + train + "-to-" + test + ".json")));
    CHECK(j["train_source"] == train);
    CHECK(j["test_source"] == test);
    REQUIRE(j["summary"].size() == 2);
    CHECK(j["folds"].size() == 2 * gpu_rows);
    // Every held-out timing is one of the test suite's (AIWC's workloads are application/kernel/size).
    for (const auto& f : j["folds"])
      CHECK((f["workload"].get<std::string>().find('/') != std::string::npos) == (test == "aiwc"));
  }
  CHECK(run_volperf("--db " + db + " report transfer --train-source aiwc --out " + dir.file("out")).exit_code == 2);
  CHECK(run_volperf("--db " + db + " report transfer --train-source aiwc --test-source aiwc --out " + dir.file("out")).exit_code == 2);
  CHECK(run_volperf("--db " + db + " report transfer --train-source aiwc --test-source nothing --out " + dir.file("out")).exit_code == 3);
}

TEST_CASE("report logo --by architecture holds out architectures, and needs devices that have one", "[model]") {
  TempDir dir;
  const std::string db = import_aiwc(dir), blender = std::string(VOLPERF_SOURCE_DIR) + "/db/external/blender279/";
  // AIWC's devices carry no architecture: nothing to leave out (exit 3).
  const auto none = run_volperf("--db " + db + " report logo --by architecture --model pooled-loglog-bw --out " + dir.file("out"));
  CHECK(none.exit_code == 3);
  CHECK_THAT(none.err, Catch::Contains("no device has an architecture"));
  REQUIRE(run_volperf("--db " + db + " import --source blender279 --devices " + blender + "blender279-devices.csv --timings " +
                      blender + "blender279-timings.csv")
              .exit_code == 0);
  const auto r = run_volperf("--db " + db + " report logo --by architecture --source blender279 --device-type gpu "
                             "--model pooled-loglog-bw --format json --out " + dir.file("out"));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(read_file(dir.file("out/loao.json")));
  CHECK(j["held_out"] == "architecture");
  CHECK_THAT(j["title"].get<std::string>(), Catch::StartsWith("Leave one architecture out"));
  REQUIRE(j["folds"].size() == 269);  // every Blender GPU timing, each predicted without its architecture
  CHECK(run_volperf("--db " + db + " report logo --by vendor --out " + dir.file("out")).exit_code == 2);
}
