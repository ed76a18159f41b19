// The pieces several modules share (docs/architecture.md): forward selection, the interval from held-out
// log errors, the interleaved timing rounds, and the joined lists of messages and reports.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>
#include <vector>
#include <utility>

#include "core/util.hpp"
#include "model/predictor.hpp"
#include "model/selection.hpp"
#include "render/rounds.hpp"

using namespace volperf;

namespace {

// Score of a chosen set: 10 minus the candidates' gains, so candidate 2 (gain 5) is best, then 0 (gain 3).
double score_of(const std::vector<std::size_t>& chosen) {
  const double gain[] = {3, 0.001, 5, 1};
  double s = 10;
  for (std::size_t i : chosen) s -= gain[i];
  return s;
}

}  // namespace

TEST_CASE("forward_path adds the best candidate per round while it gains more than min_gain", "[model][selection]") {
  const auto all = [](const std::vector<std::size_t>&, std::size_t) { return true; };
  const model::ForwardPath p = model::forward_path(4, 10, 4, score_of, all, 0.01);
  // Candidate 1 gains 0.001 < min_gain, so it is never added.
  CHECK(p.chosen == std::vector<std::size_t>{2, 0, 3});
  CHECK(p.scores == std::vector<double>{5, 2, 1});
  CHECK(p.score == 1);
  CHECK(model::forward_path(4, 10, 1, score_of, all, 0.01).chosen == std::vector<std::size_t>{2});  // max_added
  // A start score no candidate beats by min_gain: nothing is added and the score stays.
  const model::ForwardPath none = model::forward_path(4, 4, 4, score_of, all, 0.01);
  CHECK(none.chosen.empty());
  CHECK(none.score == 4);
  // `allowed` excludes candidates (frame: one form per feature).
  const auto not_two = [](const std::vector<std::size_t>&, std::size_t i) { return i != 2; };
  CHECK(model::forward_path(4, 10, 4, score_of, not_two, 0.01).chosen == std::vector<std::size_t>{0, 3});
}

TEST_CASE("forward_path breaks ties within the tolerance for the earlier candidate", "[model][selection]") {
  const auto all = [](const std::vector<std::size_t>&, std::size_t) { return true; };
  // Candidate 1 scores lower than candidate 0 by 1e-12 relative: a tie under 1e-9, a win without tolerance.
  const auto score = [](const std::vector<std::size_t>& c) { return c.empty() ? 2.0 : c[0] == 0 ? 1.0 : 1.0 - 1e-12; };
  CHECK(model::forward_path(2, 2, 1, score, all, 0, 1e-9).chosen == std::vector<std::size_t>{0});
  CHECK(model::forward_path(2, 2, 1, score, all, 0, 0).chosen == std::vector<std::size_t>{1});
  // Scoring from another first candidate (folds side by side) changes the order of the calls only.
  CHECK(model::forward_path(2, 2, 1, score, all, 0, 1e-9, 1).chosen == std::vector<std::size_t>{0});
  CHECK(model::forward_path(2, 2, 1, score, all, 0, 0, 1).chosen == std::vector<std::size_t>{1});
  std::vector<std::size_t> order;
  const auto logged = [&](const std::vector<std::size_t>& c) { return order.push_back(c.back()), score_of(c); };
  const model::ForwardPath p = model::forward_path(4, 10, 4, logged, all, 0.01, 0, 3);
  CHECK(p.chosen == std::vector<std::size_t>{2, 0, 3});
  CHECK(std::vector<std::size_t>(order.begin(), order.begin() + 4) == std::vector<std::size_t>{3, 0, 1, 2});
}

TEST_CASE("forward_select keeps the mandatory features first and counts them in max_features", "[model][selection]") {
  const std::vector<std::string> candidates = {"a", "b", "c"};
  const auto score = [](const std::vector<std::string>& f) { return 10.0 - double(f.size()); };
  const model::Selection s = model::forward_select({"m"}, candidates, score, 3, 0.5);
  CHECK(s.features == std::vector<std::string>{"m", "a", "b"});
  CHECK(s.score == 7);
}

TEST_CASE("interval_from_log_errors takes the conformal ranks of the errors as ratios", "[model]") {
  std::vector<double> errors;
  for (double r : {0.25, 0.5, 0.8, 1.0, 1.25, 2.0, 4.0}) errors.push_back(std::log(r));  // sorted, n = 7
  // 50 %: ranks floor(8 x 0.25) = 2 and ceil(8 x 0.75) = 6 of 7.
  const model::Interval half = model::interval_from_log_errors(errors, 10, 0.5);
  CHECK(half.low_ms == Approx(5));
  CHECK(half.high_ms == Approx(20));
  CHECK(half.coverage == 0.5);
  // 80 %: ranks floor(0.8) and ceil(7.2) lie beyond the 7 errors: the extremes (which cover 6/8).
  const model::Interval most = model::interval_from_log_errors(errors, 10, 0.8);
  CHECK(most.low_ms == Approx(2.5));
  CHECK(most.high_ms == Approx(40));
  CHECK(std::isnan(model::interval_from_log_errors({}, 10, 0.8).low_ms));
  CHECK(std::isnan(model::interval_from_log_errors(errors, 0, 0.8).high_ms));
}

TEST_CASE("run_rounds gives every item one slice per round, in order, and stops when asked", "[render]") {
  std::vector<std::pair<int, std::size_t>> order;
  std::vector<int> after;
  render::run_rounds(2, 3, {.slice = [&](int r, std::size_t i) { order.emplace_back(r, i); },
                            .after_round = [&](int r) { after.push_back(r); }});
  CHECK(order == std::vector<std::pair<int, std::size_t>>{{0, 0}, {0, 1}, {0, 2}, {1, 0}, {1, 1}, {1, 2}});
  CHECK(after == std::vector<int>{0, 1});
  order.clear();
  render::run_rounds(3, 3, {.slice = [&](int r, std::size_t i) { order.emplace_back(r, i); },
                            .stop = [&] { return order.size() == 4; }});
  CHECK(order.size() == 4);
}

TEST_CASE("util::join: the items with the separator between them, from any range of strings", "[shared]") {
  CHECK(util::join(std::vector<std::string>{}, ", ").empty());
  CHECK(util::join(std::vector<std::string>{"a"}, ", ") == "a");
  CHECK(util::join(std::vector<std::string>{"a", "b", "c"}, ", ") == "a, b, c");
  CHECK(util::join(std::set<std::string>{"z", "y"}, " | ") == "y | z");
  // As the loops it replaced: no separator before the first non-empty text.
  CHECK(util::join(std::vector<std::string>{"", "a", "b"}, ", ") == "a, b");
}

TEST_CASE("rms_log_error counts every row: a volume missed by 80 % shows, where the median hides it", "[model][selection]") {
  CHECK(model::rms_log_error({1, 2, 4}, {1, 2, 4}) == 0.0);
  // Over and under by the same factor weigh alike.
  CHECK(model::rms_log_error({2, 0.5}, {1, 1}) == Approx(std::log(2.0)).epsilon(1e-12));
  std::vector<double> predicted(10, 1.0), measured(10, 1.0);
  predicted[3] = 1.8;
  CHECK(model::median_relative_error(predicted, measured) == 0.0);
  CHECK(model::rms_log_error(predicted, measured) == Approx(std::sqrt(std::log(1.8) * std::log(1.8) / 10)).epsilon(1e-12));
  // A row without a positive prediction is infinitely wrong, as for the median: a feature set cannot look
  // good by predicting fewer rows.
  CHECK(std::isinf(model::rms_log_error({1, NAN}, {1, 1})));
  CHECK(std::isinf(model::rms_log_error({1, 0}, {1, 1})));
  CHECK(std::isinf(model::rms_log_error({1, -2}, {1, 1})));
  CHECK(std::isinf(model::rms_log_error({}, {})));
}
