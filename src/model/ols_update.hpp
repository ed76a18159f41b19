#pragma once
// Least squares without an intercept, refitted without some of its rows and with others added, from
// one QR of the base rows. In the coordinates z = R beta the changed problem's matrix is
// I - U_D^T U_D + V_A^T V_A (U_D: the removed rows of the thin Q, V_A = A R^-1), so a change of a few
// rows costs an r x r Cholesky instead of a new QR: the identity ols_loo.cpp uses to leave out a group.
// Columns the base fit's rank decision drops stay dropped (coefficient 0), as fit_ols drops them.
#include <Eigen/Core>
#include <optional>
#include <vector>

namespace volperf::model {

class UpdatableLs {
 public:
  // Throws std::invalid_argument for non-finite data or fewer rows than columns.
  UpdatableLs(const Eigen::MatrixXd& x, const Eigen::VectorXd& y);

  // The base fit's coefficients (original units, fit_ols's without intercept).
  const Eigen::VectorXd& coefficients() const { return beta_; }
  // Coefficients of the fit on the base rows minus `removed` (row indices) plus the rows `added_x`
  // with targets `added_y`; nullopt when that system is (nearly) singular: refit it instead.
  std::optional<Eigen::VectorXd> changed(const std::vector<Eigen::Index>& removed, const Eigen::MatrixXd& added_x,
                                         const Eigen::VectorXd& added_y) const;

 private:
  Eigen::VectorXd y_, scale_, z_, beta_;
  Eigen::MatrixXd q1_, r11_;
  std::vector<Eigen::Index> kept_;  // natural column index of each pivoted, kept coordinate
};

}  // namespace volperf::model
