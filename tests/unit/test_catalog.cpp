#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "core/util.hpp"
#include "plan/catalog.hpp"
#include "resources/resources.hpp"
#include "support.hpp"

using volperf::plan::CatalogGpu;
using volperf::test::run_volperf;
using volperf::test::TempDir;
namespace plan = volperf::plan;

namespace {

const std::string header =
    "vendor,name,architecture,segment,stream_processors,boost_clock_mhz,bandwidth_gbs,fp32_gflops,vram_gb,"
    "price_usd,release_date,spec_source,price_source,flags,notes\n";
// 2 x 1024 x 2000 MHz = 4096 GFLOPS, so both rows are consistent.
const std::string row_a = "NVIDIA,Test GPU A,Ada Lovelace,desktop,1024,2000,256,4096,8,299,2023-01-01,test,test list,,\n";
const std::string row_b =
    "AMD,Test GPU B,RDNA 2.0,workstation,1024,2000,512,4096,16,,2023-02-01,test,,,\"a note, with a comma\"\n";

double rule_deviation(const CatalogGpu& g) {
  return std::abs(g.fp32_gflops - 2.0 * g.stream_processors * g.boost_clock_mhz / 1000.0) / g.fp32_gflops;
}

bool has_flag(const CatalogGpu& g, const std::string& flag) {
  return std::find(g.flags.begin(), g.flags.end(), flag) != g.flags.end();
}

// The Input error a catalog text gives, or "" when it parses.
std::string parse_error(const std::string& text) {
  try {
    plan::parse_catalog(text, "t.csv");
  } catch (const volperf::Error& e) {
    CHECK(e.kind() == volperf::ErrorKind::Input);
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the embedded catalog holds at least 150 GPUs of NVIDIA, AMD and Intel", "[catalog]") {
  const auto gpus = plan::load_catalog(std::nullopt);
  CHECK(gpus.size() >= 150);
  std::map<std::string, int> per_vendor;
  for (const auto& g : gpus) ++per_vendor[g.vendor];
  CHECK(per_vendor.size() == 3);
  CHECK(per_vendor["NVIDIA"] >= 50);
  CHECK(per_vendor["AMD"] >= 50);
  CHECK(per_vendor["Intel"] >= 10);
}

TEST_CASE("every catalog row is complete, plausible and uniquely named", "[catalog]") {
  std::set<std::string> names;
  for (const auto& g : plan::load_catalog(std::nullopt)) {
    INFO(g.name << " (line " << g.line << ")");
    CHECK(std::set<std::string>{"NVIDIA", "AMD", "Intel"}.count(g.vendor) == 1);
    CHECK(std::set<std::string>{"desktop", "workstation", "datacenter"}.count(g.segment) == 1);
    CHECK_FALSE(g.architecture.empty());
    CHECK(names.insert(volperf::util::to_lower(g.name)).second);
    CHECK(g.release_date >= "2016-12-01");  // the selection rule: the last ten years
    CHECK_THAT(g.spec_source, Catch::StartsWith("catalog-specs.csv: "));
    // Ranges of real GPUs of the last decade, tighter than the loader's.
    CHECK((g.stream_processors >= 256 && g.stream_processors <= 30000));
    CHECK((g.boost_clock_mhz >= 900 && g.boost_clock_mhz <= 3300));
    CHECK((g.bandwidth_gbs >= 16 && g.bandwidth_gbs <= 9000));
    CHECK((g.fp32_gflops >= 500 && g.fp32_gflops <= 150000));
    CHECK((g.vram_gb >= 2 && g.vram_gb <= 300));
    CHECK(g.price_usd.has_value() == !g.price_source.empty());
    if (g.price_usd) CHECK((*g.price_usd >= 50 && *g.price_usd <= 20000));
  }
}

TEST_CASE("FP32 is 2 x cores x clock within 10 %, or the row is flagged with its reason", "[catalog]") {
  int flagged = 0;
  for (const auto& g : plan::load_catalog(std::nullopt)) {
    INFO(g.name << ": FP32 " << g.fp32_gflops << " vs rule " << 2.0 * g.stream_processors * g.boost_clock_mhz / 1e3);
    const bool off = rule_deviation(g) > 0.10;
    CHECK(has_flag(g, "fp32_mismatch") == off);
    CHECK(plan::consistency_flags(g) == (off ? std::vector<std::string>{"fp32_mismatch"} : std::vector<std::string>{}));
    if (off) {
      ++flagged;
      CHECK_FALSE(g.notes.empty());
    }
    // Dual issue explains a mismatch only where the vendor figure is twice the rule's.
    if (has_flag(g, "dual_issue")) CHECK(g.fp32_gflops / plan::fp32_rule_gflops(g) == Approx(2.0).epsilon(0.02));
  }
  CHECK(flagged > 0);  // the RDNA 3 cards are in the catalog and must be caught
}

TEST_CASE("the thesis's nine GPUs are embedded beside the catalog", "[catalog]") {
  const auto gpus = plan::parse_catalog(volperf::resources::get(plan::embedded_thesis_catalog), "thesis-gpus.csv");
  REQUIRE(gpus.size() == 9);
  for (const auto& g : gpus) {
    CHECK(has_flag(g, "thesis"));
    CHECK(has_flag(g, "fp32_mismatch") == (rule_deviation(g) > 0.10));
  }
  CHECK(gpus[3].name == "GeForce GTX 680");
  CHECK(gpus[3].stream_processors == 1536);
  CHECK(gpus[3].bandwidth_gbs == Approx(192.26));
}

TEST_CASE("catalog parsing rejects bad cells with file, line and column", "[catalog]") {
  CHECK(parse_error(header + row_a + row_b).empty());
  CHECK(parse_error("\xEF\xBB\xBF" + header + row_a).empty());
  const auto two = plan::parse_catalog(header + row_a + row_b, "t.csv");
  CHECK(two[1].notes == "a note, with a comma");
  CHECK_FALSE(two[1].price_usd.has_value());

  auto with = [](std::string row, const std::string& from, const std::string& to) {
    row.replace(row.find(from), from.size(), to);
    return header + row_a + row;
  };
  CHECK_THAT(parse_error(with(row_b, ",512,", ",fast,")), Catch::StartsWith("t.csv:3: column 'bandwidth_gbs': 'fast'"));
  CHECK_THAT(parse_error(with(row_b, ",16,", ",0,")), Catch::StartsWith("t.csv:3: column 'vram_gb'"));
  CHECK_THAT(parse_error(with(row_b, "AMD", "ATI")), Catch::StartsWith("t.csv:3: column 'vendor'"));
  CHECK_THAT(parse_error(with(row_b, "2023-02-01", "2023-02-30")), Catch::StartsWith("t.csv:3: column 'release_date'"));
  CHECK_THAT(parse_error(with(row_b, ",1024,", ",1024.5,")), Catch::StartsWith("t.csv:3: column 'stream_processors'"));
  CHECK_THAT(parse_error(with(row_b, ",16,,", ",16,450,")), Catch::StartsWith("t.csv:3: column 'price_source'"));
  CHECK_THAT(parse_error(with(row_b, "RDNA 2.0,", "")), Catch::StartsWith("t.csv:3: 14 fields where the header has 15"));
  CHECK_THAT(parse_error(with(row_b, "Test GPU B", "TEST gpu a")),
             Catch::StartsWith("t.csv:3: column 'name': duplicate") && Catch::Contains("first at line 2"));
  CHECK_THAT(parse_error(header + row_a + "AMD,\"open"), Catch::StartsWith("t.csv:3:") && Catch::Contains("quoted"));
  std::string no_vram = header;
  no_vram.replace(no_vram.find("vram_gb,"), 8, "");
  CHECK_THAT(parse_error(no_vram + row_a), Catch::StartsWith("t.csv:1: missing column 'vram_gb'"));
  CHECK_THAT(parse_error(""), Catch::StartsWith("t.csv: empty"));
  CHECK_THAT(parse_error(header), Catch::StartsWith("t.csv: no GPU rows"));
}

TEST_CASE("catalog --search 4090 --json finds the RTX 4090 with its vendor figures", "[catalog]") {
  const auto r = run_volperf("--json catalog --search 4090");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["source"] == "embedded");
  REQUIRE(j["count"] == j["gpus"].size());
  const nlohmann::json* rtx4090 = nullptr;
  for (const auto& g : j["gpus"]) {
    CHECK_THAT(g["name"].get<std::string>(), Catch::Contains("4090"));
    if (g["name"] == "GeForce RTX 4090") rtx4090 = &g;
  }
  REQUIRE(rtx4090);
  // NVIDIA's figures: 128 SMs x 128 = 16384 cores, 21 Gbps x 384 bit = 1008 GB/s, 24 GB, launch price $1599.
  CHECK((*rtx4090)["stream_processors"] == 16384);
  CHECK((*rtx4090)["bandwidth_gbs"].get<double>() == Approx(1008.0));
  CHECK((*rtx4090)["vram_gb"].get<double>() == Approx(24.0));
  CHECK((*rtx4090)["fp32_gflops"].get<double>() == Approx(82580.0));
  CHECK((*rtx4090)["price_usd"].get<double>() == Approx(1599.0));
  CHECK((*rtx4090)["flags"].empty());
  CHECK((*rtx4090)["vendor"] == "NVIDIA");
}

TEST_CASE("catalog filters by vendor, prints a table and needs no source tree", "[catalog]") {
  TempDir dir;
  const auto intel = run_volperf("catalog --vendor intel --json", "cd " + dir.path().string() + " &&");
  REQUIRE(intel.exit_code == 0);
  const auto j = nlohmann::json::parse(intel.out);
  CHECK(j["count"].get<int>() >= 10);
  for (const auto& g : j["gpus"]) CHECK(g["vendor"] == "Intel");

  const auto table = run_volperf("catalog --search \"rtx 4090\"");
  CHECK(table.exit_code == 0);
  CHECK_THAT(table.out, Catch::StartsWith("vendor") && Catch::Contains("FP32 GFLOPS") &&
                            Catch::Contains("GeForce RTX 4090"));
  const auto none = run_volperf("catalog --search no-such-gpu");
  CHECK(none.exit_code == 0);
  CHECK(none.out.empty());
  CHECK_THAT(none.err, Catch::Contains("no GPU"));

  const auto bad_vendor = run_volperf("catalog --vendor Matrox");
  CHECK(bad_vendor.exit_code == 2);
  CHECK_THAT(bad_vendor.err, Catch::Contains("Matrox"));
}

TEST_CASE("catalog --catalog reads another file and rejects a bad one with exit 3", "[catalog]") {
  TempDir dir;
  const std::string good = dir.file("good.csv"), bad = dir.file("bad.csv"), dup = dir.file("dup.csv");
  volperf::test::write_file(good, header + row_a + row_b);
  const auto r = run_volperf("--json catalog --catalog " + good);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["source"] == good);
  CHECK(j["count"] == 2);
  CHECK(j["gpus"][1]["price_usd"].is_null());

  std::string bad_row = row_b;
  bad_row.replace(bad_row.find(",2000,"), 6, ",2 GHz,");
  volperf::test::write_file(bad, header + row_a + bad_row);
  const auto b = run_volperf("catalog --catalog " + bad);
  CHECK(b.exit_code == 3);
  CHECK_THAT(b.err, Catch::StartsWith("volperf: error: " + bad + ":3: column 'boost_clock_mhz'"));
  CHECK(b.out.empty());

  volperf::test::write_file(dup, header + row_a + row_a);
  const auto d = run_volperf("catalog --catalog " + dup);
  CHECK(d.exit_code == 3);
  CHECK_THAT(d.err, Catch::Contains(dup + ":3: column 'name': duplicate 'Test GPU A'"));

  const std::string no_column = dir.file("no-column.csv");
  std::string short_header = header;
  short_header.replace(short_header.find("bandwidth_gbs,"), 14, "");
  volperf::test::write_file(no_column, short_header + row_a);
  const auto c = run_volperf("catalog --catalog " + no_column);
  CHECK(c.exit_code == 3);
  CHECK_THAT(c.err, Catch::Contains(no_column + ":1: missing column 'bandwidth_gbs'"));

  const auto missing = run_volperf("catalog --catalog " + dir.file("missing.csv"));
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.err, Catch::Contains("missing.csv"));
}
