#pragma once
// Helpers for the [model] tests: NIST-style digit counts and reading the NIST CSV files.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/csv.hpp"

namespace volperf::test {

// NIST's log relative error: the number of significant digits two values share (capped at 15).
// A certified zero is compared absolutely.
inline double digits(double estimate, double certified) {
  const double err = certified == 0 ? std::fabs(estimate) : std::fabs(estimate - certified) / std::fabs(certified);
  if (err == 0) return 15;
  return std::min(15.0, -std::log10(err));
}

struct Regression {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::vector<std::string> names;
};

// A CSV whose first column is the target and the others are regressors.
inline Regression read_regression(const std::string& path) {
  const auto table = csv::Table::read(path);
  Regression r;
  const auto n = Eigen::Index(table.size()), k = Eigen::Index(table.header().size()) - 1;
  r.x.resize(n, k);
  r.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& row = table.rows()[std::size_t(i)];
    r.y[i] = table.number(row, 0);
    for (Eigen::Index j = 0; j < k; ++j) r.x(i, j) = table.number(row, std::size_t(j + 1));
  }
  r.names.assign(table.header().begin() + 1, table.header().end());
  return r;
}

}  // namespace volperf::test
