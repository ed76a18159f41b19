// Warnings that tell a user which columns the data cannot separate, and how many digits survive.
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "model/ols_detail.hpp"

namespace volperf::model::detail {

using Eigen::Index;
using Eigen::MatrixXd;

namespace {

// Beyond this the scaled design leaves fewer than ~8 of double's 16 digits in the coefficients.
constexpr double ill_conditioned = 1e8;

std::string quoted_list(const std::vector<std::string>& names, const std::set<Index>& which) {
  std::string s;
  for (Index j : which) s += (s.empty() ? "'" : ", '") + names[j] + "'";
  return s;
}

std::string scientific(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

MatrixXd full_r(const Solution& s) {
  const Index p = s.qr.cols();
  return s.qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
}

// Columns (natural order) that carry weight in a right singular vector of R (permuted coordinates).
std::set<Index> involved(const Solution& s, const Eigen::VectorXd& v) {
  const double largest = v.cwiseAbs().maxCoeff();
  std::set<Index> out;
  for (Index i = 0; i < v.size(); ++i)
    if (std::fabs(v[i]) >= 0.05 * largest) out.insert(s.qr.colsPermutation().indices()[i]);
  return out;
}

}  // namespace

double condition_number(const Solution& s) {
  const Eigen::JacobiSVD<MatrixXd> svd(full_r(s));
  const auto& sv = svd.singularValues();
  if (sv.size() == 0) return 1.0;
  const double smallest = sv[sv.size() - 1];
  return smallest > 0 ? sv[0] / smallest : std::numeric_limits<double>::infinity();
}

std::vector<std::string> diagnose(const MatrixXd& x, const Problem& p, const Solution& s,
                                  const std::vector<std::string>& names, double cond) {
  std::vector<std::string> warnings;
  const Index offset = p.intercept ? 1 : 0, cols = p.design.cols();
  std::set<std::set<Index>> explained;
  for (Index j = 0; j < x.cols(); ++j) {
    const Index d = j + offset;
    const bool constant = x.rows() > 0 && (x.col(j).array() == x(0, j)).all();
    if (p.absorbing && (p.design.col(d).array() == 0).all()) {
      warnings.push_back("column '" + names[d] + "' is constant within every absorbed group: not identifiable");
      explained.insert({d});
    } else if (constant && p.intercept) {
      warnings.push_back("column '" + names[d] + "' is constant: with the intercept its coefficient is not identifiable");
      explained.insert({0, d});
    } else if (constant && x(0, j) == 0) {
      warnings.push_back("column '" + names[d] + "' is all zeros: not identifiable");
      explained.insert({d});
    }
    for (Index i = 0; i < j; ++i)
      if (x.col(i) == x.col(j)) {
        warnings.push_back("column '" + names[d] + "' duplicates column '" + names[i + offset] + "'");
        explained.insert({i + offset, d});
      }
  }

  const Eigen::JacobiSVD<MatrixXd> svd(full_r(s), Eigen::ComputeFullV);
  if (s.rank < cols) {
    for (Index k = s.rank; k < cols; ++k) {
      const auto set = involved(s, svd.matrixV().col(k));
      if (!explained.count(set) && set.size() > 1)
        warnings.push_back("columns " + quoted_list(names, set) + " are collinear");
    }
    std::set<Index> dropped;
    for (Index i = s.rank; i < cols; ++i) dropped.insert(s.qr.colsPermutation().indices()[i]);
    warnings.push_back("rank " + std::to_string(s.rank) + " of " + std::to_string(cols) + ": the coefficient" +
                       (dropped.size() > 1 ? "s of " : " of ") + quoted_list(names, dropped) +
                       " cannot be identified (not estimated: 'aliased' in the table, null in --json)");
  } else if (cond >= ill_conditioned) {
    const auto set = involved(s, svd.matrixV().col(cols - 1));
    const int digits = std::max(0, int(std::floor(16 - std::log10(cond))));
    warnings.push_back("condition number " + scientific(cond) + " of the scaled design: columns " +
                       quoted_list(names, set) + " are nearly collinear; coefficients may carry only about " +
                       std::to_string(digits) + " significant digits");
  }
  return warnings;
}

}  // namespace volperf::model::detail
