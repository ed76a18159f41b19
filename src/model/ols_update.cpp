#include "model/ols_update.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

#include "model/ols_detail.hpp"

namespace volperf::model {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
// Reciprocal condition of the changed r x r system below which its digits are not trusted.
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

std::optional<VectorXd> UpdatableLs::changed(const std::vector<Index>& removed, const MatrixXd& added_x,
                                             const VectorXd& added_y) const {
  const Index r = Index(kept_.size());
  MatrixXd m = MatrixXd::Identity(r, r);
  VectorXd rhs = z_;
  for (Index i : removed) {
    m.noalias() -= q1_.row(i).transpose() * q1_.row(i);
    rhs -= q1_.row(i).transpose() * y_[i];
  }
  if (added_x.rows()) {
    MatrixXd a(added_x.rows(), r);  // kept, scaled columns in pivot order
    for (Index j = 0; j < r; ++j) a.col(j) = added_x.col(kept_[std::size_t(j)]) / scale_[kept_[std::size_t(j)]];
    // V^T = R^-T A^T
    const MatrixXd vt = r11_.transpose().triangularView<Eigen::Lower>().solve(a.transpose());
    m.noalias() += vt * vt.transpose();
    rhs.noalias() += vt * added_y;
  }
  const Eigen::LLT<MatrixXd> llt(m);
  if (llt.info() != Eigen::Success || (r > 0 && llt.rcond() < singular)) return std::nullopt;
  const VectorXd z = llt.solve(rhs);
  const VectorXd kept_beta = r11_.triangularView<Eigen::Upper>().solve(z);
  VectorXd beta = VectorXd::Zero(scale_.size());
  for (Index i = 0; i < r; ++i) beta[kept_[std::size_t(i)]] = kept_beta[i] / scale_[kept_[std::size_t(i)]];
  return beta;
}

}  // namespace volperf::model
