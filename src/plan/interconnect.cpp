#include "plan/interconnect.hpp"

#include <cmath>

#include "core/util.hpp"

namespace volperf::plan {
namespace {

// Effective x16 figures: about 80 % of the raw rate after encoding and packet overhead.
Interconnect pcie(int generation, const std::string& basis) {
  const double gbs = generation >= 5 ? 50 : generation == 4 ? 25 : 12;
  return {"PCIe " + std::to_string(generation) + ".0 x16", gbs, 10, gbs, basis};
}

bool contains(const std::string& text, const std::string& part) {
  return util::to_lower(text).find(util::to_lower(part)) != std::string::npos;
}

}  // namespace

Interconnect assumed_interconnect() { return pcie(4, "assumed: a measured device without a catalog row"); }

Interconnect interconnect_of(const CatalogGpu& g) {
  const std::string& a = g.architecture;
  if (g.vendor == "NVIDIA" && contains(g.name, "SXM")) {
    // Per GPU and direction, 80 % of the vendor's aggregate NVLink figure / 2; the host link is PCIe
    // (Volta 3.0, Ampere 4.0, later 5.0).
    if (contains(a, "Volta")) return {"NVLink 2", 120, 5, 12, "SXM part, Volta: NVLink 2 (300 GB/s aggregate); host PCIe 3.0"};
    if (contains(a, "Ampere")) return {"NVLink 3", 240, 5, 25, "SXM part, Ampere: NVLink 3 (600 GB/s aggregate); host PCIe 4.0"};
    if (contains(a, "Hopper")) return {"NVLink 4", 360, 5, 50, "SXM part, Hopper: NVLink 4 (900 GB/s aggregate); host PCIe 5.0"};
    return {"NVLink 5", 720, 5, 50, "SXM part, Blackwell or later: NVLink 5 (1800 GB/s aggregate); host PCIe 5.0"};
  }
  if (g.vendor == "AMD" && contains(a, "CDNA") && !contains(a, "CDNA 1") && g.vram_gb >= 128) {
    const bool cdna2 = contains(a, "CDNA 2");
    return {"Infinity Fabric", cdna2 ? 40.0 : 50.0, 5, cdna2 ? 25.0 : 50.0,
            "OAM Instinct part: one Infinity Fabric link to the partner (50-64 GB/s per direction); host PCIe " +
                std::string(cdna2 ? "4.0" : "5.0")};
  }
  if (contains(a, "Hopper") || contains(a, "Blackwell") || contains(a, "CDNA 3") || contains(a, "CDNA 4"))
    return pcie(5, "architecture " + a + ": PCIe 5.0");
  const std::string& d = g.release_date;
  if (d.size() >= 7 && d < "2019-07") return pcie(3, "released " + d + ": PCIe 3.0 (before mid-2019)");
  if (d.size() >= 7 && d >= "2025-01") return pcie(5, "released " + d + ": PCIe 5.0 (from 2025)");
  return pcie(4, d.empty() ? "no release date: PCIe 4.0 assumed" : "released " + d + ": PCIe 4.0 (mid-2019 to 2024)");
}

CompositingCost compositing_cost(int parts, int width, int height, const Interconnect& link) {
  CompositingCost c;
  if (parts <= 1) return c;
  const double image = composite_bytes_per_pixel * double(width) * height;
  c.rounds = int(std::lround(std::log2(double(parts))));
  c.bytes_per_gpu = 2 * (1 - 1.0 / parts) * image;
  const double messages = c.rounds + (parts - 1);
  c.ms = c.bytes_per_gpu / (link.gbs * 1e9) * 1e3 + messages * link.latency_us * 1e-3;
  return c;
}

double upload_ms(double bytes, const Interconnect& link) { return bytes / (link.host_gbs * 1e9) * 1e3; }

}  // namespace volperf::plan
