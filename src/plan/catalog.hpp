#pragma once
// The GPU catalog the planner answers from: vendor figures of the GPUs people buy, curated into
// db/catalog/gpus.csv by scripts/curate-catalog.py and embedded into the binary.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace volperf::plan {

inline constexpr const char* embedded_catalog = "db/catalog/gpus.csv";
inline constexpr const char* embedded_thesis_catalog = "db/catalog/thesis-gpus.csv";  // the thesis's nine GPUs

// |FP32 - 2 x stream processors x boost clock| / FP32 above this marks a row "fp32_mismatch".
inline constexpr double fp32_tolerance = 0.10;

struct CatalogGpu {
  std::string vendor;  // NVIDIA, AMD or Intel
  std::string name;
  std::string architecture;
  std::string segment;  // desktop, workstation or datacenter
  int stream_processors = 0;
  double boost_clock_mhz = 0;
  double bandwidth_gbs = 0;  // vendor peak, GB = 1e9 bytes
  double fp32_gflops = 0;    // vendor peak as published (RDNA 3/4: dual issue)
  double vram_gb = 0;
  std::optional<double> price_usd;  // launch price, where a source gives one
  std::string release_date;         // YYYY-MM-DD
  std::string spec_source, price_source;
  std::vector<std::string> flags;  // as written in the file
  std::string notes;               // the reason behind flags and corrections
  long line = 0;                   // line in the catalog file, for messages
};

// The embedded catalog when `path` is empty, else the CSV file at `path` (same columns; extra columns
// are ignored). Any bad cell is Error(Input) "file:line: column 'x': problem"; names must be unique.
std::vector<CatalogGpu> load_catalog(const std::optional<std::string>& path);

// A buyer's prices (plan --prices FILE): CSV "gpu,price_usd[,source,date]", one row per catalog GPU by name
// (case ignored). Each replaces that GPU's price, its price_source becoming "FILE: source (date)". An
// unknown GPU, a repeated one or a price outside $1 to $10M is Error(Input) "FILE:LINE: ...". Returns how
// many prices were replaced.
std::size_t apply_prices(std::vector<CatalogGpu>& catalog, const std::string& path);
std::size_t apply_prices(std::vector<CatalogGpu>& catalog, std::string_view text, const std::string& file);

// Parses catalog text; `file` names it in messages.
std::vector<CatalogGpu> parse_catalog(std::string_view text, const std::string& file);

// 2 x stream processors x boost clock, in GFLOPS: the peak the plain FMA rule gives.
double fp32_rule_gflops(const CatalogGpu& gpu);

// Flags recomputed from the figures ("fp32_mismatch"), independent of what the file says.
std::vector<std::string> consistency_flags(const CatalogGpu& gpu);

// The file's flags followed by any recomputed flag the file lacks.
std::vector<std::string> all_flags(const CatalogGpu& gpu);

}  // namespace volperf::plan
