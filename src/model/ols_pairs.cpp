#include "model/ols_pairs.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// As in ols_loo.cpp: a reciprocal condition below this means the pair pins a coefficient down.
constexpr double pinned = 1e-8;
// The per-pair system lives on the stack up to this rank; wider fits are refitted by the caller.
constexpr int max_rank = 32;
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, max_rank, max_rank>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, max_rank, 1>;
}  // namespace

PairLoo::PairLoo(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const std::vector<int>& fold,
                 const OlsOptions& options) {
  if (!x.allFinite() || !y.allFinite()) throw std::invalid_argument("the data contain NaN or Inf");
  if (Index(fold.size()) != x.rows()) throw std::invalid_argument("one group id per row is required");
  const detail::Problem p = detail::prepare(x, y, options);
  const detail::Solution s = detail::solve(p);
  rank_ = s.rank;
  absorbing_ = p.absorbing;
  q1_ = detail::thin_q(s);
  y_ = y;
  residual_ = s.residual;
  absorbed_rows_ = p.group_rows;
  int top = -1;
  for (int f : fold) top = std::max(top, f);
  dense_.assign(std::size_t(top + 1), -1);
  for (Index i = 0; i < x.rows(); ++i) {
    const int f = fold[std::size_t(i)];
    if (f < 0) continue;
    if (dense_[std::size_t(f)] < 0) dense_[std::size_t(f)] = 0, ids_.push_back(f);
  }
  std::sort(ids_.begin(), ids_.end());
  for (std::size_t k = 0; k < ids_.size(); ++k) dense_[std::size_t(ids_[k])] = int(k);
  groups_.resize(ids_.size());
  for (Index i = 0; i < x.rows(); ++i)
    if (fold[std::size_t(i)] >= 0) groups_[std::size_t(dense_[std::size_t(fold[std::size_t(i)])])].rows.push_back(i);
  for (Group& g : groups_) {
    const Index m = Index(g.rows.size());
    Eigen::MatrixXd u(m, rank_);
    for (Index k = 0; k < m; ++k) u.row(k) = q1_.row(g.rows[std::size_t(k)]);
    g.gram = u.transpose() * u;
    g.ue = Eigen::VectorXd::Zero(rank_);
    for (Index k = 0; k < m; ++k) g.ue += u.row(k).transpose() * residual_[g.rows[std::size_t(k)]];
    if (!absorbing_) continue;
    for (Index i : g.rows) g.touched.push_back(p.group[std::size_t(i)]);
    std::sort(g.touched.begin(), g.touched.end());
    g.touched.erase(std::unique(g.touched.begin(), g.touched.end()), g.touched.end());
    g.count.assign(g.touched.size(), 0);
    g.residuals.assign(g.touched.size(), 0.0);
    g.sums = Eigen::MatrixXd::Zero(rank_, Index(g.touched.size()));
    for (Index k = 0; k < m; ++k) {
      const Index i = g.rows[std::size_t(k)];
      const int j = int(std::lower_bound(g.touched.begin(), g.touched.end(), p.group[std::size_t(i)]) - g.touched.begin());
      g.slot.push_back(j);
      ++g.count[std::size_t(j)];
      g.residuals[std::size_t(j)] += residual_[i];
      g.sums.col(j) += u.row(k).transpose();
    }
  }
}

const PairLoo::Group* PairLoo::find(int id) const {
  if (id < 0 || id >= int(dense_.size()) || dense_[std::size_t(id)] < 0) return nullptr;
  return &groups_[std::size_t(dense_[std::size_t(id)])];
}

bool PairLoo::predict(int outer, int inner, Eigen::VectorXd& predictions) const {
  const Group* e = find(inner);
  if (!e || outer == inner || rank_ > max_rank) return false;
  static const Group none;
  const Group& d = find(outer) ? *find(outer) : none;
  const Index r = rank_;
  // Woodbury in the coordinates of Q: M = I - U^T B^-1 U and v = U^T B^-1 e over the rows of both
  // groups, where B^-1 adds J / (rows of the effect left) per absorbed effect (see ols_loo.cpp).
  Small m = Small::Identity(r, r);
  if (d.gram.size()) m -= d.gram;
  m -= e->gram;
  SmallVector v = e->ue;
  if (d.ue.size()) v += d.ue;
  // Per absorbed effect of the inner group: its weight 1 / (rows left), summed residual and Q rows.
  thread_local std::vector<double> weight, residual_sum;
  thread_local Eigen::MatrixXd sum;
  const std::size_t te = e->touched.size();
  weight.assign(te, 0.0);
  residual_sum.assign(te, 0.0);
  sum.resize(r, Index(te));
  bool any_left = !absorbing_;
  SmallVector sv(r);
  for (std::size_t a = 0, b = 0; a < d.touched.size() || b < te;) {
    const int ga = a < d.touched.size() ? d.touched[a] : std::numeric_limits<int>::max();
    const int gb = b < te ? e->touched[b] : std::numeric_limits<int>::max();
    const int g = std::min(ga, gb);
    const bool in_d = ga == g, in_e = gb == g;
    const int left = absorbed_rows_[std::size_t(g)] - (in_d ? d.count[a] : 0) - (in_e ? e->count[b] : 0);
    // An effect whose rows all leave is estimated by nothing: its rows drop out of the fit as plain
    // rows (already in the Gram sums) and the inner group's rows of it get no prediction.
    if (left > 0) {
      const double w = 1.0 / left;
      sv.setZero();
      double es = 0;
      if (in_d) sv += d.sums.col(Index(a)), es += d.residuals[a];
      if (in_e) sv += e->sums.col(Index(b)), es += e->residuals[b];
      m.noalias() -= (w * sv) * sv.transpose();
      v += (w * es) * sv;
      if (in_e) weight[b] = w, residual_sum[b] = es, sum.col(Index(b)) = sv, any_left = true;
    }
    a += in_d;
    b += in_e;
  }
  if (!any_left) {  // every absorbed effect of the inner group leaves with the pair: nothing to predict by
    for (Index i : e->rows) predictions[i] = nan;
    return true;
  }
  const Eigen::LLT<Small> llt(m);
  if (llt.info() != Eigen::Success || (r > 0 && !(llt.rcond() > pinned))) return false;
  const SmallVector z = llt.solve(v);
  for (std::size_t k = 0; k < e->rows.size(); ++k) {
    const Index i = e->rows[k];
    double held_out = residual_[i];
    for (Index c = 0; c < r; ++c) held_out += q1_(i, c) * z[c];
    if (absorbing_) {
      const std::size_t j = std::size_t(e->slot[k]);
      if (weight[j] == 0) {
        predictions[i] = nan;
        continue;
      }
      held_out += weight[j] * (residual_sum[j] + sum.col(Index(j)).dot(z));
    }
    predictions[i] = y_[i] - held_out;
  }
  return true;
}

}  // namespace volperf::model
