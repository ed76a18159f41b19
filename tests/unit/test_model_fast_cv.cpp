// The fast cross-validation (inner folds from one fit of all rows, rank updates, shared neighbour
// orders, folds on every core) against brute force (every inner fold refitted from scratch), and the
// inner-fold intervals: for every model and scheme, every fold's prediction and interval agree to 1e-9
// and the features kept are identical; intervals never see the row they are for.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "model/ablation_loo.hpp"
#include "model/nearest_gpu.hpp"
#include "model/validate.hpp"

using namespace volperf::model;

namespace {

// 10 devices (3 vendors, 3 of them CPUs, some with a measured bandwidth) x 2 kernels x 3 sizes:
// time = work x speed x vendor effect x a deterministic wobble.
Dataset small_fleet() {
  Dataset d;
  const char* vendors[] = {"NVIDIA", "AMD", "Intel"};
  for (int i = 0; i < 10; ++i) {
    Device v;
    v.key = v.name = "d" + std::to_string(i);
    v.vendor = vendors[i % 3];
    v.device_type = i < 3 ? "cpu" : "gpu";
    v.architecture = i % 2 ? "arch-a" : "arch-b";
    v.vendor_bandwidth_gbs = i < 3 ? 30.0 + 20 * i : 150.0 * std::pow(1.35, i);
    if (i % 4 == 1) v.measured_bandwidth_gbs = 0.8 * v.vendor_bandwidth_gbs;
    v.stream_processors = i < 3 ? 16.0 * (i + 1) : 512.0 * (1 + (i * 7) % 9);
    v.clock_mhz = 1000.0 + 150 * ((i * 5) % 7);
    v.fp32_gflops = 2e-3 * v.stream_processors * v.clock_mhz * (1 + 0.3 * std::sin(1.3 * i));  // not collinear
    d.devices.push_back(v);
  }
  for (const char* kernel : {"stream", "gemm"})
    for (int s = 0; s < 3; ++s) {
      Workload w;
      w.name = std::string(kernel) + "/k/" + std::to_string(s);
      w.family = std::string(kernel) + "/k";
      w.source = "synthetic";
      w.bytes = std::ldexp(1.0, 20 + 3 * s);
      // Counted work, so the work-based model is compared too (rays and samples not proportional).
      w.rays = 6e4 * (1 + s) * (kernel[0] == 's' ? 1 : 1.5);
      w.samples = w.rays * (40 + 90 * s);
      w.working_set = w.bytes * 0.5;
      d.workloads.push_back(w);
    }
  for (int i = 0; i < 10; ++i)
    for (int w = 0; w < 6; ++w) {
      const auto& v = d.devices[std::size_t(i)];
      const double compute = w >= 3 ? 0.5 : 0.05;
      const double speed = 1 / v.vendor_bandwidth_gbs + compute / (v.stream_processors * v.clock_mhz * 1e-4);
      const double wobble = std::exp(0.2 * std::sin(3.1 * i + 1.7 * w));
      d.rows.push_back({i, w, d.workloads[std::size_t(w)].bytes * 1e-6 * speed * (1 + 0.2 * (i % 3)) * wobble + 0.01});
    }
  return d;
}

// The same with every 7th timing (from the 4th) missing: GPUs without some workloads, groups and
// workload fits of unequal size.
Dataset sparse_fleet() {
  Dataset d = small_fleet();
  std::vector<Observation> kept;
  for (std::size_t r = 0; r < d.rows.size(); ++r)
    if (r % 7 != 3) kept.push_back(d.rows[r]);
  d.rows = kept;
  return d;
}

bool close(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b));
}

// Workloads "FAMILY/0" ... of one source, sizes 2^20, 2^23, ... (NaN: no size).
void add_workloads(Dataset& d, int count, const std::string& family, const std::string& source, bool sized = true) {
  for (int s = 0; s < count; ++s) {
    Workload w;
    w.name = family + "/" + std::to_string(s);
    w.family = family;
    w.source = source;
    w.bytes = sized ? std::ldexp(1.0, 20 + 3 * s) : missing;
    d.workloads.push_back(w);
  }
}

// Every model under every scheme it handles: fast and brute-force cross-validation agree fold by fold.
int compare_fast_and_exact(const Dataset& d) {
  int compared = 0;
  for (const auto& name : model_names())
    for (Scheme scheme : {Scheme::UnseenGpu, Scheme::UnseenVolume, Scheme::Transfer}) {
      if (!make_model(name)->handles(scheme)) continue;
      FitContext fast{scheme}, exact{scheme};
      exact.exact_refits = true;
      const Validation a = cross_validate(name, d, fast), b = cross_validate(name, d, exact);
      INFO(name << " " << to_string(scheme));
      REQUIRE(a.predictions.size() == b.predictions.size());
      REQUIRE(a.folds.size() == b.folds.size());
      for (std::size_t i = 0; i < a.folds.size(); ++i) {
        CHECK(a.folds[i].held_out == b.folds[i].held_out);
        CHECK(a.folds[i].kept == b.folds[i].kept);
        CHECK(a.folds[i].inner_errors == b.folds[i].inner_errors);
        CHECK(close(a.folds[i].train_r2, b.folds[i].train_r2));
      }
      std::size_t with_interval = 0;
      for (std::size_t i = 0; i < a.predictions.size(); ++i) {
        const auto &p = a.predictions[i], &q = b.predictions[i];
        CHECK(p.row == q.row);
        CHECK(close(p.predicted_ms, q.predicted_ms));
        CHECK(close(p.low_ms, q.low_ms));
        CHECK(close(p.high_ms, q.high_ms));
        with_interval += std::isfinite(p.low_ms);
      }
      CHECK(with_interval > 0);  // the comparison covers intervals, not only NaNs
      CHECK(close(a.summary.coverage_80, b.summary.coverage_80));
      ++compared;
    }
  return compared;
}

}  // namespace

TEST_CASE("fast cross-validation equals brute-force refits for every model and scheme", "[model][cv]") {
  CHECK(compare_fast_and_exact(small_fleet()) >= 10);
}

TEST_CASE("fast cross-validation equals brute-force refits where the shortcut must refit", "[model][cv]") {
  // An architecture only one device has (without it the column is unidentified, so every inner fold of
  // its outer fold falls back to refits) and timings missing here and there (groups of unequal size,
  // absorbed effects with fewer rows: the general pair path, not the complete-design one).
  Dataset d = sparse_fleet();
  d.devices[7].architecture = "arch-c";
  CHECK(compare_fast_and_exact(d) >= 10);
}

TEST_CASE("an interval is made of the inner folds' errors only, never of the row it is for", "[model][cv]") {
  Dataset d = small_fleet();
  // Plant one timing 50x off what every other device says: only an interval that had seen this row
  // could reach it.
  std::size_t planted = 0;
  for (std::size_t r = 0; r < d.rows.size(); ++r)
    if (d.rows[r].device == 6 && d.rows[r].workload == 2) planted = r, d.rows[r].time_ms *= 50;
  for (const char* name : {"loglog-unseen-gpu", "nearest-gpu", "naive-ratio"}) {
    const Validation v = cross_validate(name, d, Scheme::UnseenGpu);
    INFO(name);
    bool found = false;
    for (const auto& p : v.predictions) {
      if (p.row != planted) continue;
      found = true;
      REQUIRE(std::isfinite(p.high_ms));
      CHECK(p.measured_ms > p.high_ms);
    }
    CHECK(found);
    std::size_t inside = 0, counted = 0;
    for (const auto& p : v.predictions)
      if (std::isfinite(p.low_ms)) ++counted, inside += p.low_ms <= p.measured_ms && p.measured_ms <= p.high_ms;
    CHECK(v.summary.with_interval == counted);
    CHECK(v.summary.coverage_80 == Approx(double(inside) / double(counted)));
    // Every fold's interval came from its training rows: 9 devices' timings at most.
    for (const auto& f : v.folds) CHECK(f.inner_errors <= 9u * 6u);
  }
}

TEST_CASE("the transfer scheme holds out target-type rows of one workload and predicts only them", "[model][cv]") {
  const Dataset d = small_fleet();
  FitContext c{Scheme::Transfer};
  const Validation v = cross_validate("naive-ratio", d, c);
  CHECK(v.folds.size() == d.workloads.size());
  CHECK(v.predictions.size() == 7u * 6u);  // the 7 GPUs on each workload
  for (const auto& p : v.predictions) CHECK(d.devices[std::size_t(d.rows[p.row].device)].device_type == "gpu");
  CHECK(std::isfinite(v.summary.coverage_80));
}

TEST_CASE("nearest-gpu's inner folds from one pair table of all GPUs equal refits without both GPUs", "[model][cv]") {
  // Every (outer, inner) pair of GPUs and correction sets of 0 to 3 terms, one of them collinear
  // (log_cores_clock = log_cores + log_clock): TwoOut against a pair table built and fitted without
  // the two GPUs, with timings missing here and there (re-anchored GPUs, unequal pair counts).
  const Dataset d = sparse_fleet();
  std::vector<std::size_t> all(d.rows.size());
  for (std::size_t r = 0; r < all.size(); ++r) all[r] = r;
  const auto shared = nearest::make_shared_part(d);
  const auto table = std::make_shared<const nearest::Table>(nearest::make_table(d, all));
  int compared = 0;
  for (const std::vector<int>& corr : std::vector<std::vector<int>>{{}, {0}, {2, 6}, {2, 3, 4}, {0, 5, 7}}) {
    const nearest::TwoOut two(table, shared, corr);
    for (int outer = 0; outer < int(d.devices.size()); ++outer) {
      const nearest::Held fast = two.held(outer);
      std::vector<double> brute;  // in TwoOut's order: inner GPU by key, then workload by key
      for (int inner : table->devices) {
        if (inner == outer) continue;
        std::vector<std::size_t> rows;
        for (std::size_t r : all)
          if (d.rows[r].device != outer && d.rows[r].device != inner) rows.push_back(r);
        const nearest::Table t = nearest::make_table(d, rows);
        const nearest::Pairs p{t, *shared, corr};
        std::vector<nearest::Pair> pairs;
        for (int b : t.devices) p.add(b, p.anchor(b, -1), pairs);
        std::vector<const nearest::Pair*> refs;
        for (const auto& q : pairs) refs.push_back(&q);
        const Eigen::VectorXd theta = corr.empty() ? Eigen::VectorXd() : p.refit(refs);
        for (std::size_t column = 0; column < table->workloads.size(); ++column) {
          if (!std::isfinite(table->log_ms(inner, Eigen::Index(column)))) continue;
          const int w = table->workloads[column];
          // The same workload as a column of the smaller table (it may lack one only the two ran).
          const auto at = std::find(t.workloads.begin(), t.workloads.end(), w);
          brute.push_back(at == t.workloads.end() ? missing : std::exp(p.predict(inner, int(at - t.workloads.begin()), theta)));
        }
      }
      REQUIRE(fast.predicted.size() == brute.size());
      for (std::size_t i = 0; i < brute.size(); ++i) CHECK(close(fast.predicted[i], brute[i]));
      ++compared;
    }
  }
  CHECK(compared == 5 * 10);
}

TEST_CASE("the unseen-GPU ablation from one fit per workload equals a fit per fold", "[model][cv]") {
  // The whole fleet, and one with timings missing here and there (GPUs without a row of some
  // workloads, workload fits of unequal size).
  for (const Dataset& d : {small_fleet(), sparse_fleet()}) {
    for (bool log_time : {false, true})
      for (const std::vector<std::string>& features :
           std::vector<std::vector<std::string>>{{"bw"}, {"bw", "cores", "flops"}, {"log_bw", "log_cores_clock"}}) {
        const LinearSpec spec{"ablation", "", log_time, LinearSpec::Pool::PerWorkload, features, {}};
        FitContext context{Scheme::UnseenGpu};
        context.intervals = false;
        const auto fast = unseen_gpu_ablation_folds(d, spec);
        REQUIRE(fast);
        const Validation exact = cross_validate([&] { return std::make_unique<LinearModel>(spec); }, d, context);
        REQUIRE(fast->predictions.size() == exact.predictions.size());
        for (std::size_t i = 0; i < exact.predictions.size(); ++i) {
          CHECK(fast->predictions[i].row == exact.predictions[i].row);
          CHECK(close(fast->predictions[i].predicted_ms, exact.predictions[i].predicted_ms));
          CHECK(close(fast->predictions[i].rel_error, exact.predictions[i].rel_error));
        }
        REQUIRE(fast->folds.size() == exact.folds.size());
        for (std::size_t i = 0; i < exact.folds.size(); ++i) {
          CHECK(fast->folds[i].held_out == exact.folds[i].held_out);
          CHECK(fast->folds[i].kept == exact.folds[i].kept);
          CHECK(close(fast->folds[i].train_r2, exact.folds[i].train_r2));
          CHECK(close(fast->folds[i].test_r2, exact.folds[i].test_r2));
          CHECK(close(fast->folds[i].median_rel_error, exact.folds[i].median_rel_error));
        }
      }
    const auto a = ablation(d, Scheme::UnseenGpu), b = ablation(d, Scheme::UnseenGpu, true);
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() >= 10);
    for (std::size_t i = 0; i < a.size(); ++i) {
      CHECK(a[i].label == b[i].label);
      CHECK(close(a[i].train_r2, b[i].train_r2));
      CHECK(close(a[i].test_r2, b[i].test_r2));
      CHECK(close(a[i].median_rel_error, b[i].median_rel_error));
    }
  }
  // A GPU with two timings of one workload: no single-row identity, so the folds are refitted.
  Dataset twice = small_fleet();
  twice.rows.push_back(twice.rows.front());
  CHECK_FALSE(unseen_gpu_ablation_folds(twice, {"ablation", "", false, LinearSpec::Pool::PerWorkload, {"bw"}, {}}));
}

TEST_CASE("fast cross-validation equals brute-force refits above the old rank bound of the pair systems", "[model][cv]") {
  // 36 architectures of two GPUs each on two workloads: the pooled model's design with the architecture
  // term has rank above 32, which the pair systems used to refuse (every outer fold refitted); now up to 64.
  Dataset d;
  for (int i = 0; i < 72; ++i) {
    Device v;
    v.key = v.name = "g" + std::to_string(i);
    v.vendor = i % 2 ? "NVIDIA" : "AMD";
    v.device_type = "gpu";
    v.architecture = "arch-" + std::to_string(i / 2);
    v.vendor_bandwidth_gbs = 100.0 * std::pow(1.04, i);
    v.stream_processors = 256.0 * (1 + (i * 7) % 13);
    v.clock_mhz = 1000.0 + 37 * ((i * 5) % 11);
    v.fp32_gflops = 2e-3 * v.stream_processors * v.clock_mhz;
    d.devices.push_back(v);
  }
  add_workloads(d, 2, "k", "synthetic");
  for (int i = 0; i < 72; ++i)
    for (int w = 0; w < 2; ++w) {
      const auto& v = d.devices[std::size_t(i)];
      const double arch = std::exp(0.3 * std::sin(1.9 * (i / 2)));
      d.rows.push_back({i, w, d.workloads[std::size_t(w)].bytes * 1e-6 / v.vendor_bandwidth_gbs * arch *
                                  std::exp(0.05 * std::sin(3.1 * i + 1.7 * w)) + 0.01});
    }
  FitContext fast{Scheme::UnseenGpu}, exact{Scheme::UnseenGpu};
  exact.exact_refits = true;
  const Validation a = cross_validate("pooled-loglog", d, fast), b = cross_validate("pooled-loglog", d, exact);
  REQUIRE(a.predictions.size() == b.predictions.size());
  bool architecture = false;
  for (std::size_t i = 0; i < a.folds.size(); ++i) {
    CHECK(a.folds[i].kept == b.folds[i].kept);
    for (const auto& f : a.folds[i].kept) architecture = architecture || f == "architecture";
  }
  CHECK(architecture);  // the wide term was chosen, so the wide systems were solved
  for (std::size_t i = 0; i < a.predictions.size(); ++i) {
    CHECK(close(a.predictions[i].predicted_ms, b.predictions[i].predicted_ms));
    CHECK(close(a.predictions[i].low_ms, b.predictions[i].low_ms));
    CHECK(close(a.predictions[i].high_ms, b.predictions[i].high_ms));
  }
}

TEST_CASE("cross-suite transfer never sees the test suite's GPU timings", "[model][cv][transfer]") {
  // Two suites of different kernels on different devices. Multiplying every GPU time of the test suite by
  // 1000 changes what is measured, never what is predicted: a fit that saw those rows would move.
  auto suites = [](double poison) {
    Dataset d = small_fleet();
    for (auto& w : d.workloads) w.source = "suite-a";
    const std::size_t devices = d.devices.size(), workloads = d.workloads.size();
    for (std::size_t i = 0; i < devices; ++i) {
      Device v = d.devices[i];
      v.key = v.name = "b-" + v.name;
      v.vendor_bandwidth_gbs *= 1.3;
      d.devices.push_back(v);
    }
    add_workloads(d, 3, "scene", "suite-b", false);
    for (std::size_t i = 0; i < devices; ++i)
      for (std::size_t w = 0; w < 3; ++w) {
        const auto& v = d.devices[devices + i];
        const double t = 50.0 * (1 + double(w)) / v.vendor_bandwidth_gbs * std::exp(0.1 * std::sin(double(i * 3 + w)));
        d.rows.push_back({int(devices + i), int(workloads + w), v.device_type == "gpu" ? t * poison : t});
      }
    return d;
  };
  const Dataset plain = suites(1), poisoned = suites(1000);
  FitContext c{Scheme::Transfer};
  int compared = 0;
  for (const auto& name : model_names()) {
    if (!make_model(name)->handles(Scheme::Transfer)) continue;
    INFO(name);
    const Validation a = cross_suite(name, plain, "suite-a", "suite-b", c);
    const Validation b = cross_suite(name, poisoned, "suite-a", "suite-b", c);
    REQUIRE(a.predictions.size() == 7 * 3);  // suite b's GPUs (7) x its workloads
    REQUIRE(b.predictions.size() == a.predictions.size());
    for (std::size_t i = 0; i < a.predictions.size(); ++i) {
      CHECK(plain.devices[std::size_t(plain.rows[a.predictions[i].row].device)].device_type == "gpu");
      CHECK(plain.workloads[std::size_t(plain.rows[a.predictions[i].row].workload)].source == "suite-b");
      CHECK((a.predictions[i].predicted_ms == b.predictions[i].predicted_ms ||
             (std::isnan(a.predictions[i].predicted_ms) && std::isnan(b.predictions[i].predicted_ms))));
      CHECK(close(a.predictions[i].low_ms, b.predictions[i].low_ms));
      CHECK(b.predictions[i].measured_ms == Approx(1000 * a.predictions[i].measured_ms));
    }
    ++compared;
  }
  CHECK(compared >= 5);
  CHECK_THROWS_AS(cross_suite("pooled-loglog-bw", plain, "suite-a", "suite-a", c), std::invalid_argument);
  CHECK_THROWS_AS(cross_suite("pooled-loglog-bw", plain, "suite-a", "nothing", c), std::invalid_argument);
}

TEST_CASE("leave one architecture out removes every GPU of the held-out architecture from the fit", "[model][cv]") {
  // Three architectures; multiplying every time of one of them by 1000 must leave that architecture's own
  // held-out predictions unchanged (none of its GPUs was in the fit that predicted them), for every model.
  auto fleet = [](double poison) {
    Dataset d = small_fleet();
    for (std::size_t i = 0; i < d.devices.size(); ++i) d.devices[i].architecture = "arch-" + std::to_string(i % 3);
    for (auto& o : d.rows)
      if (d.devices[std::size_t(o.device)].architecture == "arch-1") o.time_ms *= poison;
    return d;
  };
  const Dataset plain = fleet(1), poisoned = fleet(1000);
  FitContext c{Scheme::UnseenGpu};
  c.by_architecture = true;
  int compared = 0;
  for (const auto& name : model_names()) {
    if (!make_model(name)->handles(Scheme::UnseenGpu)) continue;
    INFO(name);
    const Validation a = cross_validate(name, plain, c), b = cross_validate(name, poisoned, c);
    REQUIRE(a.folds.size() == 3);  // one fold per architecture
    CHECK(a.folds[1].held_out == "arch-1");
    REQUIRE(a.predictions.size() == b.predictions.size());
    std::size_t checked = 0;
    for (std::size_t i = 0; i < a.predictions.size(); ++i) {
      if (plain.devices[std::size_t(plain.rows[a.predictions[i].row].device)].architecture != "arch-1") continue;
      CHECK(((a.predictions[i].predicted_ms == b.predictions[i].predicted_ms) ||
             (std::isnan(a.predictions[i].predicted_ms) && std::isnan(b.predictions[i].predicted_ms))));
      ++checked;
    }
    CHECK(checked == 3 * 6);  // devices 1, 4 and 7 x 6 workloads
    ++compared;
  }
  CHECK(compared >= 6);
}
