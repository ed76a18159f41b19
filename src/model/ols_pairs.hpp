#pragma once
// Leave two groups out of one fit: the nested cross-validation's inner folds without refits.
//
// An outer fold holds out group d, its inner fold then holds out group e of the rest, so every inner
// prediction comes from the fit without d and e. One QR of all rows of the cross-validation (scaled
// columns, the fit_ols problem) serves every such pair: the block identity of ols_loo.cpp with
// G = d + e, r_G = (I - H_GG)^-1 e_G, reduced by Woodbury to an r x r Cholesky per pair whose parts
// (the rows of Q summed per group and per absorbed effect) are computed once per group. A pair whose
// system is (nearly) singular - a categorical level only d or e has, a coefficient pinned by them - is
// not answered: the caller refits that outer fold's inner folds instead.
#include <Eigen/Core>
#include <vector>

#include "model/ols.hpp"

namespace volperf::model {

class PairLoo {
 public:
  // x, y: every row of the cross-validation; fold: the group of each row (negative: never held out);
  // options as for fit_ols (absorbed effect ids). Throws std::invalid_argument for non-finite data.
  PairLoo(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const std::vector<int>& fold,
          const OlsOptions& options = {});

  // Writes into predictions[i] (i: a row of x) the prediction of every row of group `inner` by the fit
  // without the rows of groups `outer` and `inner` (NaN where its absorbed effect has no row left).
  // False, writing nothing, when that system is (nearly) singular or a group is unknown.
  bool predict(int outer, int inner, Eigen::VectorXd& predictions) const;
  // The same for every group but `outer`: an outer fold's inner folds. False when any is refused
  // (what was written is then meaningless).
  bool predict_all(int outer, Eigen::VectorXd& predictions) const;
  // The groups that have rows (ascending).
  const std::vector<int>& groups() const { return ids_; }
  Eigen::Index rows() const { return y_.size(); }
  Eigen::Index rank() const { return rank_; }  // of the fit of all rows

 private:
  struct Group {
    std::vector<Eigen::Index> rows;
    std::vector<int> slot;          // each row's entry in touched
    std::vector<int> touched;       // absorbed effects this group has rows of (ascending)
    std::vector<int> count;         // its rows of each
    std::vector<double> sums;       // r x touched, column-major: Q rows summed per absorbed effect
    std::vector<double> residuals;  // residuals summed per absorbed effect
    std::vector<double> gram;       // r x r, column-major: sum of u u^T over its rows
    std::vector<double> ue;         // sum of u e over its rows
  };
  const Group* find(int id) const;
  bool pair(const Group& outer, const Group& inner, Eigen::VectorXd& predictions) const;
  bool complete_all(const Group& outer, Eigen::VectorXd& predictions) const;
  void prepare_complete();
  int index_of(int id) const;  // into groups_ or single_row_, -1 where absent
  bool single_row(Eigen::Index row, Eigen::VectorXd& predictions) const;
  bool single_rows(Eigen::Index outer_row, Eigen::Index row, double hoe, Eigen::VectorXd& predictions) const;

  Eigen::Index rank_ = 0;
  bool absorbing_ = false;
  bool single_rows_ = true;  // every group one row and no absorbed effects: 2 x 2 systems
  std::vector<Eigen::Index> single_row_;  // then each group's row, in group order (and no groups_)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> q1_;  // rows of the thin Q
  Eigen::VectorXd y_, residual_, hat_;  // hat_: each row's hat value (its Q row's squared norm)
  std::vector<int> absorbed_rows_;  // rows of each absorbed effect
  std::vector<int> ids_;
  std::vector<int> dense_;          // group id -> index into groups_, -1 where absent
  std::vector<Group> groups_;
  // Complete designs (every group has the same rows of every absorbed effect, and no effect leaves
  // with a pair): the cross terms of all pairs with one outer group are one matrix product.
  bool complete_ = false;
  Eigen::VectorXd weight_;                       // per effect: 1 / (rows left without a pair)
  std::vector<Eigen::MatrixXd> a_;               // per group: gram + X W X^T
  std::vector<Eigen::VectorXd> b_;               // per group: ue + X W E
  Eigen::MatrixXd xt_, eall_;                    // effects x (groups * r): X^T side by side; effects x groups: E
  Eigen::VectorXd c_tilde_;                      // e + w E of its group
  std::vector<Eigen::MatrixXd> group_u_;         // per group: u + w x of its rows (rows x r)
};

}  // namespace volperf::model
