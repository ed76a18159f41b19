#include "model/ols_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double pinned = detail::pair_pinned;
constexpr int max_rank = detail::pair_max_rank;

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
  std::vector<int> sizes(ids_.size(), 0);
  for (Index i = 0; i < x.rows(); ++i)
    if (fold[std::size_t(i)] >= 0) ++sizes[std::size_t(dense_[std::size_t(fold[std::size_t(i)])])];
  single_rows_ = !absorbing_ && std::all_of(sizes.begin(), sizes.end(), [](int n) { return n == 1; });
  hat_.resize(x.rows());
  for (Index i = 0; i < x.rows(); ++i) hat_[i] = q1_.row(i).squaredNorm();
  if (single_rows_) {  // their 2 x 2 systems need the hat values and Q rows only: no Group each
    single_row_.resize(ids_.size());
    for (Index i = 0; i < x.rows(); ++i)
      if (fold[std::size_t(i)] >= 0) single_row_[std::size_t(dense_[std::size_t(fold[std::size_t(i)])])] = i;
    return;
  }
  groups_.resize(ids_.size());
  for (Index i = 0; i < x.rows(); ++i)
    if (fold[std::size_t(i)] >= 0) groups_[std::size_t(dense_[std::size_t(fold[std::size_t(i)])])].rows.push_back(i);
  const Index r = rank_;
  for (Group& g : groups_) {
    const Index m = Index(g.rows.size());
    Eigen::MatrixXd u(m, r);
    for (Index k = 0; k < m; ++k) u.row(k) = q1_.row(g.rows[std::size_t(k)]);
    g.gram.resize(std::size_t(r * r));
    Eigen::Map<Eigen::MatrixXd>(g.gram.data(), r, r) = u.transpose() * u;
    g.ue.assign(std::size_t(r), 0.0);
    for (Index k = 0; k < m; ++k)
      for (Index c = 0; c < r; ++c) g.ue[std::size_t(c)] += u(k, c) * residual_[g.rows[std::size_t(k)]];
    if (!absorbing_) continue;
    for (Index i : g.rows) g.touched.push_back(p.group[std::size_t(i)]);
    std::sort(g.touched.begin(), g.touched.end());
    g.touched.erase(std::unique(g.touched.begin(), g.touched.end()), g.touched.end());
    g.count.assign(g.touched.size(), 0);
    g.residuals.assign(g.touched.size(), 0.0);
    g.sums.assign(std::size_t(r) * g.touched.size(), 0.0);
    for (Index k = 0; k < m; ++k) {
      const Index i = g.rows[std::size_t(k)];
      const int j = int(std::lower_bound(g.touched.begin(), g.touched.end(), p.group[std::size_t(i)]) - g.touched.begin());
      g.slot.push_back(j);
      ++g.count[std::size_t(j)];
      g.residuals[std::size_t(j)] += residual_[i];
      for (Index c = 0; c < r; ++c) g.sums[std::size_t(j * r + c)] += u(k, c);
    }
  }
  if (rank_ <= max_rank) prepare_complete();
}

int PairLoo::index_of(int id) const {
  return id < 0 || id >= int(dense_.size()) ? -1 : dense_[std::size_t(id)];
}

const PairLoo::Group* PairLoo::find(int id) const {
  const int k = index_of(id);
  return k < 0 ? nullptr : &groups_[std::size_t(k)];
}

bool PairLoo::predict(int outer, int inner, Eigen::VectorXd& predictions) const {
  // The rank bounds only the r x r systems of groups of several rows: single rows' systems are 2 x 2 at
  // any rank (a 50-level architecture term is rank 50 or more).
  if (index_of(inner) < 0 || outer == inner || (!single_rows_ && rank_ > max_rank)) return false;
  if (single_rows_) {
    const Index i = single_row_[std::size_t(index_of(inner))];
    const int o = index_of(outer);
    if (o < 0) return single_row(i, predictions);
    const Index row = single_row_[std::size_t(o)];
    return single_rows(row, i, q1_.row(row).dot(q1_.row(i)), predictions);
  }
  static const Group none;
  const Group* d = find(outer);
  return pair(d ? *d : none, *find(inner), predictions);
}

bool PairLoo::predict_all(int outer, Eigen::VectorXd& predictions) const {
  if (!single_rows_ && rank_ > max_rank) return false;
  if (single_rows_) {
    const int k = index_of(outer);
    if (k < 0) {
      for (Index i : single_row_)
        if (!single_row(i, predictions)) return false;
      return true;
    }
    // The outer row's hat terms with every row at once: one matrix-vector product.
    thread_local Eigen::VectorXd hoe;
    const Index o = single_row_[std::size_t(k)];
    hoe.noalias() = q1_ * q1_.row(o).transpose();
    for (Index i : single_row_)
      if (i != o && !single_rows(o, i, hoe[i], predictions)) return false;
    return true;
  }
  static const Group none;
  const Group* d = find(outer);
  if (complete_ && d) return complete_all(*d, predictions);
  for (const Group& e : groups_)
    if (&e != d && !pair(d ? *d : none, e, predictions)) return false;
  return true;
}

// One row out of each group, no absorbed effects: (I - H_GG) is 1 x 1 without an outer row ...
bool PairLoo::single_row(Index i, Eigen::VectorXd& predictions) const {
  if (!(1 - hat_[i] > pinned)) return false;
  predictions[i] = y_[i] - residual_[i] / (1 - hat_[i]);
  return true;
}

// ... and 2 x 2 with the outer row o; hoe: the hat matrix's entry of the two.
bool PairLoo::single_rows(Index o, Index i, double hoe, Eigen::VectorXd& predictions) const {
  const double a = 1 - hat_[o], c = 1 - hat_[i], det = a * c - hoe * hoe;
  // Its eigenvalues, for the same reciprocal-condition test as the wider systems (2-norm here). The
  // bound |(a - c) / 2| + |hoe| >= half passes the test for almost every pair without the hypot.
  const double mid = (a + c) / 2, bound = std::fabs(a - c) / 2 + std::fabs(hoe);
  if (!(mid - bound > pinned * (mid + bound))) {
    const double half = std::hypot((a - c) / 2, hoe);
    if (!(mid - half > pinned * (mid + half))) return false;
  }
  if (!(det > 0)) return false;
  predictions[i] = y_[i] - (a * residual_[i] + hoe * residual_[o]) / det;
  return true;
}

bool PairLoo::pair(const Group& d, const Group& e, Eigen::VectorXd& predictions) const {
  const int r = int(rank_);
  // Woodbury in the coordinates of Q: M = I - U^T B^-1 U and v = U^T B^-1 e over the rows of both
  // groups, where B^-1 adds J / (rows of the effect left) per absorbed effect (see ols_loo.cpp).
  double m[max_rank * max_rank], v[max_rank], z[max_rank], sv[max_rank];
  const bool has_d = !d.gram.empty();
  for (int j = 0; j < r; ++j) {
    v[j] = e.ue[std::size_t(j)] + (has_d ? d.ue[std::size_t(j)] : 0);
    for (int i = j; i < r; ++i)
      m[i + j * r] = (i == j) - e.gram[std::size_t(i + j * r)] - (has_d ? d.gram[std::size_t(i + j * r)] : 0);
  }
  // Per absorbed effect of the inner group: its weight 1 / (rows left), summed residual and Q rows.
  thread_local std::vector<double> weight, residual_sum, sum;
  const std::size_t te = e.touched.size();
  weight.assign(te, 0.0);
  residual_sum.assign(te, 0.0);
  sum.resize(te * std::size_t(r));
  bool any_left = !absorbing_;
  for (std::size_t a = 0, b = 0; a < d.touched.size() || b < te;) {
    const int ga = a < d.touched.size() ? d.touched[a] : std::numeric_limits<int>::max();
    const int gb = b < te ? e.touched[b] : std::numeric_limits<int>::max();
    const int g = std::min(ga, gb);
    const bool in_d = ga == g, in_e = gb == g;
    const int left = absorbed_rows_[std::size_t(g)] - (in_d ? d.count[a] : 0) - (in_e ? e.count[b] : 0);
    // An effect whose rows all leave is estimated by nothing: its rows drop out of the fit as plain
    // rows (already in the Gram sums) and the inner group's rows of it get no prediction.
    if (left > 0) {
      const double w = 1.0 / left;
      double es = 0;
      for (int c = 0; c < r; ++c) sv[c] = 0;
      if (in_d) {
        // data() + offset, not &sums[offset]: at rank 0 the sums are empty and [] would bind a null reference
        // (UBSan, tests/sanitize.sh).
        const double* s = d.sums.data() + a * std::size_t(r);
        for (int c = 0; c < r; ++c) sv[c] += s[c];
        es += d.residuals[a];
      }
      if (in_e) {
        const double* s = e.sums.data() + b * std::size_t(r);
        for (int c = 0; c < r; ++c) sv[c] += s[c];
        es += e.residuals[b];
      }
      for (int j = 0; j < r; ++j) {
        const double wj = w * sv[j];
        v[j] += wj * es;
        for (int i = j; i < r; ++i) m[i + j * r] -= wj * sv[i];
      }
      if (in_e) {
        weight[b] = w, residual_sum[b] = es, any_left = true;
        std::copy(sv, sv + r, sum.data() + b * std::size_t(r));
      }
    }
    a += in_d;
    b += in_e;
  }
  if (!any_left) {  // every absorbed effect of the inner group leaves with the pair: nothing to predict by
    for (Index i : e.rows) predictions[i] = nan;
    return true;
  }
  if (!detail::solve_spd(r, m, v, z)) return false;
  for (std::size_t k = 0; k < e.rows.size(); ++k) {
    const Index i = e.rows[k];
    const double* u = q1_.row(i).data();
    double held_out = residual_[i];
    for (int c = 0; c < r; ++c) held_out += u[c] * z[c];
    if (absorbing_) {
      const std::size_t j = std::size_t(e.slot[k]);
      if (weight[j] == 0) {
        predictions[i] = nan;
        continue;
      }
      const double* s = sum.data() + j * std::size_t(r);
      double sz = residual_sum[j];
      for (int c = 0; c < r; ++c) sz += s[c] * z[c];
      held_out += weight[j] * sz;
    }
    predictions[i] = y_[i] - held_out;
  }
  return true;
}

}  // namespace volperf::model
