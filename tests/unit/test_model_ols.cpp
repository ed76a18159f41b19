// OLS diagnostics on awkward designs, and the leave-one-out shortcuts against brute-force refits.
#include <catch2/catch.hpp>
#include <numeric>
#include <random>

#include "model/ols.hpp"
#include "model_support.hpp"

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using volperf::model::fit_ols;
using volperf::model::OlsOptions;
using volperf::test::digits;

namespace {

MatrixXd random_matrix(Index rows, Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  MatrixXd m(rows, cols);
  for (Index i = 0; i < rows; ++i)
    for (Index j = 0; j < cols; ++j) m(i, j) = normal(rng);
  return m;
}

bool any_warning(const volperf::model::OlsFit& f, const std::string& a, const std::string& b = "") {
  for (const auto& w : f.warnings)
    if (w.find(a) != std::string::npos && (b.empty() || w.find(b) != std::string::npos)) return true;
  return false;
}

// Brute force: refit without the rows of each group in turn and predict them.
VectorXd brute_force_group_loo(const MatrixXd& x, const VectorXd& y, const std::vector<int>& groups,
                               const OlsOptions& o) {
  VectorXd out(x.rows());
  std::vector<int> ids(groups);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (int id : ids) {
    std::vector<Index> keep;
    for (Index i = 0; i < x.rows(); ++i)
      if (groups[std::size_t(i)] != id) keep.push_back(i);
    MatrixXd xs(Index(keep.size()), x.cols());
    VectorXd ys(Index(keep.size()));
    OlsOptions os = o;
    os.absorb.clear();
    for (std::size_t k = 0; k < keep.size(); ++k) {
      xs.row(Index(k)) = x.row(keep[k]);
      ys[Index(k)] = y[keep[k]];
      if (!o.absorb.empty()) os.absorb.push_back(o.absorb[std::size_t(keep[k])]);
    }
    const auto fit = fit_ols(xs, ys, std::vector<std::string>(std::size_t(x.cols()), "c"), os);
    for (Index i = 0; i < x.rows(); ++i)
      if (groups[std::size_t(i)] == id) out[i] = fit.predict(x.row(i), o.absorb.empty() ? -1 : o.absorb[std::size_t(i)]);
  }
  return out;
}

}  // namespace

TEST_CASE("a duplicated column is named, aliased and reported as rank deficiency", "[model]") {
  MatrixXd x = random_matrix(30, 3, 1);
  x.col(2) = x.col(0);
  const VectorXd y = 1.0 + 2.0 * x.col(0).array() - x.col(1).array();
  const auto fit = fit_ols(x, y, {"bw", "cores", "bw_copy"});
  CHECK(fit.rank == 3);
  CHECK(any_warning(fit, "'bw_copy' duplicates column 'bw'"));
  CHECK(any_warning(fit, "rank 3 of 4"));
  CHECK(fit.aliased[3]);
  CHECK(fit.coefficients[3] == 0);
  CHECK(std::isnan(fit.std_errors[3]));
  CHECK(fit.coefficients[1] == Approx(2.0).epsilon(1e-12));  // the kept copy carries the whole effect
  CHECK(fit.condition_number > 1e14);
}

TEST_CASE("a constant column is named when an intercept is fitted, and is fine without one", "[model]") {
  MatrixXd x = random_matrix(20, 2, 2);
  x.col(1).setConstant(4.0);
  const VectorXd y = 3.0 + x.col(0).array();
  const auto fit = fit_ols(x, y, {"a", "const"});
  CHECK(any_warning(fit, "'const' is constant"));
  CHECK(fit.rank == 2);
  CHECK(fit.predict(x.row(0)) == Approx(y[0]).epsilon(1e-12));
  const auto no_intercept = fit_ols(x, y, {"a", "const"}, {.intercept = false, .absorb = {}});
  CHECK(no_intercept.rank == 2);
  CHECK(no_intercept.warnings.empty());
  CHECK(no_intercept.coefficients[1] == Approx(0.75).epsilon(1e-12));  // 4 * 0.75 = the intercept 3
}

TEST_CASE("nearly collinear columns keep full rank but are named with the digits at risk", "[model]") {
  MatrixXd x = random_matrix(40, 3, 3);
  x.col(1) = x.col(0) + 1e-10 * random_matrix(40, 1, 4);
  const VectorXd y = x.col(0) + x.col(2) + 0.01 * random_matrix(40, 1, 5);
  const auto fit = fit_ols(x, y, {"a", "a_almost", "b"});
  CHECK(fit.rank == 4);
  CHECK(fit.condition_number > 1e8);
  CHECK(any_warning(fit, "nearly collinear", "'a', 'a_almost'"));
  CHECK_FALSE(any_warning(fit, "'b'"));
}

TEST_CASE("bandwidth in bytes/s beside log cores: scaling keeps the design well conditioned", "[model]") {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> bandwidth_gbs(100, 1000), cores(500, 10000);
  const Index n = 50;
  MatrixXd gbs(n, 2), bytes(n, 2);
  VectorXd y(n);
  for (Index i = 0; i < n; ++i) {
    gbs(i, 0) = bandwidth_gbs(rng);
    gbs(i, 1) = std::log(cores(rng));
    bytes(i, 0) = gbs(i, 0) * 1e9;
    bytes(i, 1) = gbs(i, 1);
    y[i] = 50 - 0.03 * gbs(i, 0) - 2.0 * gbs(i, 1) + std::sin(double(i));
  }
  const auto in_gbs = fit_ols(gbs, y, {"bw", "log_cores"});
  const auto in_bytes = fit_ols(bytes, y, {"bw", "log_cores"});
  CHECK(in_bytes.condition_number < 100);
  CHECK(in_bytes.warnings.empty());
  CHECK(digits(in_bytes.coefficients[1] * 1e9, in_gbs.coefficients[1]) >= 12);
  CHECK(digits(in_bytes.std_errors[1] * 1e9, in_gbs.std_errors[1]) >= 12);
  CHECK(digits(in_bytes.coefficients[2], in_gbs.coefficients[2]) >= 12);
  CHECK(digits(in_bytes.r_squared, in_gbs.r_squared) >= 12);
}

TEST_CASE("n = p interpolates exactly and says the standard errors are undefined", "[model]") {
  const MatrixXd x = random_matrix(4, 3, 7);
  const VectorXd y = random_matrix(4, 1, 8);
  const auto fit = fit_ols(x, y, {"a", "b", "c"});
  CHECK(fit.rank == 4);
  CHECK(fit.df_residual == 0);
  CHECK(std::isnan(fit.residual_sd));
  CHECK(std::isnan(fit.std_errors[0]));
  CHECK(any_warning(fit, "no residual degrees of freedom"));
  for (Index i = 0; i < 4; ++i) CHECK(fit.predict(x.row(i)) == Approx(y[i]).margin(1e-12));
  CHECK_THROWS_AS(fit_ols(x.topRows(3), y.head(3), {"a", "b", "c"}), std::invalid_argument);
}

TEST_CASE("absorbed group effects equal explicit dummy columns", "[model]") {
  const Index groups = 6, per = 7, n = groups * per;
  const MatrixXd x = random_matrix(n, 2, 9);
  const VectorXd noise = random_matrix(n, 1, 10);
  std::vector<int> id(static_cast<std::size_t>(n));
  MatrixXd dummies = MatrixXd::Zero(n, 2 + groups);
  VectorXd y(n);
  for (Index i = 0; i < n; ++i) {
    id[std::size_t(i)] = int(i % groups);
    dummies.block(i, 0, 1, 2) = x.row(i);
    dummies(i, 2 + i % groups) = 1;
    y[i] = 0.5 * double(i % groups) + x(i, 0) - 3 * x(i, 1) + 0.1 * noise[i];
  }
  const auto absorbed = fit_ols(x, y, {"a", "b"}, {.intercept = true, .absorb = id});
  std::vector<std::string> names = {"a", "b"};
  for (Index g = 0; g < groups; ++g) names.push_back("g" + std::to_string(g));
  const auto explicit_fit = fit_ols(dummies, y, names, {.intercept = false, .absorb = {}});
  for (int j = 0; j < 2; ++j) {
    CHECK(digits(absorbed.coefficients[j], explicit_fit.coefficients[j]) >= 11);
    CHECK(digits(absorbed.std_errors[j], explicit_fit.std_errors[j]) >= 11);
  }
  for (Index g = 0; g < groups; ++g) CHECK(digits(absorbed.group_effects[g], explicit_fit.coefficients[2 + g]) >= 11);
  CHECK(digits(absorbed.residual_sd, explicit_fit.residual_sd) >= 11);
  for (Index i = 0; i < n; ++i) CHECK(absorbed.leverage[i] == Approx(explicit_fit.leverage[i]).epsilon(1e-10));
}

TEST_CASE("hat-matrix leave-one-out equals brute-force refits", "[model]") {
  const Index n = 25;
  MatrixXd x = random_matrix(n, 3, 11);
  x(0, 2) = 40;  // a high-leverage row
  const VectorXd y = x * VectorXd::LinSpaced(3, 1, 3) + random_matrix(n, 1, 12);
  std::vector<int> each(static_cast<std::size_t>(n));
  std::iota(each.begin(), each.end(), 0);
  const VectorXd fast = volperf::model::loo_predictions(x, y);
  const VectorXd slow = brute_force_group_loo(x, y, each, {});
  for (Index i = 0; i < n; ++i) CHECK(fast[i] == Approx(slow[i]).epsilon(1e-10));
  CHECK((fast - y).norm() > 0);  // a leave-one-out prediction is not the fitted value
}

TEST_CASE("leave-one-out refits where a row alone pins a coefficient (h = 1)", "[model]") {
  MatrixXd x = random_matrix(12, 2, 13);
  x.col(1).setZero();
  x(5, 1) = 1;  // only row 5 informs column 1
  const VectorXd y = random_matrix(12, 1, 14);
  std::vector<int> each(12);
  std::iota(each.begin(), each.end(), 0);
  const VectorXd fast = volperf::model::loo_predictions(x, y);
  const VectorXd slow = brute_force_group_loo(x, y, each, {});
  for (Index i = 0; i < 12; ++i) CHECK(fast[i] == Approx(slow[i]).epsilon(1e-10));
}

TEST_CASE("leave-one-group-out shortcut equals brute force, plain and with absorbed effects", "[model]") {
  const Index devices = 9, workloads = 8, n = devices * workloads;
  const MatrixXd device_features = random_matrix(devices, 2, 15);
  const VectorXd noise = random_matrix(n, 1, 16);
  MatrixXd x(n, 2);
  VectorXd y(n);
  std::vector<int> device(static_cast<std::size_t>(n)), workload(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const Index d = i / workloads, w = i % workloads;
    device[std::size_t(i)] = int(d);
    workload[std::size_t(i)] = int(w);
    x.row(i) = device_features.row(d);
    y[i] = double(w) + device_features(d, 0) - 0.5 * device_features(d, 1) + 0.2 * noise[i];
  }
  SECTION("plain intercept") {
    const VectorXd fast = volperf::model::group_loo_predictions(x, y, device);
    const VectorXd slow = brute_force_group_loo(x, y, device, {});
    for (Index i = 0; i < n; ++i) CHECK(fast[i] == Approx(slow[i]).epsilon(1e-10));
  }
  SECTION("workload effects absorbed, one GPU out") {
    const OlsOptions o{.intercept = true, .absorb = workload};
    const VectorXd fast = volperf::model::group_loo_predictions(x, y, device, o);
    const VectorXd slow = brute_force_group_loo(x, y, device, o);
    for (Index i = 0; i < n; ++i) CHECK(fast[i] == Approx(slow[i]).epsilon(1e-10));
  }
  SECTION("family effects absorbed (two workloads each), one workload out: the block path") {
    std::vector<int> family(workload.size());
    for (std::size_t i = 0; i < family.size(); ++i) family[i] = workload[i] / 2;
    const OlsOptions o{.intercept = true, .absorb = family};
    const VectorXd fast = volperf::model::group_loo_predictions(x, y, workload, o);
    const VectorXd slow = brute_force_group_loo(x, y, workload, o);
    for (Index i = 0; i < n; ++i) CHECK(fast[i] == Approx(slow[i]).epsilon(1e-10));
  }
  SECTION("workload effects absorbed, one workload out has no prediction") {
    const VectorXd fast = volperf::model::group_loo_predictions(x, y, workload, {.intercept = true, .absorb = workload});
    for (Index i = 0; i < n; ++i) CHECK(std::isnan(fast[i]));
  }
}
