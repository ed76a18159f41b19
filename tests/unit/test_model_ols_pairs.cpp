// Leaving two groups out of one fit (PairLoo) against refitting without both groups from scratch:
// plain and absorbed-effect fits, balanced and unbalanced groups, effects that leave with the pair, and
// the pairs it must refuse (a column only the pair has).
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <random>

#include "model/ols.hpp"
#include "model/ols_detail.hpp"
#include "model/ols_pairs.hpp"

using namespace volperf::model;
using Eigen::Index;

namespace {

struct Data {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::vector<int> fold;  // group of each row (a device)
  OlsOptions options;     // absorbed effects (a workload) when absorbing
};

// groups x effects rows (some left out when unbalanced), 3 columns on scales 1e-3..1e3 plus noise.
Data make(int groups, int effects, bool absorbing, bool unbalanced, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  Data d;
  std::vector<double> rows;
  std::vector<double> xs;
  for (int g = 0; g < groups; ++g)
    for (int w = 0; w < effects; ++w) {
      if (unbalanced && (g * 7 + w * 3) % 5 == 0) continue;
      const double a = 1e-3 * (1 + g), b = 1e3 * std::sin(0.7 * g + w), c = std::cos(1.3 * w) * (g % 3);
      xs.insert(xs.end(), {a, b, c});
      rows.push_back(2 + 50 * a + 1e-3 * b - 0.5 * c + 0.1 * w + noise(rng));
      d.fold.push_back(g);
      if (absorbing) d.options.absorb.push_back(w);
    }
  d.x = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(xs.data(), Index(rows.size()), 3);
  d.y = Eigen::Map<Eigen::VectorXd>(rows.data(), Index(rows.size()));
  return d;
}

// The fit without groups a and b, predicting b's rows (NaN where b's effect has no row left).
std::vector<double> refit(const Data& d, int a, int b) {
  std::vector<int> groups;
  std::vector<Index> keep, predict;
  for (Index i = 0; i < d.x.rows(); ++i) {
    if (d.fold[std::size_t(i)] == a) continue;
    keep.push_back(i);
    groups.push_back(d.fold[std::size_t(i)] == b ? 0 : -1);
  }
  Eigen::MatrixXd x(Index(keep.size()), d.x.cols());
  Eigen::VectorXd y(Index(keep.size()));
  OlsOptions o = d.options;
  o.absorb.clear();
  for (std::size_t k = 0; k < keep.size(); ++k) {
    x.row(Index(k)) = d.x.row(keep[k]);
    y[Index(k)] = d.y[keep[k]];
    if (!d.options.absorb.empty()) o.absorb.push_back(d.options.absorb[std::size_t(keep[k])]);
  }
  const Eigen::VectorXd p = group_refit_predictions(x, y, groups, o);
  std::vector<double> out;
  for (std::size_t k = 0; k < keep.size(); ++k)
    if (groups[k] == 0) out.push_back(p[Index(k)]);
  return out;
}

void compare_all_pairs(const Data& d) {
  const PairLoo loo(d.x, d.y, d.fold, d.options);
  int compared = 0, missing = 0;
  for (int a : loo.groups()) {
    // All inner groups of one outer group at once (the path a complete design takes) ...
    Eigen::VectorXd all = Eigen::VectorXd::Constant(d.x.rows(), -1e300);
    REQUIRE(loo.predict_all(a, all));
    for (int b : loo.groups()) {
      if (a == b) continue;
      // ... and pair by pair.
      Eigen::VectorXd p = Eigen::VectorXd::Constant(d.x.rows(), -1e300);
      REQUIRE(loo.predict(a, b, p));
      const std::vector<double> expected = refit(d, a, b);
      std::size_t k = 0;
      for (Index i = 0; i < d.x.rows(); ++i) {
        if (d.fold[std::size_t(i)] != b) continue;
        INFO("pair " << a << " " << b << " row " << i);
        REQUIRE(k < expected.size());
        if (std::isnan(expected[k])) {
          CHECK(std::isnan(p[i]));
          CHECK(std::isnan(all[i]));
          ++missing;
        } else {
          CHECK(p[i] == Approx(expected[k]).epsilon(1e-10));
          CHECK(all[i] == Approx(expected[k]).epsilon(1e-10));
        }
        ++k, ++compared;
      }
    }
  }
  CHECK(compared > 0);
  (void)missing;
}

}  // namespace

TEST_CASE("leaving two groups out of one fit equals refitting without them", "[model][ols]") {
  SECTION("plain fit with an intercept") { compare_all_pairs(make(7, 4, false, false, 1)); }
  SECTION("plain fit, unbalanced groups") { compare_all_pairs(make(7, 4, false, true, 2)); }
  SECTION("absorbed effects") { compare_all_pairs(make(7, 4, true, false, 3)); }
  SECTION("absorbed effects, unbalanced") { compare_all_pairs(make(8, 5, true, true, 4)); }
  // Complete designs take the batched pair systems (four at a time, some lanes idle); one row per
  // group the 2 x 2 ones.
  SECTION("absorbed effects, many groups") { compare_all_pairs(make(14, 3, true, false, 7)); }
  SECTION("one row per group") { compare_all_pairs(make(12, 1, false, false, 8)); }
  SECTION("one row per group at a rank beyond the old bound of the wider systems") {
    // As loglog-unseen-gpu with a 50-level architecture term: 2 x 2 systems at any rank, no refits.
    Data base = make(144, 1, false, false, 11);
    const int levels = 36;  // four rows each: no pair takes a level's last row
    Data d = base;
    d.x.resize(base.x.rows(), 3 + levels - 1);
    d.x.setZero();
    d.x.leftCols(3) = base.x;
    for (Index i = 0; i < d.x.rows(); ++i) {
      const int level = int(i % levels);
      if (level > 0) d.x(i, 3 + level - 1) = 1;
      d.y[i] += 0.2 * std::sin(3.0 * level);
    }
    // Rank 38: beyond the 32 the wider systems once allowed (and which refused one-row groups too).
    REQUIRE(PairLoo(d.x, d.y, d.fold).rank() > 32);
    compare_all_pairs(d);
  }
  SECTION("absorbed effects and only a column they absorb (rank 0)") {
    // As a constant 'gpu' term on GPU-only data: the effect means are the whole fit.
    Data d = make(9, 4, true, false, 9);
    d.x = d.x.col(0).unaryExpr([](double) { return 2.0; }).eval();
    compare_all_pairs(d);
  }
  SECTION("absorbed effects, a constant and a repeated column (rank below the width)") {
    // As pooled-loglog-bw's gpu, gpu*log_bw and log_bw on GPU-only data.
    Data d = make(9, 4, true, false, 10);
    const Eigen::VectorXd a = d.x.col(0);
    d.x.col(1) = a;
    d.x.col(2).setConstant(1.0);
    compare_all_pairs(d);
  }
}

// The batched solve of the complete-design path against the one-system solve the other paths use:
// the same bits and the same refusals, for every rank up to 12 (the unrolled ranks and the general
// one), systems near the identity (no inverse needed for the condition bound) and far from it.
TEST_CASE("pair systems solved four at a time equal one at a time, bit for bit", "[model][ols]") {
  using volperf::model::detail::solve_spd;
  using volperf::model::detail::solve_spd_lanes;
  constexpr int lanes = volperf::model::detail::spd_lanes;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int refused = 0, solved = 0;
  for (int r = 1; r <= 12; ++r)
    for (int trial = 0; trial < 12; ++trial) {
      std::vector<double> m(std::size_t(r * r * lanes)), v(std::size_t(r * lanes)), z(std::size_t(r * lanes));
      std::vector<Eigen::MatrixXd> single(lanes);
      std::vector<Eigen::VectorXd> rhs(lanes);
      for (int q = 0; q < lanes; ++q) {
        const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(r, r, [&] { return u(rng); });
        Eigen::MatrixXd k = a * a.transpose();
        // K's largest eigenvalue: small (trace below 1/2), large, 1 (singular) or above 1 (not PD).
        const double top = std::array<double, 4>{0.02, 0.9, 1.0, 1.3}[std::size_t((trial + q) % 4)];
        k *= top / Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k).eigenvalues().maxCoeff();
        single[std::size_t(q)] = Eigen::MatrixXd::Identity(r, r) - k;
        rhs[std::size_t(q)] = Eigen::VectorXd::NullaryExpr(r, [&] { return u(rng); });
        for (int i = 0; i < r * r; ++i) m[std::size_t(i * lanes + q)] = single[std::size_t(q)].data()[i];
        for (int i = 0; i < r; ++i) v[std::size_t(i * lanes + q)] = rhs[std::size_t(q)][i];
      }
      bool ok[lanes];
      solve_spd_lanes(r, m.data(), v.data(), z.data(), ok);
      for (int q = 0; q < lanes; ++q) {
        Eigen::VectorXd one(r);
        const bool single_ok = solve_spd(r, single[std::size_t(q)].data(), rhs[std::size_t(q)].data(), one.data());
        INFO("rank " << r << " trial " << trial << " lane " << q);
        REQUIRE(ok[q] == single_ok);
        refused += !single_ok;
        if (!single_ok) continue;
        ++solved;
        for (int i = 0; i < r; ++i) CHECK(z[std::size_t(i * lanes + q)] == one[i]);
        const Eigen::VectorXd residual = single[std::size_t(q)] * one - rhs[std::size_t(q)];
        CHECK(residual.norm() < 1e-9 * (1 + one.norm()));
      }
    }
  CHECK(refused > 0);  // the comparison covers refusals too
  CHECK(solved > 100);
}

TEST_CASE("an absorbed effect that leaves with the pair predicts nothing, the others are refits", "[model][ols]") {
  Data d = make(6, 3, true, false, 5);
  // A fourth effect measured on groups 1 and 2 only: leaving out 1 and 2 leaves it no row.
  for (int g : {1, 2}) {
    d.x.conservativeResize(d.x.rows() + 1, Eigen::NoChange);
    d.y.conservativeResize(d.y.rows() + 1);
    d.x.row(d.x.rows() - 1) << 1e-3 * (1 + g), 5.0 * g, 0.25;
    d.y[d.y.rows() - 1] = 3.0 + g;
    d.fold.push_back(g);
    d.options.absorb.push_back(3);
  }
  compare_all_pairs(d);
  const PairLoo loo(d.x, d.y, d.fold, d.options);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(d.x.rows());
  REQUIRE(loo.predict(1, 2, p));
  CHECK(std::isnan(p[d.x.rows() - 1]));
  CHECK(std::isfinite(p[6]));  // group 2 on the first effect
}

TEST_CASE("a pair that alone pins a coefficient down is refused", "[model][ols]") {
  Data d = make(6, 3, false, false, 6);
  // A column that is non-zero on groups 4 and 5 only: without both it is unidentified.
  d.x.conservativeResize(Eigen::NoChange, 4);
  for (Index i = 0; i < d.x.rows(); ++i) d.x(i, 3) = d.fold[std::size_t(i)] >= 4 ? 1.0 + 0.1 * double(i % 3) : 0.0;
  const PairLoo loo(d.x, d.y, d.fold, d.options);
  Eigen::VectorXd p = Eigen::VectorXd::Constant(d.x.rows(), 7.0);
  CHECK_FALSE(loo.predict(4, 5, p));
  CHECK(p[0] == 7.0);  // nothing written
  CHECK(loo.predict(0, 5, p));
  CHECK_FALSE(loo.predict(3, 3, p));
  CHECK_FALSE(loo.predict(3, 99, p));
}
