#pragma once
// Non-negative least squares (Lawson & Hanson 1974, "Solving Least Squares Problems", ch. 23): the active
// set method, whose unconstrained sub-problems on the free columns are solved by the project's OLS
// (column scaling, pivoting QR), never by normal equations. With non-negative features and coefficients
// a model's predictions cannot be negative: the "non-negative form" of §4.3's fix.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/ols.hpp"

namespace volperf::model {

struct NnlsFit {
  Eigen::VectorXd coefficients;  // >= 0, one per column
  std::vector<bool> free;        // the column ended in the passive set (coefficient > 0)
  OlsFit passive;         // the final OLS on the free columns (standard errors, rank, conditioning)
  int iterations = 0;
  // The Kuhn-Tucker conditions held when the active-set loop stopped; false when it ran out of its
  // iteration budget (the coefficients are then feasible but may not be the minimum).
  bool converged = false;
};

// Minimises |a x - y| subject to x >= 0. No implicit intercept: pass a column of ones for one.
// Throws std::invalid_argument for mismatched sizes or non-finite data.
NnlsFit fit_nnls(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, const std::vector<std::string>& names);

}  // namespace volperf::model
