#pragma once
// Internals shared by the OLS fit, its diagnostics and the leave-one-out shortcuts.
#include <Eigen/Core>
#include <Eigen/QR>
#include <string>
#include <vector>

#include "model/ols.hpp"

namespace volperf::model::detail {

// The system actually solved: scaled columns (intercept first when fitted), demeaned within groups
// when absorbing.
struct Problem {
  Eigen::MatrixXd design;
  Eigen::VectorXd target;
  Eigen::VectorXd scale;  // design column j = original column j / scale[j]
  bool intercept = false, absorbing = false;
  std::vector<int> group;
  std::vector<int> group_rows;
  Eigen::VectorXd group_mean_y;
  Eigen::MatrixXd group_mean_x;
};

struct Solution {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  Eigen::Index rank = 0;
  Eigen::VectorXd beta;      // scaled coordinates, natural column order, aliased columns 0
  Eigen::VectorXd residual;  // target - design * beta, refined with beta
  // Basic least-squares solution for another right-hand side with the same factors.
  Eigen::VectorXd coefficients_for(const Eigen::VectorXd& rhs) const;
};

Problem prepare(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const OlsOptions& options);
Solution solve(const Problem& problem);
// The first rank columns of Q: an orthonormal basis of the fitted column space (rows = hat factors).
Eigen::MatrixXd thin_q(const Solution& solution);

double condition_number(const Solution& solution);
std::vector<std::string> diagnose(const Eigen::MatrixXd& x, const Problem& problem, const Solution& solution,
                                  const std::vector<std::string>& names, double condition_number);

// PairLoo's r x r systems: up to this rank on the stack (wider fits are refitted by its callers), and
// their solve, which refuses a reciprocal condition that may be below pair_pinned (ols_pair_solve.cpp).
// 64, not 32: a 50-level architecture term is rank 50 or more, and refitting every outer fold of such a
// design cost 3x the pair systems (pooled-loglog at 200 GPUs x 20 workloads: 36.8 s -> 11.6 s). The
// batched systems then hold 4 x 64 x 64 doubles (128 KiB) on the stack.
constexpr int pair_max_rank = 64;
// As in ols_loo.cpp: a reciprocal condition below this means the pair pins a coefficient down.
constexpr double pair_pinned = 1e-8;
bool solve_spd(int r, const double* m, const double* v, double* z);
// The same for spd_lanes systems at once, interleaved (ols_pair_solve.cpp), with solve_spd's answer per system.
constexpr int spd_lanes = 4;
void solve_spd_lanes(int r, const double* m, const double* v, double* z, bool* ok);

}  // namespace volperf::model::detail
