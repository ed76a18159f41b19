// Leave-one-out and leave-one-group-out without refitting, from the thin Q factor of one fit.
#include <Eigen/Cholesky>
#include <algorithm>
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

VectorXd group_refit_predictions(const MatrixXd& x, const VectorXd& y, const std::vector<int>& groups,
                                 const OlsOptions& o) {
  if (Index(groups.size()) != x.rows()) throw std::invalid_argument("one group id per row is required");
  if (!x.allFinite() || !y.allFinite()) throw std::invalid_argument("the data contain NaN or Inf");
  std::map<int, std::vector<Index>> members;
  for (Index i = 0; i < x.rows(); ++i) members[groups[i]].push_back(i);
  VectorXd predictions = VectorXd::Constant(x.rows(), nan);
  for (const auto& [id, rows] : members)
    if (id >= 0) refit_and_predict(x, y, o, rows, predictions);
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
  std::vector<Index> rows;
  std::vector<std::pair<int, int>> in_group;  // absorbed group -> rows of it in G (a group has few)
  MatrixXd u, binv_u, sums;
  std::vector<Index> slot;  // each row's entry in in_group
  VectorXd e, binv_e;
  for (const auto& [id, all_rows] : members) {
    if (id < 0) {  // never left out
      for (Index i : all_rows) predictions[i] = nan;
      continue;
    }
    // Block identity: held-out residuals = (I - H_GG)^-1 e_G with H_GG = P + U U^T, U the rows of Q and
    // P the absorbed-group averaging (J / n_g on the rows of one absorbed group). B = I - P inverts
    // block by block (Sherman-Morrison: I + J / (n_g - m_g)), and Woodbury leaves an r x r solve.
    rows.clear();
    in_group.clear();
    for (Index i : all_rows) {
      if (p.absorbing && p.group_rows[p.group[i]] == 1) {
        predictions[i] = nan;  // nothing else estimates this row's absorbed effect
        continue;
      }
      rows.push_back(i);
      if (!p.absorbing) continue;
      auto it = std::find_if(in_group.begin(), in_group.end(), [&](const auto& g) { return g.first == p.group[i]; });
      if (it == in_group.end()) in_group.push_back({p.group[i], 1});
      else ++it->second;
    }
    if (rows.empty()) continue;
    const Index m = Index(rows.size());
    if (!p.absorbing && m == 1) {  // one row: the scalar leave-one-out identity e / (1 - h)
      const Index i = rows[0];
      const double h = f.q1.row(i).squaredNorm();
      if (1.0 - h > pinned) predictions[i] = y[i] - f.residual[i] / (1.0 - h);
      else refit_and_predict(x, y, o, all_rows, predictions);
      continue;
    }
    bool whole_group_out = false, all_whole = !in_group.empty();
    for (const auto& [g, count] : in_group) {
      whole_group_out = whole_group_out || count == p.group_rows[g];
      all_whole = all_whole && count == p.group_rows[g];
    }
    if (all_whole) {  // every absorbed effect of the group leaves with it: nothing to predict them by
      for (Index i : all_rows) predictions[i] = nan;
      continue;
    }
    u.resize(m, r);
    e.resize(m);
    for (Index k = 0; k < m; ++k) u.row(k) = f.q1.row(rows[std::size_t(k)]), e[k] = f.residual[rows[std::size_t(k)]];
    // B^-1 applied to the rows of a matrix, block by absorbed group.
    slot.resize(std::size_t(m));
    if (p.absorbing)
      for (Index k = 0; k < m; ++k) {
        const int g = p.group[rows[std::size_t(k)]];
        slot[std::size_t(k)] = Index(
            std::find_if(in_group.begin(), in_group.end(), [&](const auto& x) { return x.first == g; }) - in_group.begin());
      }
    auto b_inverse = [&](const MatrixXd& v, MatrixXd& out) {
      out = v;
      if (!p.absorbing) return;
      sums.setZero(Index(in_group.size()), v.cols());
      for (Index k = 0; k < m; ++k) sums.row(slot[std::size_t(k)]) += v.row(k);
      for (Index k = 0; k < m; ++k) {
        const auto& [g, count] = in_group[std::size_t(slot[std::size_t(k)])];
        out.row(k) += sums.row(slot[std::size_t(k)]) / double(p.group_rows[g] - count);
      }
    };
    bool solved = false;
    if (!whole_group_out) {
      b_inverse(u, binv_u);
      MatrixXd binv_e_m;
      b_inverse(MatrixXd(e), binv_e_m);
      binv_e = binv_e_m.col(0);
      const MatrixXd small = MatrixXd::Identity(r, r) - u.transpose() * binv_u;
      const Eigen::LLT<MatrixXd> llt(small);
      if (llt.info() == Eigen::Success && (r == 0 || llt.rcond() > pinned)) {
        const VectorXd held_out = binv_e + binv_u * llt.solve(u.transpose() * binv_e);
        for (Index k = 0; k < m; ++k) predictions[rows[std::size_t(k)]] = y[rows[std::size_t(k)]] - held_out[k];
        solved = true;
      }
    }
    if (!solved) refit_and_predict(x, y, o, all_rows, predictions);
  }
  return predictions;
}

}  // namespace volperf::model
