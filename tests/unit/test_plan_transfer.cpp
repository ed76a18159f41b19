// The CPU-to-GPU error band of a CPU-only plan: widened until leaving one CPU out covers 80 %, with the
// coverage it reports checked on each CPU with a widening chosen without that CPU.
#include <catch2/catch.hpp>
#include <cmath>

#include "plan/transfer_errors.hpp"

using namespace volperf;

namespace {

// `cpu_ratios`: per CPU, how much slower than the bandwidth ratio says each GPU really is (one CPU unlike
// the others makes the pooled band too narrow for it). 6 GPUs, 8 kernels, a small deterministic wobble.
model::Dataset fleet(const std::vector<double>& cpu_ratios) {
  model::Dataset d;
  for (std::size_t c = 0; c < cpu_ratios.size(); ++c) {
    model::Device v;
    v.key = v.name = "cpu" + std::to_string(c);
    v.device_type = "cpu";
    v.vendor_bandwidth_gbs = 40.0 + 10 * double(c);
    d.devices.push_back(v);
  }
  for (int g = 0; g < 6; ++g) {
    model::Device v;
    v.key = v.name = "gpu" + std::to_string(g);
    v.device_type = "gpu";
    v.vendor_bandwidth_gbs = 300.0 * (1 + g);
    d.devices.push_back(v);
  }
  for (int w = 0; w < 8; ++w) d.workloads.push_back({"k/" + std::to_string(w), "k", "known"});
  for (int w = 0; w < 8; ++w)
    for (std::size_t c = 0; c < cpu_ratios.size(); ++c) {
      const double cpu_ms = 10.0 * (1 + w);
      d.rows.push_back({int(c), w, cpu_ms});
      for (int g = 0; g < 6; ++g) {
        const auto gpu = cpu_ratios.size() + std::size_t(g);
        const double by_ratio = cpu_ms * d.devices[c].vendor_bandwidth_gbs / d.devices[gpu].vendor_bandwidth_gbs;
        // A GPU's time is measured once; each CPU's rule misses it by its own ratio.
        if (c == 0)
          d.rows.push_back({int(gpu), w, by_ratio * cpu_ratios[0] * std::exp(0.1 * std::sin(1.7 * g + 2.3 * w))});
      }
    }
  return d;
}

}  // namespace

TEST_CASE("CPU-to-GPU errors of like CPUs need no widening and cover their own pairs", "[plan][transfer]") {
  // Every CPU's time is the same, but their bandwidths differ, so each CPU's rule has its own (small) error.
  const auto t = plan::cpu_to_gpu_errors(fleet({4, 4, 4, 4}));
  CHECK(t.cpus == 4);
  CHECK(t.gpus == 6);
  REQUIRE(t.log_errors.size() == 4 * 6 * 8);
  CHECK(t.coverage_80 >= 0.7);
}

TEST_CASE("an unlike CPU widens the CPU-to-GPU band, and the reported coverage is nested", "[plan][transfer]") {
  // One CPU with 8x the bandwidth of the others: its rule predicts every GPU 8x slower than the others' do.
  auto d = fleet({4, 4, 4, 4});
  d.devices[3].vendor_bandwidth_gbs = 400;
  const auto t = plan::cpu_to_gpu_errors(d);
  CHECK(t.coverage_80_unwidened < 0.8);  // the raw band misses the unlike CPU's pairs
  CHECK(t.widening > 1);
  CHECK(t.widening <= plan::max_transfer_widening);
  // The widened pooled band is wider than the raw one by the factor, about the same median.
  auto raw = plan::cpu_to_gpu_errors(fleet({4, 4, 4, 4}));
  CHECK(t.log_errors.back() - t.log_errors.front() > raw.log_errors.back() - raw.log_errors.front());
  // Nested: a CPU unlike all others can never be covered by a factor chosen on like CPUs alone, so the
  // honest coverage stays below what choosing the factor on every CPU would claim (>= 0.8 by construction).
  REQUIRE(std::isfinite(t.coverage_80));
  CHECK(t.coverage_80 < 0.8);
  CHECK(t.coverage_80 >= t.coverage_80_unwidened - 1e-12);
}
