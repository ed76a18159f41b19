#include "model/nnls.hpp"

#include <cmath>
#include <stdexcept>

namespace volperf::model {
namespace {

// OLS on the columns flagged free; their coefficients scattered into a full-length vector.
Eigen::VectorXd solve_free(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, const std::vector<std::string>& names,
                           const std::vector<bool>& free, OlsFit* fit_out) {
  std::vector<Eigen::Index> cols;
  std::vector<std::string> sub_names;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    if (free[std::size_t(j)]) {
      cols.push_back(j);
      sub_names.push_back(names[std::size_t(j)]);
    }
  Eigen::MatrixXd sub(a.rows(), Eigen::Index(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) sub.col(Eigen::Index(k)) = a.col(cols[k]);
  OlsOptions options;
  options.intercept = false;
  OlsFit fit = fit_ols(sub, y, sub_names, options);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(a.cols());
  for (std::size_t k = 0; k < cols.size(); ++k) full[cols[k]] = fit.coefficients[Eigen::Index(k)];
  if (fit_out) *fit_out = std::move(fit);
  return full;
}

}  // namespace

NnlsFit fit_nnls(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, const std::vector<std::string>& names) {
  if (a.rows() != y.size() || Eigen::Index(names.size()) != a.cols())
    throw std::invalid_argument("nnls: design, target and names do not match");
  if (!a.allFinite() || !y.allFinite()) throw std::invalid_argument("nnls: the data contain NaN or Inf");
  const Eigen::Index n = a.cols();
  NnlsFit out;
  out.free.assign(std::size_t(n), false);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  // Column norms scale the optimality test, so the tolerance does not depend on units.
  const Eigen::VectorXd norms = a.colwise().norm().transpose();
  const double tol = 1e-10 * std::max(1.0, y.norm());
  for (int outer = 0; outer < 3 * int(n) + 10; ++outer) {
    const Eigen::VectorXd w = a.transpose() * (y - a * x);
    Eigen::Index best = -1;
    double best_w = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!out.free[std::size_t(j)] && norms[j] > 0 && w[j] / norms[j] > best_w) {
        best_w = w[j] / norms[j];
        best = j;
      }
    if (best < 0) {  // Kuhn-Tucker conditions hold
      out.converged = true;
      break;
    }
    out.free[std::size_t(best)] = true;
    for (int inner = 0; inner < 3 * int(n) + 10; ++inner) {
      ++out.iterations;
      const Eigen::VectorXd s = solve_free(a, y, names, out.free, nullptr);
      bool feasible = true;
      double step = 1.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (out.free[std::size_t(j)] && s[j] <= 0) {
          feasible = false;
          const double gap = x[j] - s[j];
          step = std::min(step, gap > 0 ? x[j] / gap : 0.0);
        }
      if (feasible) {
        x = s;
        break;
      }
      // Move towards s until the first free coefficient reaches zero, and fix it there.
      x += step * (s - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (out.free[std::size_t(j)] && x[j] <= 1e-15 * std::max(1.0, std::abs(s[j]))) {
          out.free[std::size_t(j)] = false;
          x[j] = 0;
        }
    }
  }
  bool any = false;
  for (bool f : out.free) any = any || f;
  if (any) {
    x = solve_free(a, y, names, out.free, &out.passive);
    for (Eigen::Index j = 0; j < n; ++j) x[j] = std::max(0.0, x[j]);
  }
  out.coefficients = x;
  return out;
}

}  // namespace volperf::model
