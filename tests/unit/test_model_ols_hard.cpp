// Harder least-squares cases with exactly known answers (see tests/data/nist/README.md).
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <catch2/catch.hpp>
#include <cstdio>

#include "core/csv.hpp"
#include "model/ols.hpp"
#include "model_support.hpp"

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using volperf::model::fit_ols;
using volperf::test::digits;

namespace {

std::vector<std::string> power_names(int degree) {
  std::vector<std::string> names;
  for (int j = 1; j <= degree; ++j) names.push_back("x" + std::to_string(j));
  return names;
}

long long binomial(int n, int k) {
  long long r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Standard errors recomputed in long double (64-bit mantissa) on the same scaled design: an
// independent reference with ~3 more digits than the code under test.
VectorXd long_double_std_errors(const MatrixXd& x, const VectorXd& y) {
  using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorL = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  const Index n = x.rows(), p = x.cols() + 1;
  MatrixL d(n, p);
  d.col(0).setOnes();
  d.rightCols(p - 1) = x.cast<long double>();
  VectorL scale = d.colwise().norm().transpose();
  for (Index j = 0; j < p; ++j) d.col(j) /= scale[j];
  Eigen::ColPivHouseholderQR<MatrixL> qr(d);
  const VectorL beta = qr.solve(VectorL(y.cast<long double>()));
  const long double s2 = (VectorL(y.cast<long double>()) - d * beta).squaredNorm() / (long double)(n - p);
  const MatrixL r = qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  const MatrixL rinv = r.template triangularView<Eigen::Upper>().solve(MatrixL::Identity(p, p));
  VectorXd se(p);
  for (Index i = 0; i < p; ++i) {
    const Index j = qr.colsPermutation().indices()[i];
    se[j] = double(std::sqrt(s2) * rinv.row(i).norm() / scale[j]);
  }
  return se;
}

}  // namespace

TEST_CASE("OLS recovers NIST Wampler2's certified coefficients exactly", "[model]") {
  // NIST defines Wampler2 as y = sum_j 10^-j x^j, x = 0..20; each y is an exact 5-decimal number.
  const int n = 21;
  MatrixXd x(n, 5);
  VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    long long numerator = 0, power = 1;  // y * 10^5 as an integer
    for (int j = 0; j <= 5; ++j) {
      long long tens = 1;
      for (int t = 0; t < 5 - j; ++t) tens *= 10;
      numerator += tens * power;
      if (j < 5) x(i, j) = double(power * i);
      power *= i;
    }
    char text[64];
    std::snprintf(text, sizeof text, "%lld.%05lld", numerator / 100000, numerator % 100000);
    y[i] = *volperf::csv::parse_double(text);
  }
  const auto fit = fit_ols(x, y, power_names(5));
  const double certified[] = {1.0, 0.1, 0.01, 0.001, 0.0001, 0.00001};
  for (int j = 0; j < 6; ++j) {
    INFO("coefficient " << j << " = " << fit.coefficients[j]);
    CHECK(digits(fit.coefficients[j], certified[j]) >= 8);
    CHECK(digits(fit.std_errors[j], 0.0) >= 8);
  }
  CHECK(digits(fit.residual_sd, 0.0) >= 8);
  CHECK(digits(fit.r_squared, 1.0) >= 8);
}

TEST_CASE("OLS keeps 7 digits on a Filip-like degree-10 polynomial with an exact solution", "[model]") {
  // Filip's design (x in [-9, -3], powers 1..10) and its kind of answer: large alternating
  // coefficients that cancel to a small signal. P(x) = prod (x - a_m) with roots a_m = q_m / 4 inside the
  // interval has exactly representable coefficients; y = P(x) + r / 128 with r orthogonal to every
  // polynomial of degree <= 10 (sums of 11th-order differences), so the exact fit is P, residual r / 128.
  const int degree = 10, n = 25;
  const long long quarter_roots[degree] = {-35, -33, -30, -27, -25, -22, -19, -17, -15, -13};
  std::vector<__int128> t_coefficients(degree + 1, 0);  // prod (t - q_m) in t = 4x
  t_coefficients[0] = 1;
  for (long long q : quarter_roots) {
    std::vector<__int128> next(degree + 1, 0);
    for (int j = 0; j < degree; ++j) {
      next[j + 1] += t_coefficients[j];
      next[j] -= q * t_coefficients[j];
    }
    t_coefficients = next;
  }
  double certified[degree + 1];
  for (int j = 0; j <= degree; ++j) {
    REQUIRE((t_coefficients[j] < 0 ? -t_coefficients[j] : t_coefficients[j]) < (__int128(1) << 53));
    certified[j] = std::ldexp(double(t_coefficients[j]), -2 * (degree - j));  // exact
  }
  std::vector<long long> r(n, 0);
  for (int start : {0, 6, 13})
    for (int i = 0; i <= 11; ++i) r[start + i] += (i % 2 ? -1 : 1) * binomial(11, i);
  const double s = 1.0 / 128;  // residual about 2e-3 of the signal, as in Filip
  MatrixXd x(n, degree);
  VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const long long k = -36 + i;  // x = k / 4
    __int128 product = 1, power = 1;
    for (long long q : quarter_roots) product *= k - q;
    for (int j = 1; j <= degree; ++j) {
      power *= k;
      REQUIRE(power < (__int128(1) << 53));
      x(i, j - 1) = std::ldexp(double(power), -2 * j);
    }
    // product / 4^10 + r s is exact: both fit in 53 bits at the same binary scale.
    REQUIRE((product < 0 ? -product : product) < (__int128(1) << 40));
    y[i] = std::ldexp(double(product), -2 * degree) + s * double(r[i]);
  }
  const auto fit = fit_ols(x, y, power_names(degree));
  INFO("condition number of the scaled design " << fit.condition_number);
  REQUIRE(fit.rank == degree + 1);
  for (int j = 0; j <= degree; ++j) {
    INFO("coefficient " << j << " = " << fit.coefficients[j]);
    CHECK(digits(fit.coefficients[j], certified[j]) >= 7);
  }
  long double rss = 0, mean = 0, tss = 0;
  for (int i = 0; i < n; ++i) {
    rss += (long double)(s * double(r[i])) * (s * double(r[i]));
    mean += y[i];
  }
  mean /= n;
  for (int i = 0; i < n; ++i) tss += (y[i] - mean) * (y[i] - mean);
  CHECK(digits(fit.residual_sd, double(std::sqrt(rss / (n - degree - 1)))) >= 7);
  CHECK(digits(fit.r_squared, double(1 - rss / tss)) >= 7);
  const VectorXd reference = long_double_std_errors(x, y);
  for (int j = 0; j <= degree; ++j) {
    INFO("std error " << j << " = " << fit.std_errors[j] << " vs " << reference[j]);
    CHECK(digits(fit.std_errors[j], reference[j]) >= 7);
  }
  CHECK_FALSE(fit.warnings.empty());  // such a design deserves a conditioning warning

  // Guards the guard: the normal equations on the same data miss the target, so the check can fail.
  MatrixXd d(n, degree + 1);
  d.col(0).setOnes();
  d.rightCols(degree) = x;
  const VectorXd naive = (d.transpose() * d).ldlt().solve(d.transpose() * y);
  double worst = 15;
  for (int j = 0; j <= degree; ++j) worst = std::min(worst, digits(naive[j], certified[j]));
  CHECK(worst < 7);
}
