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

  // changed() in parts, for callers that sum the same changes many times over (nearest-gpu's pairs of
  // left-out GPUs): a change in z coordinates, summed into I - removed + added and Q^T y.
  struct Change {
    Eigen::MatrixXd gram;  // r x r: sum of u u^T over the rows
    Eigen::VectorXd rhs;   // r: sum of u y
    Eigen::Index rows = 0;
  };
  Change base_rows(const std::vector<Eigen::Index>& rows) const;                    // u: rows of the thin Q
  Change new_rows(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) const;       // u = R^-T x (scaled, kept)
  Eigen::Index rank() const { return Eigen::Index(kept_.size()); }
  const Eigen::VectorXd& z() const { return z_; }
  // The coefficients of the system m z = rhs (m = I - removed grams + added grams, rhs = z() - removed
  // + added; r x r, column-major); nullopt when it is (nearly) singular.
  std::optional<Eigen::VectorXd> solve(const Eigen::MatrixXd& m, const Eigen::VectorXd& rhs) const;
  std::optional<Eigen::VectorXd> solve(const double* m, const double* rhs) const;

 private:
  Eigen::VectorXd from_z(const Eigen::VectorXd& z) const;  // coefficients in original units

  Eigen::VectorXd y_, scale_, z_, beta_;
  Eigen::MatrixXd q1_, r11_;
  std::vector<Eigen::Index> kept_;  // natural column index of each pivoted, kept coordinate
};

}  // namespace volperf::model
