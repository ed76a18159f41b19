#include "plan/catalog.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/util.hpp"
#include "core/csv.hpp"
#include "resources/resources.hpp"

namespace volperf::plan {
namespace {

const std::vector<std::string> columns = {"vendor",         "name",          "architecture", "segment",
                                          "stream_processors", "boost_clock_mhz", "bandwidth_gbs", "fp32_gflops",
                                          "vram_gb",        "price_usd",     "release_date", "spec_source",
                                          "price_source",   "flags",         "notes"};

std::string format_range(double low, double high) {
  std::ostringstream s;
  s << low << " to " << high;
  return s.str();
}

// One data record; every accessor names the column in its errors ("file:line: column 'x': ...").
class Row {
 public:
  Row(const csv::Table& table, const csv::Row& row) : table_(table), row_(row) {}

  [[noreturn]] void fail(const std::string& column, const std::string& problem) const {
    table_.fail(row_, table_.require(column), problem);
  }

  std::string text(const std::string& column, bool required = true) const {
    std::string value = util::trim(table_.text(row_, table_.require(column)));
    if (required && value.empty()) fail(column, "empty; a value is required");
    return value;
  }

  std::optional<double> number(const std::string& column, double low, double high, bool required = true) const {
    const std::string value = text(column, required);
    if (value.empty()) return std::nullopt;
    const auto x = csv::parse_double(value);
    if (!x) fail(column, "'" + value + "' is not a number");
    if (*x < low || *x > high) fail(column, value + " is outside the plausible range " + format_range(low, high));
    return *x;
  }

  std::string one_of(const std::string& column, const std::vector<std::string>& allowed) const {
    const std::string value = text(column);
    if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
    fail(column, "'" + value + "' is not one of " + util::join(allowed, ", "));
  }

  std::string date(const std::string& column) const {
    const std::string value = text(column);
    int y = 0, m = 0, d = 0;
    char extra = 0;
    static const int days[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (value.size() != 10 || std::sscanf(value.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &extra) != 3 ||
        value[4] != '-' || value[7] != '-' || y < 1990 || y > 2100 || m < 1 || m > 12 || d < 1 || d > days[m - 1])
      fail(column, "'" + value + "' is not a date YYYY-MM-DD");
    return value;
  }

  std::vector<std::string> flags(const std::string& column) const {
    std::vector<std::string> out;
    std::stringstream s(text(column, false));
    for (std::string token; std::getline(s, token, ';');) {
      token = util::trim(token);
      const bool valid = !token.empty() && std::all_of(token.begin(), token.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      });
      if (!valid) fail(column, "'" + token + "' is not a flag (lower-case letters, digits, '_'; ';' between)");
      // Only the flags db/catalog/README.md defines: a misspelt one would otherwise mean nothing, silently.
      static const std::set<std::string> known = {"fp32_mismatch", "dual_issue", "packed_fp32",      "multi_gpu",
                                                  "corrected",     "bandwidth_disputed", "date_approximate", "thesis"};
      if (!known.count(token)) {
        fail(column, "'" + token + "' is not a known flag (" + util::join(known, ", ") + ")");
      }
      out.push_back(token);
    }
    return out;
  }

 private:
  const csv::Table& table_;
  const csv::Row& row_;
};

CatalogGpu parse_row(const Row& row, long line) {
  CatalogGpu g;
  g.line = line;
  g.vendor = row.one_of("vendor", {"NVIDIA", "AMD", "Intel"});
  g.name = row.text("name");
  g.architecture = row.text("architecture");
  g.segment = row.one_of("segment", {"desktop", "workstation", "datacenter"});
  const double sp = *row.number("stream_processors", 16, 100000);
  if (sp != std::floor(sp)) row.fail("stream_processors", "must be a whole number");
  g.stream_processors = static_cast<int>(sp);
  g.boost_clock_mhz = *row.number("boost_clock_mhz", 100, 5000);
  g.bandwidth_gbs = *row.number("bandwidth_gbs", 1, 50000);
  g.fp32_gflops = *row.number("fp32_gflops", 10, 1e6);
  g.vram_gb = *row.number("vram_gb", 0.25, 2048);
  g.price_usd = row.number("price_usd", 1, 1e6, false);
  g.release_date = row.date("release_date");
  g.spec_source = row.text("spec_source");
  g.price_source = row.text("price_source", false);
  if (g.price_usd && g.price_source.empty()) row.fail("price_source", "empty although price_usd is given");
  g.flags = row.flags("flags");
  g.notes = row.text("notes", false);
  return g;
}

}  // namespace

std::vector<CatalogGpu> parse_catalog(std::string_view text, const std::string& file) {
  // Header, field counts, quoting, BOM.
  const auto table = csv::Table::parse(text, file, csv::Dialect{columns, false, {}});
  std::vector<CatalogGpu> gpus;
  std::map<std::string, long> first_line;  // lower-case name -> line
  for (const auto& record : table.rows()) {
    const Row row(table, record);
    CatalogGpu gpu = parse_row(row, record.line);
    const auto [it, fresh] = first_line.emplace(util::to_lower(gpu.name), record.line);
    if (!fresh) row.fail("name", "duplicate '" + gpu.name + "' (first at line " + std::to_string(it->second) + ")");
    gpus.push_back(std::move(gpu));
  }
  if (gpus.empty()) fail_input(file, "no GPU rows after the header");
  return gpus;
}

std::vector<CatalogGpu> load_catalog(const std::optional<std::string>& path) {
  if (!path) return parse_catalog(resources::get(embedded_catalog), embedded_catalog);
  std::error_code ec;
  if (std::filesystem::is_directory(*path, ec)) fail_input(*path, "is a directory, not a catalog CSV file");
  std::ifstream in(*path, std::ios::binary);
  if (!in) fail_input(*path, std::string("cannot open the catalog file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_catalog(text.str(), *path);
}

double fp32_rule_gflops(const CatalogGpu& gpu) { return 2.0 * gpu.stream_processors * gpu.boost_clock_mhz / 1000.0; }

std::vector<std::string> consistency_flags(const CatalogGpu& gpu) {
  if (std::abs(gpu.fp32_gflops - fp32_rule_gflops(gpu)) / gpu.fp32_gflops > fp32_tolerance) return {"fp32_mismatch"};
  return {};
}

std::vector<std::string> all_flags(const CatalogGpu& gpu) {
  std::vector<std::string> out = gpu.flags;
  for (auto& f : consistency_flags(gpu))
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(std::move(f));
  return out;
}

std::size_t apply_prices(std::vector<CatalogGpu>& catalog, std::string_view text, const std::string& file) {
  const csv::Table t = csv::Table::parse(text, file, {.required = {"gpu", "price_usd"}, .comments = true, .default_header = {}});
  const std::size_t gpu = t.require("gpu"), price = t.require("price_usd");
  const auto source = t.find("source"), date = t.find("date");
  std::map<std::string, CatalogGpu*> by_name;
  for (auto& g : catalog) by_name[util::to_lower(g.name)] = &g;
  std::map<std::string, long> seen;
  for (const auto& row : t.rows()) {
    const std::string name = t.nonempty(row, gpu);
    const auto it = by_name.find(util::to_lower(name));
    if (it == by_name.end()) t.fail(row, gpu, "'" + name + "' is not a catalog GPU (volperf catalog lists them)");
    if (auto [at, fresh] = seen.emplace(util::to_lower(name), row.line); !fresh)
      t.fail(row, gpu, "'" + name + "' priced twice (first on line " + std::to_string(at->second) + ")");
    const double usd = t.number(row, price);
    if (!(usd >= 1 && usd <= 1e7)) t.fail(row, price, "must be 1 to 10000000 US dollars");
    it->second->price_usd = usd;
    std::string from = file;
    if (source && !t.text(row, *source).empty()) from += ": " + t.text(row, *source);
    if (date && !t.text(row, *date).empty()) from += " (" + t.text(row, *date) + ")";
    it->second->price_source = from;
  }
  return seen.size();
}

std::size_t apply_prices(std::vector<CatalogGpu>& catalog, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_input(path, "cannot read the prices file");
  std::stringstream text;
  text << in.rdbuf();
  return apply_prices(catalog, text.str(), path);
}

}  // namespace volperf::plan
