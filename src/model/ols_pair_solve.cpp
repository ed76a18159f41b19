// PairLoo's r x r systems (ols_pairs.cpp, ols_pairs_complete.cpp): one Cholesky solve for one system
// or several side by side.
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "model/ols_detail.hpp"

namespace volperf::model::detail {

namespace {
constexpr double pinned = pair_pinned;
constexpr int max_rank = pair_max_rank;
}  // namespace

// Solves m z = v for the symmetric r x r matrix m = I - K (lower triangle, column-major; K positive
// semidefinite with eigenvalues at most 1, so m's are at most 1) by Cholesky, for L systems side by
// side (entry (i, j) of system q at m[(i + j r) L + q], v and z alike): the same operations in the same
// order for each, so one system alone (L = 1, solve_spd) and the same system among others
// (solve_spd_lanes) give the same bits, while the systems' chains of dependent operations (a Cholesky
// of a small matrix is little else) overlap instead of waiting for each other. ok[q] false where
// system q is not positive definite or its smallest eigenvalue may be below `pinned`: 1 / ||L^-1||_F^2
// bounds it from below, so this refuses at least every system whose reciprocal condition is below
// `pinned`. That bound costs an inverse of L; where trace K < 1/2 it is not needed: the smallest
// eigenvalue of m is then above 1/2 (K's largest is below its trace), so the bound is above
// 1 / (2 r), far from `pinned`. An inner fold's pair of groups is a few dozen rows of thousands, so
// trace K is small almost always.
template <int L, int R>  // L systems; R > 0: the rank known at compile time, so loops unroll; 0: rank
void spd_lanes_of(int rank, const double* m, const double* v, double* z, bool* ok) {
  const int r = R > 0 ? R : rank;
  using Lane = Eigen::Array<double, L, 1>;  // one entry of every system: packet operations
  const auto at = [](const double* p, int index) { return Eigen::Map<const Lane>(p + index * L); };
  constexpr int n = R > 0 ? R : max_rank;
  Lane l[n * n], li[n * n];
  Eigen::Array<bool, L, 1> good = Eigen::Array<bool, L, 1>::Constant(true);
  Lane trace_k = Lane::Constant(r);
  for (int j = 0; j < r; ++j) {
    trace_k -= at(m, j + j * r);
    Lane s = at(m, j + j * r);
    for (int k = 0; k < j; ++k) s -= l[j + k * r] * l[j + k * r];
    good = good && s > 0;
    // s itself wherever it is positive (a failed system's lane computes on, to be discarded).
    const Lane d = s.max(std::numeric_limits<double>::denorm_min()).sqrt(), inverse = 1 / d;
    l[j + j * r] = d;
    li[j + j * r] = inverse;
    for (int i = j + 1; i < r; ++i) {
      Lane t = at(m, i + j * r);
      for (int k = 0; k < j; ++k) t -= l[i + k * r] * l[j + k * r];
      l[i + j * r] = t * inverse;
    }
  }
  for (int q = 0; q < L; ++q) ok[q] = good[q];
  if (!(trace_k < 0.5).all()) {
    Lane frobenius = Lane::Zero();
    for (int j = 0; j < r; ++j) {
      frobenius += li[j + j * r] * li[j + j * r];
      for (int i = j + 1; i < r; ++i) {
        Lane t = Lane::Zero();
        for (int k = j; k < i; ++k) t -= l[i + k * r] * li[k + j * r];
        li[i + j * r] = t * li[i + i * r];
        frobenius += li[i + j * r] * li[i + j * r];
      }
    }
    for (int q = 0; q < L; ++q)
      ok[q] = ok[q] && (trace_k[q] < 0.5 || r == 0 || 1 / frobenius[q] > pinned);
  }
  Lane w[n];
  for (int i = 0; i < r; ++i) {
    Lane t = at(v, i);
    for (int k = 0; k < i; ++k) t -= l[i + k * r] * w[k];
    w[i] = t * li[i + i * r];
  }
  Lane zl[n];
  for (int i = r - 1; i >= 0; --i) {
    Lane t = w[i];
    for (int k = i + 1; k < r; ++k) t -= l[k + i * r] * zl[k];
    zl[i] = t * li[i + i * r];
    Eigen::Map<Lane>(z + i * L) = zl[i];
  }
}

bool solve_spd(int r, const double* m, const double* v, double* z) {
  bool ok = false;
  spd_lanes_of<1, 0>(r, m, v, z, &ok);
  return ok;
}

void solve_spd_lanes(int r, const double* m, const double* v, double* z, bool* ok) {
  switch (r) {
    case 1: return spd_lanes_of<spd_lanes, 1>(r, m, v, z, ok);
    case 2: return spd_lanes_of<spd_lanes, 2>(r, m, v, z, ok);
    case 3: return spd_lanes_of<spd_lanes, 3>(r, m, v, z, ok);
    case 4: return spd_lanes_of<spd_lanes, 4>(r, m, v, z, ok);
    case 5: return spd_lanes_of<spd_lanes, 5>(r, m, v, z, ok);
    case 6: return spd_lanes_of<spd_lanes, 6>(r, m, v, z, ok);
    case 7: return spd_lanes_of<spd_lanes, 7>(r, m, v, z, ok);
    case 8: return spd_lanes_of<spd_lanes, 8>(r, m, v, z, ok);
    case 9: return spd_lanes_of<spd_lanes, 9>(r, m, v, z, ok);
    case 10: return spd_lanes_of<spd_lanes, 10>(r, m, v, z, ok);
    default: return spd_lanes_of<spd_lanes, 0>(r, m, v, z, ok);
  }
}

}  // namespace volperf::model::detail
