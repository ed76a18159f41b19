// volperf loo-speed (hidden; the old name bench-loo is kept as an alias): times leave-one-out of the
// pooled model on a deterministic synthetic data set of D devices x W workloads, and checks a few held-out
// predictions against brute-force refits.
#include <chrono>
#include <cmath>
#include <random>

#include "cli/command.hpp"
#include "core/stats.hpp"
#include "model/ols.hpp"

namespace volperf::cli {
namespace {

struct LooSpeedOptions {
  int devices = 1000, workloads = 100, repeats = 5;
  unsigned seed = 1;
  bool explicit_dummies = false;
};

struct Synthetic {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::vector<int> workload, device;
};

// log t = work(w) - 0.9 log bw + 0.3 log(cores x clock) - 0.2 [vendor B] + noise (sd 0.1).
Synthetic generate(const LooSpeedOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> log_bw(std::log(100.0), std::log(2000.0)), log_cc(std::log(1e6), std::log(3e7));
  std::normal_distribution<double> work(0, 2), noise(0, 0.1);
  std::bernoulli_distribution vendor(0.4);
  Eigen::MatrixXd dev(o.devices, 3);
  for (int d = 0; d < o.devices; ++d) dev.row(d) << log_bw(rng), log_cc(rng), vendor(rng) ? 1.0 : 0.0;
  std::vector<double> effect(std::size_t(o.workloads));
  for (auto& e : effect) e = work(rng);
  Synthetic s;
  const Eigen::Index n = Eigen::Index(o.devices) * o.workloads;
  s.x.resize(n, 3);
  s.y.resize(n);
  for (int d = 0, i = 0; d < o.devices; ++d)
    for (int w = 0; w < o.workloads; ++w, ++i) {
      s.x.row(i) = dev.row(d);
      s.y[i] = effect[std::size_t(w)] - 0.9 * dev(d, 0) + 0.3 * dev(d, 1) - 0.2 * dev(d, 2) + noise(rng);
      s.workload.push_back(w);
      s.device.push_back(d);
    }
  return s;
}

template <class F>
stats::Summary time_ms(int repeats, F&& f) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return stats::summarize(ms);
}

// Largest difference between the shortcut and a refit without device d, over a few devices.
double brute_force_gap(const Synthetic& s, const model::OlsOptions& o, const Eigen::VectorXd& fast, int devices) {
  double gap = 0;
  for (int d : {0, devices / 2, devices - 1}) {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < s.x.rows(); ++i)
      if (s.device[std::size_t(i)] != d) keep.push_back(i);
    Eigen::MatrixXd x(Eigen::Index(keep.size()), 3);
    Eigen::VectorXd y(x.rows());
    model::OlsOptions os = o;
    os.absorb.clear();
    for (std::size_t k = 0; k < keep.size(); ++k) {
      x.row(Eigen::Index(k)) = s.x.row(keep[k]);
      y[Eigen::Index(k)] = s.y[keep[k]];
      os.absorb.push_back(s.workload[std::size_t(keep[k])]);
    }
    const auto fit = model::fit_ols(x, y, {"log_bw", "log_cores_clock", "vendor"}, os);
    for (Eigen::Index i = 0; i < s.x.rows(); ++i)
      if (s.device[std::size_t(i)] == d) gap = std::max(gap, std::fabs(fit.predict(s.x.row(i), s.workload[std::size_t(i)]) - fast[i]));
  }
  return gap;
}

void run(const Globals& g, const LooSpeedOptions& o) {
  const Synthetic s = generate(o);
  model::OlsOptions options;
  options.absorb = s.workload;
  Eigen::VectorXd rows_fast, groups_fast;
  const auto fit = time_ms(o.repeats, [&] { model::fit_ols(s.x, s.y, {"log_bw", "log_cores_clock", "vendor"}, options); });
  const auto rows = time_ms(o.repeats, [&] { rows_fast = model::loo_predictions(s.x, s.y, options); });
  const auto groups = time_ms(o.repeats, [&] { groups_fast = model::group_loo_predictions(s.x, s.y, s.device, options); });
  const double gap = brute_force_gap(s, options, groups_fast, o.devices);
  nlohmann::json out = {
      {"devices", o.devices}, {"workloads", o.workloads}, {"rows", s.x.rows()}, {"repeats", o.repeats}, {"seed", o.seed},
      {"fit_ms", {{"median", fit.median}, {"min", fit.min}, {"max", fit.max}}},
      {"leave_one_row_out_ms", {{"median", rows.median}, {"min", rows.min}, {"max", rows.max}}},
      {"leave_one_device_out_ms", {{"median", groups.median}, {"min", groups.min}, {"max", groups.max}}},
      {"max_gap_to_brute_force_refit", gap}};
  if (!g.json) {
    std::printf("%d devices x %d workloads = %lld rows, pooled model (workload effects absorbed + 3 device terms)\n",
                o.devices, o.workloads, (long long)s.x.rows());
    std::printf("one fit                  median %8.1f ms (min %.1f, max %.1f, %d runs)\n", fit.median, fit.min, fit.max, o.repeats);
    std::printf("leave one row out        median %8.1f ms (min %.1f, max %.1f)\n", rows.median, rows.min, rows.max);
    std::printf("leave one device out     median %8.1f ms (min %.1f, max %.1f)\n", groups.median, groups.min, groups.max);
    std::printf("largest difference to a brute-force refit (3 devices): %.2e (log ms)\n", gap);
  }
  if (o.explicit_dummies) {  // the same model with one indicator column per workload instead of absorption
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(s.x.rows(), 3 + o.workloads);
    x.leftCols(3) = s.x;
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 3 + s.workload[std::size_t(i)]) = 1;
    model::OlsOptions plain;
    plain.intercept = false;
    const auto dummies = time_ms(1, [&] { model::loo_predictions(x, s.y, plain); });
    out["explicit_dummies_leave_one_row_out_ms"] = dummies.median;
    if (!g.json) std::printf("leave one row out, %d explicit dummy columns instead: %.1f ms (1 run)\n", o.workloads, dummies.median);
  }
  if (g.json) print_json(out);
}

void setup_loo_speed(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<LooSpeedOptions>();
  // Not a micro-benchmark of bench/: the speed of the models' leave-one-out shortcuts.
  CLI::App* cmd = parent.add_subcommand("loo-speed", "Speed of the leave-one-out shortcuts on synthetic data");
  cmd->alias("bench-loo");
  cmd->group("");  // hidden from --help: a developer's benchmark, not a user command
  cmd->add_option("--devices", o->devices, "synthetic devices")->check(CLI::Range(2, 100000))->capture_default_str();
  cmd->add_option("--workloads", o->workloads, "synthetic workloads")->check(CLI::Range(2, 100000))->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "timed repetitions")->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed")->capture_default_str();
  cmd->add_flag("--explicit-dummies", o->explicit_dummies, "also time the model with explicit workload columns");
  cmd->callback([&g, o] { run(g, *o); });
}

VOLPERF_COMMAND("loo-speed", setup_loo_speed);

}  // namespace
}  // namespace volperf::cli
