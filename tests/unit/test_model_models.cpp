// The planner's models: the thesis models' known weaknesses, the better models on the real AIWC data,
// nested selection that never sees the held-out fold, and the Predictor API.
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <set>

#include "model/extrapolation.hpp"
#include "model/linear_model.hpp"
#include "model/predictor.hpp"
#include "model/validate.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf::model;
using volperf::test::run_volperf;
using volperf::test::TempDir;

namespace {

Device gpu(const std::string& key, const std::string& vendor, double bw, double cores, double clock) {
  Device d;
  d.key = d.name = key;
  d.vendor = vendor;
  d.device_type = "gpu";
  d.vendor_bandwidth_gbs = bw;
  d.stream_processors = cores;
  d.clock_mhz = clock;
  d.fp32_gflops = 2e-3 * cores * clock;
  return d;
}

std::vector<std::size_t> rows_where(const Dataset& data, const std::function<bool(const Observation&)>& keep) {
  std::vector<std::size_t> out;
  for (std::size_t r = 0; r < data.rows.size(); ++r)
    if (keep(data.rows[r])) out.push_back(r);
  return out;
}

// Volumes whose time grows linearly with size on devices whose speed grows with bandwidth.
Dataset memory_bound_volumes() {
  Dataset d;
  const double bws[] = {150, 200, 250, 320, 480, 700};
  for (int i = 0; i < 6; ++i) d.devices.push_back(gpu("g" + std::to_string(i), "NVIDIA", bws[i], 1000.0 + 500 * i, 1200));
  for (int e : {18, 24, 25, 26, 27, 28}) {
    Workload w;
    w.name = "v" + std::to_string(e);
    w.family = "volume";
    w.source = "collected";
    w.bytes = std::ldexp(1.0, e);
    d.workloads.push_back(w);
  }
  for (int i = 0; i < 6; ++i)
    for (int w = 0; w < 6; ++w)
      d.rows.push_back({i, w, 0.05 + d.workloads[std::size_t(w)].bytes / (1e6 * d.devices[std::size_t(i)].vendor_bandwidth_gbs) *
                                         (1 + 0.03 * std::sin(7.0 * i + w))});
  return d;
}

Dataset aiwc(TempDir& dir) {
  const std::string db = dir.file("aiwc.sqlite"), src = std::string(VOLPERF_SOURCE_DIR) + "/db/external/aiwc/";
  const auto r = run_volperf("--db " + db + " import --format aiwc --devices " + src + "aiwc-devices.csv --timings " + src +
                             "aiwc-kernel-times.csv");
  REQUIRE(r.exit_code == 0);
  // The GPUs: these tests are about the unseen-GPU question among GPUs (the CPUs are the transfer's).
  return load_dataset(volperf::store::Database::open(db, {.create = false, .read_only = true}),
                      {.source = std::nullopt, .device_type = "gpu", .image_pixels = std::nullopt});
}

}  // namespace

TEST_CASE("thesis unseen-volume model predicts a negative time for a small volume, as in 4.2.3", "[model]") {
  const Dataset d = memory_bound_volumes();
  auto thesis = make_model("thesis-unseen-volume");
  const auto train = rows_where(d, [](const Observation& o) { return o.workload != 0; });  // v18 unseen
  thesis->fit(d, train, {Scheme::UnseenVolume});
  CHECK(thesis->kept_features() == std::vector<std::string>{"bw", "cores", "log_size"});
  double lowest = INFINITY;
  for (const auto& device : d.devices) lowest = std::min(lowest, thesis->predict_ms(device, d.workloads[0]));
  CHECK(lowest < 0);
  auto better = make_model("latency-throughput");
  better->fit(d, train, {Scheme::UnseenVolume});
  for (const auto& device : d.devices) CHECK(better->predict_ms(device, d.workloads[0]) > 0);
}

TEST_CASE("thesis unseen-GPU model predicts a negative time for a much faster GPU, which log-time cannot", "[model]") {
  const Dataset d = memory_bound_volumes();
  const auto train = rows_where(d, [](const Observation& o) { return o.device < 5; });
  const Device fast = gpu("fast", "NVIDIA", 3000, 4000, 1200);
  auto thesis = make_model("thesis-unseen-gpu");
  thesis->fit(d, train, {Scheme::UnseenGpu});
  CHECK(thesis->predict_ms(fast, d.workloads[5]) < 0);
  auto loglog = make_model("loglog-unseen-gpu");
  loglog->fit(d, train, {Scheme::UnseenGpu});
  const double p = loglog->predict_ms(fast, d.workloads[5]);
  CHECK(p > 0);
  CHECK(p == Approx(0.05 + d.workloads[5].bytes / (1e6 * 3000)).epsilon(0.25));  // and close to the truth
}

TEST_CASE("on the AIWC GPUs the better models beat the thesis models, overall and on each vendor", "[model]") {
  TempDir dir;
  const Dataset d = aiwc(dir);
  REQUIRE(d.devices.size() == 11);
  const auto thesis_gpu = cross_validate("thesis-unseen-gpu", d, Scheme::UnseenGpu).summary;
  const auto nearest = cross_validate("nearest-gpu", d, Scheme::UnseenGpu).summary;
  INFO("LOGO median: nearest-gpu " << nearest.median_rel_error << ", thesis " << thesis_gpu.median_rel_error);
  CHECK(nearest.predicted == d.rows.size());
  CHECK(nearest.median_rel_error < thesis_gpu.median_rel_error);
  for (const auto& [vendor, error] : thesis_gpu.median_by_vendor) {
    INFO(vendor << ": nearest-gpu " << nearest.median_by_vendor.at(vendor) << ", thesis " << error);
    CHECK(nearest.median_by_vendor.at(vendor) < error);
  }
  const auto thesis_volume = cross_validate("thesis-unseen-volume", d, Scheme::UnseenVolume).summary;
  const auto latency = cross_validate("latency-throughput", d, Scheme::UnseenVolume).summary;
  INFO("LOVO median: latency-throughput " << latency.median_rel_error << ", thesis " << thesis_volume.median_rel_error);
  CHECK(latency.median_rel_error < thesis_volume.median_rel_error);
  CHECK(latency.predicted >= 0.95 * double(d.rows.size()));  // only single-size kernels stay unpredictable
}

TEST_CASE("nested feature selection never reads the held-out fold", "[model]") {
  TempDir dir;
  const Dataset d = aiwc(dir);
  const int held = 3;
  const auto train = rows_where(d, [&](const Observation& o) { return o.device != held; });
  Dataset scrambled = d;  // the held-out GPU's timings changed beyond recognition
  for (auto& o : scrambled.rows)
    if (o.device == held) o.time_ms *= 7.5;
  for (const char* name : {"nearest-gpu", "pooled-loglog"}) {
    auto a = make_model(name), b = make_model(name);
    a->fit(d, train, {Scheme::UnseenGpu});
    b->fit(scrambled, train, {Scheme::UnseenGpu});
    INFO(name);
    CHECK(a->kept_features() == b->kept_features());
    for (std::size_t w = 0; w < d.workloads.size(); ++w)
      CHECK(a->predict_ms(d.devices[held], d.workloads[w]) == b->predict_ms(d.devices[held], d.workloads[w]));
  }
}

TEST_CASE("Predictor: a catalog GPU that is not in the data, with a cross-validated interval", "[model]") {
  TempDir dir;
  const Dataset d = aiwc(dir);
  const auto p = Predictor::train("nearest-gpu", d, Scheme::UnseenGpu);
  CHECK(p.relative_errors().size() == d.rows.size());
  CHECK(std::is_sorted(p.log_errors().begin(), p.log_errors().end()));
  const Device catalog = gpu("catalog:gtx1070", "NVIDIA", 256, 1920, 1683);  // GP104 like the GTX 1080
  const int w = d.find_workload("kmeans/kmeansPoint/large", "aiwc");
  REQUIRE(w >= 0);
  const double ms = p.predict_ms(catalog, d.workloads[std::size_t(w)]);
  REQUIRE(std::isfinite(ms));
  CHECK(ms > 0);
  const auto band = p.interval(ms, 0.8);
  CHECK(band.low_ms < ms);
  CHECK(band.high_ms > ms);
  CHECK_THROWS_AS(Predictor::train("latency-throughput", d, Scheme::UnseenGpu), std::invalid_argument);
  CHECK_THROWS_AS(make_model("no-such-model"), std::invalid_argument);
}

TEST_CASE("an unseen vendor level falls back to the baseline level, documented behaviour", "[model]") {
  Dataset d = memory_bound_volumes();
  d.devices[1].vendor = d.devices[3].vendor = "AMD";
  std::vector<std::size_t> all(d.rows.size());
  std::iota(all.begin(), all.end(), 0);
  const Design design({"vendor", "log_bw"}, d, all);
  REQUIRE(design.columns() == std::vector<std::string>{"vendor=AMD", "log_bw"});
  Eigen::RowVectorXd x(2);
  REQUIRE(design.row(gpu("i", "Intel", 100, 1, 1), d.workloads[0], x));
  CHECK(x[0] == 0);
  Device no_bandwidth = gpu("n", "AMD", 100, 1, 1);
  no_bandwidth.vendor_bandwidth_gbs = missing;
  CHECK_FALSE(design.row(no_bandwidth, d.workloads[0], x));
}

TEST_CASE("leave larger out: each volume predicted only from smaller ones, the error a function of the ratio", "[model]") {
  const Dataset d = memory_bound_volumes();  // v18 .. v28: 2^18 to 2^28 bytes
  const auto v = volperf::model::leave_larger_out("latency-throughput", d);
  REQUIRE(!v.errors.empty());
  CHECK(v.model == "latency-throughput");
  std::set<double> ratios;
  for (const auto& e : v.errors) {
    const auto& held = d.workloads[std::size_t(d.rows[e.row].workload)];
    INFO(held.name << " at ratio " << e.ratio << " cap " << e.cap);
    CHECK(e.ratio > 1);
    CHECK(e.ratio >= e.cap * (1 - 1e-12));  // trained on nothing larger than bytes / cap
    CHECK(e.measured_ms == d.rows[e.row].time_ms);
    CHECK(std::isfinite(e.rel_error));
    // Time is linear in size plus a constant here: the latency-throughput form extrapolates it within the 3 %
    // ripple the times carry, however far.
    CHECK(e.rel_error < 0.15);
    ratios.insert(std::round(std::log2(e.ratio)));
  }
  // v28 from v27 and below (x2) and, cap 8, from v25 and below (x8); cap 64 leaves v18 alone, one workload:
  // no fit. v25 from v24 and v18 (x2), v26 at cap 8 from v18 alone: no fit.
  CHECK(ratios == std::set<double>{1, 3});
  // The errors near a ratio, nearest first; none where the validation does not reach.
  const auto near = volperf::model::log_errors_near(v, 2.0, std::sqrt(8.0));
  CHECK(near.size() >= 6);
  CHECK(volperf::model::log_errors_near(v, 1e9, 2).empty());
}
