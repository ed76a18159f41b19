#pragma once
// Ordinary least squares that is honest about what the data can resolve. Columns are scaled by powers
// of two (exact in binary) to unit norm and solved with Eigen's column-pivoting Householder QR, never
// the normal equations; one step of iterative refinement with long-double residuals recovers the
// digits a badly conditioned polynomial design loses. Rank, the condition number of the scaled design
// and warnings that name constant, duplicated and (nearly) collinear columns come with every fit.
//
// Leave-one-out needs no refits: the hat-matrix diagonal gives e_i / (1 - h_ii) per row, and a block
// (Woodbury) form of the same identity leaves out a whole group of rows (one GPU, one volume) at the
// cost of a small r x r solve per group. Rows or groups without which a coefficient is unidentifiable
// (h_ii ~ 1) are refitted instead.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace volperf::model {

struct OlsOptions {
  bool intercept = true;
  // Optional group id per row (0..G-1): every group gets its own intercept, absorbed by demeaning
  // within groups (Frisch-Waugh-Lovell), so thousands of fixed effects cost nothing. Replaces the
  // common intercept.
  std::vector<int> absorb;
  // Standard errors, leverage, condition number and warnings; a caller that uses only coefficients and
  // residuals (the cross-validation's many fold fits) turns them off.
  bool diagnostics = true;
};

struct OlsFit {
  std::vector<std::string> names;   // "(intercept)" first when fitted, then the columns as given
  Eigen::VectorXd coefficients;     // original units; a coefficient the data cannot identify is 0
  Eigen::VectorXd std_errors;       // NaN where aliased or without residual degrees of freedom
  std::vector<bool> aliased;        // dropped by the rank decision
  Eigen::VectorXd group_effects;    // per absorbed group, when OlsOptions::absorb was given
  Eigen::Index rows = 0, rank = 0, df_residual = 0;
  double residual_sd = 0;           // NaN without residual degrees of freedom
  double r_squared = 0;             // 1 - RSS / TSS (TSS about the mean, or about the group means)
  double condition_number = 0;      // of the scaled design (with the intercept column); inf if singular
  std::vector<std::string> warnings;
  Eigen::VectorXd fitted, residuals, leverage;  // leverage: the hat-matrix diagonal

  // Prediction for one row of the columns as given (no intercept entry); group for absorbed fits.
  double predict(const Eigen::Ref<const Eigen::RowVectorXd>& x, int group = -1) const;
};

// Fits y on the columns of x. names label the columns (size x.cols()). Throws std::invalid_argument
// for mismatched sizes, non-finite values or fewer rows than coefficients; callers turn that into
// their own input error with file and line.
OlsFit fit_ols(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, std::vector<std::string> names,
               const OlsOptions& options = {});

// Leave-one-out predictions for every row: the prediction of row i by the fit without row i.
// NaN where no such prediction exists (the row's absorbed group has no other row).
Eigen::VectorXd loo_predictions(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const OlsOptions& options = {});

// Leave-one-group-out predictions: each row predicted by the fit without all rows of its group
// (groups: one id per row; a negative id is never left out and gets NaN). NaN where no prediction exists.
Eigen::VectorXd group_loo_predictions(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                      const std::vector<int>& groups, const OlsOptions& options = {});
// The same by refitting without each group from scratch: the reference the shortcut is tested against.
Eigen::VectorXd group_refit_predictions(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                        const std::vector<int>& groups, const OlsOptions& options = {});

}  // namespace volperf::model
