// volperf plan --workload through the real binary: fleets, their probabilities and assignment, the first line,
// --prices, and bad workload files (exit 3, one line naming file and field, the database untouched).
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "plan_support.hpp"
#include "support.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

struct Mix {
  test::TempDir dir;
  std::string db = test::four_gpu_collection(dir), workload = dir.file("mix.json");
  explicit Mix(const std::string& sessions, const std::string& extra = "") {
    test::write_file(workload, "{\"sessions\": [" + sessions + "]" + extra + "}");
  }
  test::CommandResult run(const std::string& args = "") const {
    return run_volperf("--db " + db + " plan --workload " + workload + " " + args);
  }
  Json json(const std::string& args = "") const {
    const auto r = run("--format json " + args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return Json::parse(r.out);
  }
};

const std::string two_sessions =
    R"({"name": "ct", "file_size": 16777216, "image": "512x512", "fps": 10, "users": 6},
       {"name": "mri", "file_size": 2097152, "dims": [128, 128, 128], "bits": 8, "image": "256x256", "fps": 20, "users": 3})";

}  // namespace

TEST_CASE("plan --workload: priced fleets with their assignment and the probability every session meets its rate", "[plan][workload]") {
  const Mix mix(two_sessions, R"(, "headroom": 0.25, "gpus_per_node": 4)");
  const Json j = mix.json();
  INFO(j["message"].get<std::string>());
  REQUIRE(j["fleets"].size() > 5);
  double last_price = 0, last_pareto = -1;
  for (const auto& f : j["fleets"]) {
    INFO(f["gpu"] << " x " << f["count"]);
    CHECK(f["price_usd"].get<double>() >= last_price);  // ranked by price
    last_price = f["price_usd"].get<double>();
    CHECK(f["price_usd"].get<double>() == Approx(f["unit_price_usd"].get<double>() * f["count"].get<int>()));
    CHECK(f["nodes"] == (f["count"].get<int>() + 3) / 4);
    CHECK(f["count"].get<int>() >= f["lower_bound"].get<int>());
    REQUIRE(f["sessions"].size() == 2);
    // Every user placed, every GPU within the headroom at the predicted times, its memory within the card.
    int users[2] = {0, 0}, gpus = 0;
    for (const auto& g : f["assignment"]) {
      gpus += g["group"].get<int>();
      CHECK(g["utilisation"].get<double>() <= 0.75 + 1e-9);
      CHECK(g["memory_bytes"].get<double>() <= g["usable_bytes"].get<double>());
      for (const auto& u : g["users"]) users[u["session"] == "ct" ? 0 : 1] += u["users"].get<int>();
    }
    CHECK(users[0] == 6);
    CHECK(users[1] == 3);
    CHECK(gpus == f["count"]);
    // All meeting cannot be likelier than any one session meeting.
    const double all = f["p_meets_all"].get<double>();
    for (const auto& s : f["sessions"]) CHECK(all <= s["p_meets"].get<double>() + 1e-12);
  }
  for (int i : j["pareto"]) {
    const double p = j["fleets"][std::size_t(i)]["p_meets_all"].get<double>();
    CHECK(p > last_pareto);
    last_pareto = p;
  }
  // The first line names the cheapest fleet at >= 50 % when there is one, else says none is likely.
  const std::string message = j["message"];
  INFO(message);
  const Json& first = j["picks"][0];
  if (first["fleet"].is_null()) {
    CHECK_THAT(message, Catch::Contains("is likely to serve") && Catch::StartsWith("No fleet"));
    for (const auto& f : j["fleets"]) CHECK(f["p_meets_all"].get<double>() < 0.5);
  } else {
    const Json& f = j["fleets"][first["fleet"].get<std::size_t>()];
    CHECK(f["p_meets_all"].get<double>() >= 0.5);
    CHECK_THAT(message, Catch::StartsWith("Cheapest fleet likely to serve 2 session(s), 9 user(s)") &&
                            Catch::Contains(std::to_string(f["count"].get<int>()) + " x " + f["gpu"].get<std::string>()));
    for (std::size_t k = 0; k < first["fleet"].get<std::size_t>(); ++k)
      CHECK(j["fleets"][k]["p_meets_all"].get<double>() < 0.5);  // it is the cheapest such
  }
  // A people's table and the same first line.
  const auto table = mix.run();
  REQUIRE(table.exit_code == 0);
  CHECK_THAT(table.out, Catch::Contains("Pareto set") && Catch::Contains(message));
}

TEST_CASE("plan --workload: a budget leaves out dearer fleets, and a GPU without a price is said to be left out", "[plan][workload]") {
  const Mix all(two_sessions);
  const Json j = all.json();
  REQUIRE(j["fleets"].size() > 3);
  const double cap = j["fleets"][2]["price_usd"].get<double>();
  const Mix budget(two_sessions, ", \"budget_usd\": " + std::to_string(cap));
  const Json b = budget.json();
  for (const auto& f : b["fleets"]) CHECK(f["price_usd"].get<double>() <= cap);
  CHECK(b["fleets_over_budget"].get<int>() > 0);
  // Data-centre parts have no launch price in the catalog: listed, not ranked.
  bool h100 = false;
  for (const auto& name : j["without_price"]) h100 = h100 || name.get<std::string>().find("H100") != std::string::npos;
  CHECK(h100);
  // --prices gives them one, with its source.
  test::write_file(all.dir.file("prices.csv"), "gpu,price_usd,source,date\nH100 SXM5 80 GB,100,quote 17,2026-11-02\n");
  const Json priced = all.json("--prices " + all.dir.file("prices.csv"));
  bool found = false;
  for (const auto& f : priced["fleets"])
    if (f["gpu"] == "H100 SXM5 80 GB") {
      found = true;
      CHECK(f["unit_price_usd"] == 100);
      CHECK_THAT(f["price_source"].get<std::string>(), Catch::Contains("quote 17 (2026-11-02)"));
    }
  CHECK(found);
  for (const auto& name : priced["without_price"]) CHECK(name != "H100 SXM5 80 GB");
}

TEST_CASE("plan --prices: one row per catalog GPU, an unknown one is exit 3 naming file and line", "[plan][workload]") {
  const Mix mix(two_sessions);
  test::write_file(mix.dir.file("p.csv"), "gpu,price_usd\nGeForce RTX 4080,1499\nNo Such GPU,100\n");
  auto r = run_volperf("--db " + mix.db + " plan --file-size 2097152 --fps 30 --prices " + mix.dir.file("p.csv"));
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::Contains("p.csv:3:") && Catch::Contains("'No Such GPU' is not a catalog GPU"));
  test::write_file(mix.dir.file("p.csv"), "gpu,price_usd\ngeforce rtx 4080,1234\n");
  r = run_volperf("--db " + mix.db + " --json plan --file-size 2097152 --fps 30 --prices " + mix.dir.file("p.csv"));
  REQUIRE(r.exit_code == 0);
  bool seen = false;
  const Json plan = Json::parse(r.out);  // bound first: a temporary's member in a range-for would dangle
  for (const auto& row : plan["rows"])
    if (row["gpu"] == "GeForce RTX 4080") {
      seen = true;
      CHECK(row["price_usd"] == 1234);
    }
  CHECK(seen);
}

TEST_CASE("plan --workload: a bad workload file is exit 3 in one line naming file and field, the database untouched", "[plan][workload]") {
  const Mix mix(two_sessions);
  const std::string before = test::read_file(mix.db);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not JSON"},
      {R"({"sessions": []})", "sessions: must be a non-empty array"},
      {R"({"sessions": [{"name": "a", "file_size": 100, "fps": 0}]})", "sessions[0].fps: must be 0.001 to 1000"},
      {R"({"sessions": [{"name": "a", "fps": 30}]})", "sessions[0].volume: give exactly one of"},
      {R"({"sessions": [{"name": "a", "file_size": 100, "colour": 1}]})", "sessions[0].colour: unknown field"},
      {R"({"sessions": [{"name": "a", "file_size": 100}, {"name": "a", "file_size": 200}]})", "names two sessions"},
      {R"({"sessions": [{"name": "a", "file_size": 100, "dims": [4, 5, 6], "bits": 8}]})", "disagrees with dims and bits"},
      {R"({"sessions": [{"name": "a", "file_size": 100, "image": "big"}]})", "sessions[0].image: must be WIDTHxHEIGHT"},
      {R"({"sessions": [{"name": "a", "file_size": 100}], "headroom": 1.5})", "headroom: must be 0 to 0.9"},
      {R"({"sessions": [{"name": "a", "volume": "missing.nhdr"}]})", "missing.nhdr"},
      // Found by tests/fuzz (regressions/workload/session-without-name): a required field absent was read
      // through a const json's operator[], which is undefined behaviour.
      {R"({"sessions": [{"volume": "a.nhdr", "fps": 30}]})", "sessions[0].name: missing"},
  };
  for (const auto& [text, expected] : cases) {
    INFO(text);
    test::write_file(mix.workload, text);
    const auto r = mix.run();
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::Contains(expected));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  CHECK(test::read_file(mix.db) == before);
  // The one-volume options do not go with a workload: a usage error.
  test::write_file(mix.workload, "{\"sessions\": [" + two_sessions + "]}");
  const auto r = mix.run("--fps 30");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("leave out --fps"));
}

TEST_CASE("plan --workload: the shipped example answers from a CPU-only collection, and the first line agrees", "[plan][workload]") {
  // db/workloads/example.json names the shipped volumes; a CPU-only collection like scripts/setup's.
  test::TempDir dir;
  const std::string db = test::four_gpu_collection(dir, true);
  test::import_aiwc(db);
  const auto r = run_volperf("--db " + db + " --json plan --workload " + std::string(VOLPERF_SOURCE_DIR) +
                             "/db/workloads/example.json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out);
  REQUIRE(j["sessions"].size() == 3);
  const std::string message = j["message"];
  INFO(message);
  bool likely = false;
  for (const auto& f : j["fleets"]) likely = likely || f["p_meets_all"].get<double>() >= 0.5;
  if (j["fleets"].empty()) CHECK_THAT(message, Catch::StartsWith("No GPU kind serves") || Catch::StartsWith("No priced fleet"));
  else CHECK_THAT(message, Catch::StartsWith(likely ? "Cheapest fleet likely" : "No fleet"));
}
