#include "model/ols_update.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
// Reciprocal condition of a changed system wider than PairLoo's below which its digits are not
// trusted (narrower ones: detail::solve_spd's test).
constexpr double singular = 1e-10;
}  // namespace

UpdatableLs::UpdatableLs(const MatrixXd& x, const VectorXd& y) : y_(y) {
  if (!x.allFinite() || !y.allFinite()) throw std::invalid_argument("the data contain NaN or Inf");
  if (x.rows() < x.cols()) throw std::invalid_argument("fewer rows than columns");
  OlsOptions o;
  o.intercept = false;
  const detail::Problem p = detail::prepare(x, y, o);
  const detail::Solution s = detail::solve(p);
  const Index r = s.rank;
  scale_ = p.scale;
  q1_ = detail::thin_q(s);
  r11_ = s.qr.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>();
  VectorXd kept_beta(r);
  for (Index i = 0; i < r; ++i) {
    kept_.push_back(s.qr.colsPermutation().indices()[i]);
    kept_beta[i] = s.beta[kept_.back()];
  }
  z_ = r11_.triangularView<Eigen::Upper>() * kept_beta;  // R beta of the refined solution: Q^T y
  beta_ = s.beta.cwiseQuotient(p.scale);
}

UpdatableLs::Change UpdatableLs::base_rows(const std::vector<Index>& rows) const {
  const Index r = rank();
  Change c{MatrixXd::Zero(r, r), VectorXd::Zero(r), Index(rows.size())};
  for (Index i : rows) {
    c.gram.noalias() += q1_.row(i).transpose() * q1_.row(i);
    c.rhs += q1_.row(i).transpose() * y_[i];
  }
  return c;
}

UpdatableLs::Change UpdatableLs::new_rows(const MatrixXd& x, const VectorXd& y) const {
  const Index r = rank();
  Change c{MatrixXd::Zero(r, r), VectorXd::Zero(r), x.rows()};
  if (!x.rows()) return c;
  MatrixXd a(x.rows(), r);  // kept, scaled columns in pivot order
  for (Index j = 0; j < r; ++j) a.col(j) = x.col(kept_[std::size_t(j)]) / scale_[kept_[std::size_t(j)]];
  // V^T = R^-T A^T
  const MatrixXd vt = r11_.transpose().triangularView<Eigen::Lower>().solve(a.transpose());
  c.gram.noalias() = vt * vt.transpose();
  c.rhs.noalias() = vt * y;
  return c;
}

std::optional<VectorXd> UpdatableLs::solve(const MatrixXd& m, const VectorXd& rhs) const {
  const Index r = rank();
  if (r <= detail::pair_max_rank) return solve(m.data(), rhs.data());
  const Eigen::LLT<MatrixXd> llt(m);
  if (llt.info() != Eigen::Success || llt.rcond() < singular) return std::nullopt;
  return from_z(llt.solve(rhs));
}

std::optional<VectorXd> UpdatableLs::solve(const double* m, const double* rhs) const {
  const Index r = rank();
  if (r > detail::pair_max_rank) {
    return solve(Eigen::Map<const MatrixXd>(m, r, r), Eigen::Map<const VectorXd>(rhs, r));
  }
  double z[detail::pair_max_rank];
  if (!detail::solve_spd(int(r), m, rhs, z)) return std::nullopt;
  return from_z(Eigen::Map<const VectorXd>(z, r));
}

VectorXd UpdatableLs::from_z(const VectorXd& z) const {
  const Index r = rank();
  const VectorXd kept_beta = r11_.triangularView<Eigen::Upper>().solve(z);
  VectorXd beta = VectorXd::Zero(scale_.size());
  for (Index i = 0; i < r; ++i) beta[kept_[std::size_t(i)]] = kept_beta[i] / scale_[kept_[std::size_t(i)]];
  return beta;
}

std::optional<VectorXd> UpdatableLs::changed(const std::vector<Index>& removed, const MatrixXd& added_x,
                                             const VectorXd& added_y) const {
  const Change gone = base_rows(removed), extra = new_rows(added_x, added_y);
  return solve(MatrixXd::Identity(rank(), rank()) - gone.gram + extra.gram, z_ - gone.rhs + extra.rhs);
}

}  // namespace volperf::model
