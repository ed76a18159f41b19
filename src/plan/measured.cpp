#include "plan/measured.hpp"

#include <cctype>
#include <cmath>

#include "core/util.hpp"
#include "store/observations.hpp"

namespace volperf::plan {

std::map<std::string, DeviceLimits> device_limits(const store::Database& db) {
  std::map<std::string, DeviceLimits> out;
  for (const auto& d : store::device_memory(db)) {
    DeviceLimits l;
    if (auto g = d.global_mem_bytes; g && *g > 0) l.global_mem_bytes = *g;
    else if (auto v = d.vram_gb) l.global_mem_bytes = *v * 1e9;
    if (auto a = d.max_alloc_bytes; a && *a > 0) l.max_alloc_bytes = *a;
    l.price_usd = d.price_usd;
    out[d.fingerprint] = l;
  }
  return out;
}

const CatalogGpu* match_catalog(const model::Device& device, const std::vector<CatalogGpu>& catalog) {
  const std::string name = util::to_lower(device.name);
  const CatalogGpu* best = nullptr;
  for (const auto& g : catalog) {
    if (g.vendor != device.vendor) continue;
    const std::string candidate = util::to_lower(g.name);
    const auto at = name.find(candidate);
    if (at == std::string::npos) continue;
    // Whole words only: "RTX 4090" must not match inside "RTX 40900".
    const std::size_t end = at + candidate.size();
    const bool word_end = end == name.size() || !std::isalnum(static_cast<unsigned char>(name[end]));
    if (word_end && (!best || g.name.size() > best->name.size())) best = &g;
  }
  return best;
}

std::vector<std::string> enrich_from_catalog(model::Dataset& data, const std::vector<CatalogGpu>& catalog) {
  std::vector<std::string> unknown;
  for (auto& d : data.devices) {
    if (d.device_type != "gpu") continue;
    if (const CatalogGpu* g = match_catalog(d, catalog)) {
      if (std::isnan(d.vendor_bandwidth_gbs)) d.vendor_bandwidth_gbs = g->bandwidth_gbs;
      if (std::isnan(d.fp32_gflops)) d.fp32_gflops = g->fp32_gflops;
      if (std::isnan(d.stream_processors)) d.stream_processors = g->stream_processors;
      if (std::isnan(d.clock_mhz)) d.clock_mhz = g->boost_clock_mhz;
      if (d.architecture.empty()) d.architecture = g->architecture;
    }
    if (std::isnan(d.vendor_bandwidth_gbs)) unknown.push_back(d.name);
  }
  return unknown;
}

model::Device as_device(const CatalogGpu& gpu, double bandwidth_efficiency) {
  model::Device d;
  d.key = "catalog:" + gpu.name;
  d.name = gpu.name;
  d.vendor = gpu.vendor;
  d.architecture = gpu.architecture;
  d.device_type = "gpu";
  d.vendor_bandwidth_gbs = gpu.bandwidth_gbs;
  if (std::isfinite(bandwidth_efficiency)) d.measured_bandwidth_gbs = gpu.bandwidth_gbs * bandwidth_efficiency;
  d.stream_processors = gpu.stream_processors;
  d.clock_mhz = gpu.boost_clock_mhz;
  d.fp32_gflops = gpu.fp32_gflops;
  return d;
}

double scaling_bandwidth(const model::Device& d) {
  if (d.measured_bandwidth_gbs > 0) return d.measured_bandwidth_gbs;
  if (d.vendor_bandwidth_gbs > 0) return d.vendor_bandwidth_gbs;
  return model::missing;
}

}  // namespace volperf::plan
