#include "model/ols.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace detail {

namespace {
// A power of two near the column norm: scaling by it is exact, so it changes conditioning, not data.
double power_of_two_scale(const VectorXd& column) {
  const double norm = column.stableNorm();  // norm() squares: a column of 1e200 overflowed to inf, unscaled
  if (norm == 0 || !std::isfinite(norm)) return 1.0;
  int exponent = 0;
  std::frexp(norm, &exponent);
  return std::ldexp(1.0, exponent);
}
}  // namespace

Problem prepare(const MatrixXd& x, const VectorXd& y, const OlsOptions& o) {
  const Index n = x.rows(), k = x.cols();
  if (y.size() != n) throw std::invalid_argument("target and design have different row counts");
  if (!o.absorb.empty() && Index(o.absorb.size()) != n)
    throw std::invalid_argument("absorbed group ids and design have different row counts");
  Problem p;
  p.absorbing = !o.absorb.empty();
  p.intercept = o.intercept && !p.absorbing;
  const Index offset = p.intercept ? 1 : 0;
  MatrixXd d(n, k + offset);
  if (p.intercept) d.col(0).setOnes();
  d.rightCols(k) = x;
  VectorXd t = y;
  if (p.absorbing) {
    int groups = 0;
    for (int g : o.absorb) {
      if (g < 0) throw std::invalid_argument("absorbed group ids must be non-negative");
      groups = std::max(groups, g + 1);
    }
    p.group = o.absorb;
    p.group_rows.assign(groups, 0);
    std::vector<long double> sum_y(groups, 0.0L);
    std::vector<std::vector<long double>> sum_x(groups, std::vector<long double>(k, 0.0L));
    for (Index i = 0; i < n; ++i) {
      const int g = p.group[i];
      ++p.group_rows[g];
      sum_y[g] += y[i];
      for (Index j = 0; j < k; ++j) sum_x[g][j] += x(i, j);
    }
    p.group_mean_y = VectorXd::Constant(groups, std::numeric_limits<double>::quiet_NaN());
    p.group_mean_x = MatrixXd::Constant(groups, k, std::numeric_limits<double>::quiet_NaN());
    for (int g = 0; g < groups; ++g) {
      if (!p.group_rows[g]) continue;
      p.group_mean_y[g] = double(sum_y[g] / p.group_rows[g]);
      for (Index j = 0; j < k; ++j) p.group_mean_x(g, j) = double(sum_x[g][j] / p.group_rows[g]);
    }
    for (Index i = 0; i < n; ++i) {
      t[i] -= p.group_mean_y[p.group[i]];
      d.row(i) -= p.group_mean_x.row(p.group[i]);
    }
  }
  if (d.cols() == 0) throw std::invalid_argument("no columns to fit (absorbed effects need at least one column)");
  p.scale.resize(d.cols());
  for (Index j = 0; j < d.cols(); ++j) {
    p.scale[j] = power_of_two_scale(d.col(j));
    // The intercept at norm 1..2, every other column at 0.5..1: the pivoting QR takes it first, so a
    // column collinear with it (a constant) is the one dropped, as the warnings say, not the intercept.
    if (j == 0 && p.intercept) p.scale[j] /= 2;
    d.col(j) /= p.scale[j];
  }
  p.design = std::move(d);
  p.target = std::move(t);
  return p;
}

VectorXd Solution::coefficients_for(const VectorXd& rhs) const {
  const Index r = rank;
  VectorXd c = rhs;
  c.applyOnTheLeft(qr.householderQ().adjoint());
  VectorXd z = qr.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(c.head(r));
  VectorXd beta = VectorXd::Zero(qr.cols());
  for (Index i = 0; i < r; ++i) beta[qr.colsPermutation().indices()[i]] = z[i];
  return beta;
}

namespace {

// Residuals of the augmented system [I D; D^T 0][r; b] = [t; 0], accumulated in long double: the
// cancellation in t - r - D b and D^T r is where double loses the digits.
void augmented_residuals(const Problem& p, const VectorXd& r, const VectorXd& beta, VectorXd& f, VectorXd& g) {
  const Index n = p.design.rows(), k = p.design.cols();
  std::vector<long double> gl(std::size_t(k), 0.0L);
  for (Index i = 0; i < n; ++i) {
    long double acc = (long double)p.target[i] - r[i];
    for (Index j = 0; j < k; ++j) {
      acc -= (long double)p.design(i, j) * beta[j];
      gl[std::size_t(j)] -= (long double)p.design(i, j) * r[i];
    }
    f[i] = double(acc);
  }
  for (Index j = 0; j < k; ++j) g[j] = double(gl[std::size_t(j)]);
}

}  // namespace

Solution solve(const Problem& p) {
  Solution s;
  s.qr.compute(p.design);
  s.rank = s.qr.rank();
  s.beta = s.coefficients_for(p.target);
  // Bjorck's iterative refinement of the augmented system: without it the solution of a design with
  // condition number c and a sizeable residual carries errors of order c^2 * eps, with it about c * eps.
  const Index n = p.design.rows(), r = s.rank;
  const auto& indices = s.qr.colsPermutation().indices();
  const auto r11 = s.qr.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>();
  s.residual = p.target - p.design * s.beta;
  VectorXd f(n), g(p.design.cols());
  for (int step = 0; step < 3; ++step) {
    augmented_residuals(p, s.residual, s.beta, f, g);
    VectorXd g_kept(r);
    for (Index i = 0; i < r; ++i) g_kept[i] = g[indices[i]];
    const VectorXd h = r11.transpose().solve(g_kept);
    VectorXd d = f;
    d.applyOnTheLeft(s.qr.householderQ().adjoint());
    const VectorXd delta_kept = r11.solve(VectorXd(d.head(r) - h));
    d.head(r) = h;
    d.applyOnTheLeft(s.qr.householderQ());
    s.residual += d;
    double change = 0;
    for (Index i = 0; i < r; ++i) {
      s.beta[indices[i]] += delta_kept[i];
      change = std::max(change, std::fabs(delta_kept[i]) / std::max(std::fabs(s.beta[indices[i]]), 1e-300));
    }
    if (change < 1e-15) break;
  }
  return s;
}

MatrixXd thin_q(const Solution& s) {
  MatrixXd q = MatrixXd::Identity(s.qr.rows(), s.rank);
  q.applyOnTheLeft(s.qr.householderQ());
  return q;
}

}  // namespace detail

double OlsFit::predict(const Eigen::Ref<const Eigen::RowVectorXd>& x, int group) const {
  const bool has_intercept = Index(names.size()) == x.size() + 1;
  double value = has_intercept ? coefficients[0] : 0.0;
  value += x.dot(coefficients.tail(x.size()));
  if (group_effects.size()) {
    if (group < 0 || group >= group_effects.size()) return std::numeric_limits<double>::quiet_NaN();
    value += group_effects[group];
  }
  return value;
}

OlsFit fit_ols(const MatrixXd& x, const VectorXd& y, std::vector<std::string> names, const OlsOptions& o) {
  if (Index(names.size()) != x.cols()) throw std::invalid_argument("one name per column is required");
  if (!x.allFinite() || !y.allFinite()) throw std::invalid_argument("the data contain NaN or Inf");
  const detail::Problem p = detail::prepare(x, y, o);
  const Index n = x.rows(), cols = p.design.cols();
  Index groups = 0;
  for (int rows : p.group_rows) groups += rows > 0;
  if (n < cols + groups)
    throw std::invalid_argument(std::to_string(n) + " rows for " + std::to_string(cols + groups) + " coefficients");

  OlsFit f;
  if (p.intercept) names.insert(names.begin(), "(intercept)");
  f.names = std::move(names);
  const detail::Solution s = detail::solve(p);
  f.rows = n;
  f.rank = s.rank;
  f.df_residual = n - groups - s.rank;

  const VectorXd& residual = s.residual;
  const double rss = residual.squaredNorm();
  f.residual_sd = f.df_residual > 0 ? std::sqrt(rss / double(f.df_residual)) : std::numeric_limits<double>::quiet_NaN();
  const double mean = (p.intercept || p.absorbing) ? y.mean() : 0.0;
  const double tss = (y.array() - mean).square().sum();
  f.r_squared = tss > 0 ? 1.0 - rss / tss : std::numeric_limits<double>::quiet_NaN();

  f.coefficients = s.beta.cwiseQuotient(p.scale);
  if (p.absorbing) {
    f.group_effects.resize(p.group_mean_y.size());
    for (Index g = 0; g < f.group_effects.size(); ++g)
      f.group_effects[g] = p.group_mean_y[g] - p.group_mean_x.row(g).dot(f.coefficients);
  }
  f.residuals = residual;
  f.fitted = y - residual;
  if (!o.diagnostics) return f;
  f.std_errors = VectorXd::Constant(cols, std::numeric_limits<double>::quiet_NaN());
  f.aliased.assign(cols, true);
  const MatrixXd r_inv = s.qr.matrixQR()
                             .topLeftCorner(s.rank, s.rank)
                             .triangularView<Eigen::Upper>()
                             .solve(MatrixXd::Identity(s.rank, s.rank));
  for (Index i = 0; i < s.rank; ++i) {
    const Index j = s.qr.colsPermutation().indices()[i];
    f.aliased[j] = false;
    if (f.df_residual > 0) f.std_errors[j] = f.residual_sd * r_inv.row(i).norm() / p.scale[j];
  }

  const MatrixXd q1 = detail::thin_q(s);
  f.leverage = q1.rowwise().squaredNorm();
  if (p.absorbing)
    for (Index i = 0; i < n; ++i) f.leverage[i] += 1.0 / p.group_rows[p.group[i]];
  f.condition_number = detail::condition_number(s);
  f.warnings = detail::diagnose(x, p, s, f.names, f.condition_number);
  if (f.df_residual <= 0)
    f.warnings.push_back("no residual degrees of freedom: residual SD and standard errors are undefined");
  return f;
}

}  // namespace volperf::model
