#include <catch2/catch.hpp>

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
