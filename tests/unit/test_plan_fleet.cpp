// plan --workload's arithmetic (plan/fleet.hpp): the least GPU count against brute force, and the probability
// that every session meets its rate against the plan's own confidence and against enumeration.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <random>

#include "core/stats.hpp"
#include "plan/fleet.hpp"

using namespace volperf::plan;

namespace {

SessionLoad session(const std::string& name, int users, double fps, double ms, int volume, double volume_bytes = 1e9,
                    double image_bytes = 1e7) {
  SessionLoad s;
  s.name = name, s.users = users, s.fps = fps, s.frame_ms = ms, s.volume = volume;
  s.volume_bytes = volume_bytes, s.image_bytes = image_bytes;
  return s;
}

// Whether `users` (per session) go onto `gpus` GPUs, by trying every assignment of each user to a GPU (GPUs
// filled in order, so equal GPUs are not tried twice).
bool brute_force_fits(const std::vector<SessionLoad>& s, double usable, double capacity, int gpus) {
  std::vector<std::size_t> owner;
  for (std::size_t k = 0; k < s.size(); ++k)
    for (int u = 0; u < s[k].users; ++u) owner.push_back(k);
  std::vector<std::vector<int>> bins(std::size_t(gpus), std::vector<int>(s.size(), 0));
  auto fits = [&](const std::vector<int>& b) {
    double load = 0, bytes = 0;
    std::vector<int> seen;
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (!b[k]) continue;
      load += b[k] * s[k].load_per_user();
      bytes += b[k] * s[k].image_bytes;
      if (std::find(seen.begin(), seen.end(), s[k].volume) == seen.end()) seen.push_back(s[k].volume), bytes += s[k].volume_bytes;
    }
    return load <= capacity * (1 + 1e-12) && bytes <= usable;
  };
  std::function<bool(std::size_t, int)> place = [&](std::size_t item, int used) {
    if (item == owner.size()) return true;
    for (int g = 0; g < std::min(gpus, used + 1); ++g) {
      ++bins[std::size_t(g)][owner[item]];
      if (fits(bins[std::size_t(g)]) && place(item + 1, std::max(used, g + 1))) return true;
      --bins[std::size_t(g)][owner[item]];
    }
    return false;
  };
  return place(0, 0);
}

void check_packing_valid(const std::vector<SessionLoad>& s, const Packing& p, double usable, double capacity) {
  std::vector<int> served(s.size(), 0);
  for (const Bin& b : p.bins) {
    double load = 0, bytes = 0;
    std::vector<int> seen;
    for (std::size_t k = 0; k < s.size(); ++k) {
      served[k] += b.users[k];
      if (!b.users[k]) continue;
      load += b.users[k] * s[k].load_per_user();
      bytes += b.users[k] * s[k].image_bytes;
      if (std::find(seen.begin(), seen.end(), s[k].volume) == seen.end()) seen.push_back(s[k].volume), bytes += s[k].volume_bytes;
    }
    CHECK(load <= capacity * (1 + 1e-9));
    CHECK(bytes <= usable);
  }
  for (std::size_t k = 0; k < s.size(); ++k) CHECK(served[k] == s[k].users);
}

std::shared_ptr<const ErrorBand> band(std::vector<double> e) { return std::make_shared<const ErrorBand>(std::move(e)); }

std::vector<double> spread(std::size_t n, double centre, double width, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(centre, width);
  std::vector<double> out(n);
  for (double& x : out) x = d(rng);
  return out;
}

}  // namespace

TEST_CASE("workload packing: the least GPU count equals brute force on small mixes", "[plan][workload]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ms(2, 30), fps(5, 60);
  std::uniform_int_distribution<int> users(1, 4), sessions(1, 3), volume_gb(1, 20);
  int compared = 0, multi = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<SessionLoad> s;
    const int n = sessions(rng);
    for (int k = 0; k < n; ++k) {
      s.push_back(session("s" + std::to_string(k), users(rng), fps(rng), ms(rng), k % 2, volume_gb(rng) * 1e9, 3.3e7));
      if (s.back().load_per_user() > 0.8) s.back().frame_ms *= 0.5 / s.back().load_per_user();
    }
    const double usable = 24e9 * 0.9, headroom = 0.2;
    const Packing p = pack(s, usable, headroom);
    INFO("trial " << trial);
    REQUIRE(p.feasible);
    CHECK(p.exact);
    check_packing_valid(s, p, usable, 1 - headroom);
    CHECK(p.gpus >= p.lower_bound);
    // Brute force: the packing's count fits, one fewer does not.
    CHECK(brute_force_fits(s, usable, 1 - headroom, p.gpus));
    if (p.gpus > 1) CHECK_FALSE(brute_force_fits(s, usable, 1 - headroom, p.gpus - 1));
    ++compared;
    multi += p.gpus > 1;
  }
  CHECK(compared == 60);
  CHECK(multi > 20);  // the mixes are not all one GPU
}

TEST_CASE("workload packing: large mixes by first fit decreasing, never below the lower bound", "[plan][workload]") {
  std::vector<SessionLoad> s;
  for (int k = 0; k < 20; ++k) s.push_back(session("s" + std::to_string(k), 3 + k % 5, 30, 2 + k % 7, k % 6, 2e9, 3.3e7));
  const Packing p = pack(s, 80e9 * 0.9, 0.2);
  REQUIRE(p.feasible);
  CHECK_FALSE(p.exact);  // 4^4 x 5^4 x ... states: beyond the exact bound
  check_packing_valid(s, p, 80e9 * 0.9, 0.8);
  CHECK(p.gpus >= p.lower_bound);
  CHECK(p.gpus <= std::ceil(11.0 / 9 * p.lower_bound + 1));  // FFD's bound on one dimension, here memory is slack
}

TEST_CASE("workload packing: a user the headroom cannot hold, or a volume no GPU holds, is no fleet", "[plan][workload]") {
  Packing p = pack({session("ct", 1, 30, 30, 0)}, 20e9, 0.2);  // 90 % of a GPU for one user
  CHECK_FALSE(p.feasible);
  CHECK_THAT(p.why, Catch::Contains("ct") && Catch::Contains("90 %") && Catch::Contains("80 %"));
  p = pack({session("sim", 1, 10, 10, 0, 30e9)}, 20e9, 0.2);
  CHECK_FALSE(p.feasible);
  CHECK_THAT(p.why, Catch::Contains("do not fit"));
  // A split session: groups of 4 GPUs of its own, as many users per group as its load allows.
  SessionLoad split = session("sim", 5, 10, 30, 0, 15e9);
  split.group = 4;
  p = pack({split, session("ct", 2, 30, 5, 1)}, 20e9, 0.2);
  REQUIRE(p.feasible);
  int groups = 0;
  for (const Bin& b : p.bins) groups += b.group == 4;
  CHECK(groups == 3);  // 0.3 of a group per user: two users per group, five users
  CHECK(p.gpus == 3 * 4 + 1);
}

TEST_CASE("workload probability: one session on one GPU is that row's confidence", "[plan][workload]") {
  for (std::size_t size : {std::size_t(40), std::size_t(500)}) {  // below and above the 200 points combine keeps
    const auto gpu = band(spread(size, 0.1, 0.4, 1)), volume = band(spread(size / 2 + 3, -0.05, 0.2, 2));
    for (double ms : {5.0, 20.0, 33.0, 45.0, 80.0}) {
      SessionLoad s = session("ct", 1, 30, ms, 0);
      s.gpu_errors = gpu;
      s.volume_errors = volume;
      s.shift = 1.1;
      const Packing p = pack({s}, 20e9, 0, 0.2);  // sized at a fifth of the time: one GPU whatever the time
      REQUIRE(p.feasible);
      const FleetProbability f = meet_probability({s}, p, 0);
      // The plan's confidence: the combined band (volume step, then GPU step) within the budget.
      const double confidence = ErrorBand::combine(*volume, *gpu).probability_within(ms * 1.1, 1000.0 / 30);
      INFO("errors " << size << ", " << ms << " ms");
      CHECK(f.method == "exact");
      CHECK(f.all == Approx(confidence).margin(1e-12));
      CHECK(f.per_session[0] == Approx(confidence).margin(1e-12));
    }
  }
  // Without an error distribution there is no probability to state.
  const Packing p = pack({session("ct", 1, 30, 10, 0)}, 20e9, 0);
  CHECK(std::isnan(meet_probability({session("ct", 1, 30, 10, 0)}, p, 0).all));
}

TEST_CASE("workload probability: sessions sharing one transfer lie between the product and the smallest", "[plan][workload]") {
  // Two volumes on their own GPUs, one GPU error (the same transfer to the same GPU) and a volume error each:
  // their errors are positively correlated, so P(both) is above the product of their chances (independence)
  // and below the smaller one (the errors moving as one).
  const auto gpu = band(spread(300, 0.0, 0.5, 3));
  SessionLoad a = session("ct", 2, 30, 10, 0), b = session("sim", 1, 10, 40, 1, 15e9);
  for (SessionLoad* s : {&a, &b}) s->gpu_errors = gpu;
  a.volume_errors = band(spread(150, 0.0, 0.3, 4));
  b.volume_errors = band(spread(120, 0.1, 0.3, 5));
  const Packing p = pack({a, b}, 20e9, 0.2);
  REQUIRE(p.feasible);
  REQUIRE(p.gpus == 2);  // 0.6 + 0.4 would fit one GPU's 0.8 only at 1.0: one each
  const FleetProbability f = meet_probability({a, b}, p, 0.2);
  CHECK(f.method == "exact");
  const double pa = f.per_session[0], pb = f.per_session[1];
  INFO(pa << " " << pb << " " << f.all);
  CHECK(f.all > pa * pb + 0.01);
  CHECK(f.all < std::min(pa, pb) - 0.01);
  // As docs/procurement.md computes it: the mean over the GPU errors g of the product of each volume's
  // chance given g (every point of each band, the bands being under 200 long for the volumes).
  const auto& gs = gpu->log_errors();
  std::vector<double> gp(200);
  // ErrorBand::combine thins a band to 200 evenly spaced quantiles; the fleet does the same.
  for (std::size_t i = 0; i < 200; ++i) gp[i] = volperf::stats::quantile(gs, (double(i) + 0.5) / 200);
  double expected = 0;
  for (double g : gp) {
    double prod = 1;
    for (const SessionLoad* s : {&a, &b}) {
      const double limit = std::log(0.8 / (s->users * s->fps * s->frame_ms / 1000));
      std::size_t ok = 0;
      for (double v : s->volume_errors->log_errors()) ok += g + v <= limit;
      prod *= double(ok) / double(s->volume_errors->size());
    }
    expected += prod / 200;
  }
  CHECK(f.all == Approx(expected).margin(1e-9));
}

TEST_CASE("workload probability: a GPU serving two volumes is a Monte Carlo within its error of enumeration", "[plan][workload]") {
  SessionLoad a = session("ct", 1, 30, 12, 0), b = session("mri", 1, 30, 10, 1);
  a.gpu_errors = b.gpu_errors = band({-0.3, -0.1, 0.0, 0.1, 0.25});
  a.volume_errors = band({-0.2, 0.0, 0.05, 0.3});
  b.volume_errors = band({-0.25, -0.1, 0.1, 0.2, 0.4, 0.5});
  const Packing p = pack({a, b}, 20e9, 0.2);
  REQUIRE(p.gpus == 1);  // 0.36 + 0.3 within 0.8
  const FleetProbability f = meet_probability({a, b}, p, 0.2);
  CHECK(f.method == "monte-carlo");
  // Every (g, v_a, v_b) equally likely.
  double ok = 0, total = 0;
  for (double g : a.gpu_errors->log_errors())
    for (double va : a.volume_errors->log_errors())
      for (double vb : b.volume_errors->log_errors()) {
        ok += (0.36 * std::exp(g + va) + 0.3 * std::exp(g + vb)) <= 0.8;
        ++total;
      }
  // 2000 draws of the volume errors per GPU error: a standard error under 0.012.
  CHECK(f.all == Approx(ok / total).margin(0.03));
  CHECK(f.all > 0.05);
  CHECK(f.all < 0.95);
}
