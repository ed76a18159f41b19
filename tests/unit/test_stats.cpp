#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/stats.hpp"

using namespace volperf;

TEST_CASE("median and MAD of odd and even samples", "[stats]") {
  CHECK(stats::median({3, 1, 2}) == 2);
  CHECK(stats::median({4, 1, 3, 2}) == 2.5);
  const auto s = stats::summarize({1, 2, 3, 4, 100});
  CHECK(s.median == 3);
  CHECK(s.mad == 1);
  CHECK(s.min == 1);
  CHECK(s.max == 100);
  CHECK(s.n == 5);
}

// Many values take a radix select instead of nth_element: the same order statistics, so exactly the
// same median, for ties, infinities, negatives and both parities (a brute-force sort is the reference).
TEST_CASE("the median of many values is the middle of their sorted order, exactly", "[stats]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<double> v(256 + std::size_t(rng() % 1500));
    for (double& x : v) {
      const double u = normal(rng);
      switch (trial % 5) {
        case 0: x = std::fabs(std::exp(0.15 * u) - 1); break;  // relative errors
        case 1: x = std::round(3 * u) + 0.0; break;             // many ties (+0 only)
        case 2: x = rng() % 10 ? std::fabs(u) : INFINITY; break;
        case 3: x = rng() % 2 ? 1.0 : 2.0; break;               // two values
        default: x = std::exp(30 * u) * (rng() % 3 ? 1 : -1);   // 26 decades, both signs
      }
    }
    auto sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    const double expected = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    INFO("trial " << trial << ", " << n << " values");
    CHECK(stats::median(v) == expected);
    ++compared;
  }
  CHECK(compared == 400);
  // NaN (no rank) and -0 take nth_element as before.
  std::vector<double> signed_zero(300, 1.0);
  for (std::size_t i = 0; i < 200; ++i) signed_zero[i] = -0.0;
  CHECK(stats::median(signed_zero) == 0.0);
}

TEST_CASE("outliers are flagged, not dropped", "[stats]") {
  const std::vector<double> v = {10, 10.1, 9.9, 10.05, 9.95, 30};
  const auto flags = stats::outliers(v);
  REQUIRE(flags.size() == v.size());
  CHECK(flags[5]);
  for (int i = 0; i < 5; ++i) CHECK_FALSE(flags[i]);
}

TEST_CASE("constant samples have no spread and no outliers", "[stats]") {
  const auto s = stats::summarize({5, 5, 5, 5});
  CHECK(s.mad == 0);
  CHECK(s.cv == 0);
  for (bool f : stats::outliers({5, 5, 5, 5})) CHECK_FALSE(f);
}

TEST_CASE("conformal band: the order statistics of past errors, by rank", "[stats]") {
  std::vector<double> ten, twenty;
  for (int i = 1; i <= 10; ++i) ten.push_back(i);
  for (int i = 1; i <= 20; ++i) twenty.push_back(i);
  CHECK(stats::conformal_band(ten, 0.8) == std::pair(1.0, 10.0));     // ranks floor(1.1) = 1, ceil(9.9) = 10
  CHECK(stats::conformal_band(twenty, 0.8) == std::pair(2.0, 19.0));  // floor(2.1) = 2, ceil(18.9) = 19
  CHECK(stats::conformal_band(twenty, 0.5) == std::pair(5.0, 16.0));  // floor(5.25) = 5, ceil(15.75) = 16
  CHECK(stats::conformal_band({1, 2, 3}, 0.8) == std::pair(1.0, 3.0));  // too few: the extremes
  const auto none = stats::conformal_band({}, 0.8);
  CHECK((std::isnan(none.first) && std::isnan(none.second)));
}

TEST_CASE("conformal band: an 80 % band from 10 errors holds a new error at least 80 % of the time", "[stats]") {
  // Many trials of 10 past errors and one new one, all from one distribution: the share of new errors
  // inside the band. Type-7 quantiles at 0.1 and 0.9 cover about 0.65 here, which is what made the
  // leave-one-volume-out intervals of 11 volumes too narrow.
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> draw(0.0, 0.5);
  int inside = 0, inside_interpolated = 0;
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> past(10);
    for (double& e : past) e = draw(rng);
    std::sort(past.begin(), past.end());
    const double next = draw(rng);
    const auto [lo, hi] = stats::conformal_band(past, 0.8);
    inside += lo <= next && next <= hi;
    inside_interpolated += stats::quantile(past, 0.1) <= next && next <= stats::quantile(past, 0.9);
  }
  const double coverage = double(inside) / trials, interpolated = double(inside_interpolated) / trials;
  CHECK(coverage == Approx(9.0 / 11).margin(0.015));  // (rank 10 - rank 1) / (n + 1)
  CHECK(coverage >= 0.8);
  CHECK(interpolated < 0.70);
}

TEST_CASE("conformal band: values partitioned in place give the band of the sorted values", "[stats]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> error(0.0, 0.3);
  for (std::size_t n : {1u, 2u, 9u, 10u, 57u, 4000u})
    for (double coverage : {0.5, 0.8, 0.95}) {
      INFO(n << " values, coverage " << coverage);
      std::vector<double> values(n);
      for (double& v : values) v = error(rng);
      std::vector<double> sorted = values;
      std::sort(sorted.begin(), sorted.end());
      volperf::stats::partition_for_conformal_band(values, coverage);
      CHECK(volperf::stats::conformal_band(values, coverage) == volperf::stats::conformal_band(sorted, coverage));
    }
  std::vector<double> none;
  volperf::stats::partition_for_conformal_band(none, 0.8);
  CHECK(none.empty());
}
