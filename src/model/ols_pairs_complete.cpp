// PairLoo on complete designs: every group has the same rows of every absorbed effect (a device on
// every workload), so the cross terms of all pairs with one outer group are three matrix products.
#include "model/ols_detail.hpp"
#include "model/ols_pairs.hpp"

namespace volperf::model {

using Eigen::Index;

void PairLoo::prepare_complete() {
  if (!absorbing_ || groups_.size() < 2) return;
  const Group& first = groups_.front();
  for (const Group& g : groups_)
    if (g.touched != first.touched || g.count != first.count) return;
  const Index t = Index(first.touched.size()), r = rank_, f = Index(groups_.size());
  weight_.resize(t);
  for (Index j = 0; j < t; ++j) {
    const int left = absorbed_rows_[std::size_t(first.touched[std::size_t(j)])] - 2 * first.count[std::size_t(j)];
    if (left <= 0) return;
    weight_[j] = 1.0 / left;
  }
  xt_.resize(t, f * r);
  eall_.resize(t, f);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> u_tilde = q1_;  // u + w x of its group
  c_tilde_ = residual_;
  for (Index k = 0; k < f; ++k) {
    const Group& g = groups_[std::size_t(k)];
    const Eigen::Map<const Eigen::MatrixXd> x(g.sums.data(), r, t);
    const Eigen::Map<const Eigen::VectorXd> e(g.residuals.data(), t);
    a_.push_back(Eigen::Map<const Eigen::MatrixXd>(g.gram.data(), r, r) + x * weight_.asDiagonal() * x.transpose());
    b_.push_back(Eigen::Map<const Eigen::VectorXd>(g.ue.data(), r) + x * weight_.cwiseProduct(e));
    xt_.middleCols(k * r, r) = x.transpose();
    eall_.col(k) = e;
    for (std::size_t m = 0; m < g.rows.size(); ++m) {
      const Index i = g.rows[m], j = g.slot[m];
      u_tilde.row(i) += weight_[j] * x.col(j).transpose();
      c_tilde_[i] += weight_[j] * e[j];
    }
  }
  // Each group's rows of u~ side by side (rows x r, column-major): a group's held-out residuals are
  // one matrix-vector product instead of a chain of dot products over rows scattered through q1_.
  group_u_.resize(groups_.size());
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    const Group& g = groups_[k];
    group_u_[k].resize(Index(g.rows.size()), r);
    for (std::size_t m = 0; m < g.rows.size(); ++m) group_u_[k].row(Index(m)) = u_tilde.row(g.rows[m]);
  }
  complete_ = true;
}

// Every inner group of one outer group in a complete design: the Woodbury system of pair (d, e) is
// M = I - A_d - A_e - C - C^T with C = X_d W X_e^T, v = b_d + b_e + X_d W E_e + X_e W E_d; the products
// for all e at once are one matrix product each, and a held-out residual is
// c~_i + w (E_d + X_d^T z) + u~_i . z (u~, c~: the row with its own group's effect terms folded in).
bool PairLoo::complete_all(const Group& d, Eigen::VectorXd& predictions) const {
  const Index t = weight_.size(), r = rank_, k_d = &d - groups_.data();
  const Eigen::Map<const Eigen::MatrixXd> xd(d.sums.data(), r, t);
  const Eigen::Map<const Eigen::VectorXd> ed(d.residuals.data(), t);
  const Eigen::MatrixXd y = xd * weight_.asDiagonal();
  const Eigen::MatrixXd cross = y * xt_;                                     // r x (groups r)
  const Eigen::MatrixXd yv = y * eall_;                                      // r x groups
  const Eigen::VectorXd xw = xt_.transpose() * weight_.cwiseProduct(ed);   // groups r
  // The systems of up to spd_lanes inner groups are solved side by side.
  constexpr int lanes = detail::spd_lanes;
  const int ri = int(r);
  double m[detail::pair_max_rank * detail::pair_max_rank * lanes], v[detail::pair_max_rank * lanes],
      z[detail::pair_max_rank * lanes], zk[detail::pair_max_rank];
  bool ok[lanes];
  Index batch[lanes];
  thread_local std::vector<double> xz, held, base;  // base: I - A_d and b_d, shared by every pair of d
  xz.resize(std::size_t(t));
  base.resize(std::size_t(r * r + r));
  const double* ad = a_[std::size_t(k_d)].data();
  for (int j = 0; j < ri; ++j) {
    base[std::size_t(r * r + j)] = b_[std::size_t(k_d)][j];
    for (int i = j; i < ri; ++i) base[std::size_t(i + j * ri)] = (i == j) - ad[i + j * ri];
  }
  const double* bd = base.data() + r * r;
  for (Index next = 0; next < Index(groups_.size());) {
    int used = 0;
    for (; used < lanes && next < Index(groups_.size()); ++next)
      if (next != k_d) batch[used++] = next;
    for (int q = 0; q < lanes; ++q) {
      if (q >= used) {  // an idle lane: the identity
        for (int j = 0; j < ri; ++j) {
          v[j * lanes + q] = 0;
          for (int i = j; i < ri; ++i) m[(i + j * ri) * lanes + q] = i == j;
        }
        continue;
      }
      const Index k = batch[q];
      const double* ae = a_[std::size_t(k)].data();
      const double* be = b_[std::size_t(k)].data();
      const double* c = cross.data() + k * r * r;  // C(i, j) = c[i + j r]
      const double* y_k = yv.data() + k * r;
      const double* x_k = xw.data() + k * r;
      for (int j = 0; j < ri; ++j) {
        v[j * lanes + q] = bd[j] + be[j] + y_k[j] + x_k[j];
        for (int i = j; i < ri; ++i)
          m[(i + j * ri) * lanes + q] = base[std::size_t(i + j * ri)] - ae[i + j * ri] - c[i + j * ri] - c[j + i * ri];
      }
    }
    detail::solve_spd_lanes(ri, m, v, z, ok);
    for (int q = 0; q < used; ++q) {
      if (!ok[q]) return false;
      const Index k = batch[q];
      const Group& e = groups_[std::size_t(k)];
      for (int j = 0; j < ri; ++j) zk[j] = z[j * lanes + q];
      // Plain loops: at these sizes (a few terms, a group's rows) a general matrix-vector product
      // spends more on its set-up than on the arithmetic.
      for (Index g = 0; g < t; ++g) {
        double sum = 0;
        for (int j = 0; j < ri; ++j) sum += xd(j, g) * zk[j];
        xz[std::size_t(g)] = weight_[g] * (sum + ed[g]);
      }
      const auto& u = group_u_[std::size_t(k)];
      const Index rows = Index(e.rows.size());
      held.resize(std::size_t(rows));
      Eigen::Map<Eigen::VectorXd> h(held.data(), rows);  // u~ z, a column at a time (packets, no call)
      h.setZero();
      for (int j = 0; j < ri; ++j) h.noalias() += u.col(j) * zk[j];
      for (Index p = 0; p < rows; ++p) {
        const Index i = e.rows[std::size_t(p)];
        predictions[i] = y_[i] - (c_tilde_[i] + xz[std::size_t(e.slot[std::size_t(p)])] + h[p]);
      }
    }
  }
  return true;
}

}  // namespace volperf::model
