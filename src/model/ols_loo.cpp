// Leave-one-out and leave-one-group-out without refitting, from the thin Q factor of one fit.
#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <map>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// 1 - h below this: the row (or group) alone pins a coefficient down, so the shortcut divides by ~0.
constexpr double pinned = 1e-8;

// Refits without the rows in `out` and predicts them; the slow path the shortcuts fall back to.
void refit_and_predict(const MatrixXd& x, const VectorXd& y, const OlsOptions& o, const std::vector<Index>& out,
                       VectorXd& predictions) {
  std::vector<bool> skip(x.rows(), false);
  for (Index i : out) skip[i] = true;
  const Index keep = x.rows() - Index(out.size());
  MatrixXd xs(keep, x.cols());
  VectorXd ys(keep);
  OlsOptions os = o;
  os.absorb.clear();
  for (Index i = 0, k = 0; i < x.rows(); ++i) {
    if (skip[i]) continue;
    xs.row(k) = x.row(i);
    ys[k] = y[i];
    if (!o.absorb.empty()) os.absorb.push_back(o.absorb[i]);
    ++k;
  }
  if (keep == 0) {
    for (Index i : out) predictions[i] = nan;
    return;
  }
  const detail::Problem p = detail::prepare(xs, ys, os);
  const detail::Solution s = detail::solve(p);
  const VectorXd beta = s.beta.cwiseQuotient(p.scale);
  for (Index i : out) {
    double value = 0;
    if (p.intercept) value = beta[0] + x.row(i).dot(beta.tail(x.cols()));
    else value = x.row(i).dot(beta);
    if (p.absorbing) {
      const int g = o.absorb[i];
      if (g >= Index(p.group_rows.size()) || p.group_rows[g] == 0) {
        predictions[i] = nan;
        continue;
      }
      value += p.group_mean_y[g] - p.group_mean_x.row(g).dot(beta);
    }
    predictions[i] = value;
  }
}

struct Fitted {
  detail::Problem problem;
  detail::Solution solution;
  MatrixXd q1;
  VectorXd residual;
};

Fitted fit_once(const MatrixXd& x, const VectorXd& y, const OlsOptions& o) {
  if (!x.allFinite() || !y.allFinite()) throw std::invalid_argument("the data contain NaN or Inf");
  Fitted f{detail::prepare(x, y, o), {}, {}, {}};
  f.solution = detail::solve(f.problem);
  f.q1 = detail::thin_q(f.solution);
  f.residual = f.solution.residual;
  return f;
}

}  // namespace

VectorXd loo_predictions(const MatrixXd& x, const VectorXd& y, const OlsOptions& o) {
  const Fitted f = fit_once(x, y, o);
  const auto& p = f.problem;
  VectorXd predictions(x.rows());
  for (Index i = 0; i < x.rows(); ++i) {
    double h = f.q1.row(i).squaredNorm();
    if (p.absorbing) {
      const int rows = p.group_rows[p.group[i]];
      if (rows == 1) {
        predictions[i] = nan;  // nothing else estimates this row's group effect
        continue;
      }
      h += 1.0 / rows;
    }
    if (1.0 - h > pinned)
      predictions[i] = y[i] - f.residual[i] / (1.0 - h);
    else
      refit_and_predict(x, y, o, {i}, predictions);
  }
  return predictions;
}

VectorXd group_loo_predictions(const MatrixXd& x, const VectorXd& y, const std::vector<int>& groups,
                               const OlsOptions& o) {
  if (Index(groups.size()) != x.rows()) throw std::invalid_argument("one group id per row is required");
  const Fitted f = fit_once(x, y, o);
  const auto& p = f.problem;
  const Index r = f.q1.cols();
  std::map<int, std::vector<Index>> members;
  for (Index i = 0; i < x.rows(); ++i) members[groups[i]].push_back(i);

  VectorXd predictions(x.rows());
  for (const auto& [id, all_rows] : members) {
    // Block identity: held-out residuals = (I - H_GG)^-1 e_G with H_GG = P + U U^T, U the rows of Q and
    // P the absorbed-group averaging (J / n_g on the rows of one absorbed group). B = I - P inverts
    // block by block (Sherman-Morrison: I + J / (n_g - m_g)), and Woodbury leaves an r x r solve.
    std::vector<Index> rows;
    std::map<int, int> in_group;  // absorbed group -> rows of it in G
    for (Index i : all_rows) {
      if (p.absorbing && p.group_rows[p.group[i]] == 1) {
        predictions[i] = nan;  // nothing else estimates this row's absorbed effect
        continue;
      }
      rows.push_back(i);
      if (p.absorbing) ++in_group[p.group[i]];
    }
    if (rows.empty()) continue;
    bool whole_group_out = false;
    for (const auto& [g, m] : in_group) whole_group_out = whole_group_out || m == p.group_rows[g];
    const Index m = Index(rows.size());
    MatrixXd u(m, r);
    VectorXd e(m);
    for (Index k = 0; k < m; ++k) u.row(k) = f.q1.row(rows[k]), e[k] = f.residual[rows[k]];
    // B^-1 applied to the rows of a matrix, block by absorbed group.
    auto b_inverse = [&](MatrixXd v) {
      if (!p.absorbing) return v;
      std::map<int, Eigen::RowVectorXd> sums;
      for (Index k = 0; k < m; ++k) {
        auto [it, fresh] = sums.try_emplace(p.group[rows[k]], Eigen::RowVectorXd::Zero(v.cols()));
        it->second += v.row(k);
      }
      for (Index k = 0; k < m; ++k) {
        const int g = p.group[rows[k]];
        v.row(k) += sums[g] / double(p.group_rows[g] - in_group[g]);
      }
      return v;
    };
    bool solved = false;
    if (!whole_group_out) {
      const MatrixXd binv_u = b_inverse(u);
      const VectorXd binv_e = b_inverse(MatrixXd(e)).col(0);
      const MatrixXd small = MatrixXd::Identity(r, r) - u.transpose() * binv_u;
      const Eigen::LLT<MatrixXd> llt(small);
      if (llt.info() == Eigen::Success && (r == 0 || llt.rcond() > pinned)) {
        const VectorXd held_out = binv_e + binv_u * llt.solve(u.transpose() * binv_e);
        for (Index k = 0; k < m; ++k) predictions[rows[k]] = y[rows[k]] - held_out[k];
        solved = true;
      }
    }
    if (!solved) refit_and_predict(x, y, o, all_rows, predictions);
  }
  return predictions;
}

}  // namespace volperf::model
