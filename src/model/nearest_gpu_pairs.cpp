// nearest-gpu's inner leave-one-GPU-out of every outer fold from one pair table of all GPUs (TwoOut in
// nearest_gpu.hpp). fast_score answers one outer fold with one fit and a rank update per inner fold;
// here one fit of all GPUs serves every (outer, inner) pair, so scoring a correction in an outer fold
// costs O(n) small solves instead of a new pair table and QR, and a full report stays O(n^2) in GPUs
// with a far smaller constant.
#include <algorithm>
#include <cmath>

#include "model/nearest_gpu.hpp"
#include "model/ols_update.hpp"

namespace volperf::model::nearest {

using Eigen::Index;

constexpr Index max_rank = 8;  // corrections of up to 3 terms; wider ones are refitted

struct TwoOut::Impl {
  std::shared_ptr<const Table> t;
  std::shared_ptr<const Shared> s;
  std::vector<int> corr;
  Index k = 0;
  std::unique_ptr<UpdatableLs> ls;  // every GPU paired with its nearest: the base of every change
  Index base_count = 0;
  // By data device index: its nearest, second and third nearest GPU of the table (-1: none), and the
  // change of its pairs with each (near[0]: base rows to remove, near[1], near[2]: rows to add).
  std::vector<int> near[3];
  std::vector<UpdatableLs::Change> block[3];
  std::vector<std::vector<int>> anchored_on;  // GPUs whose nearest is d
  Eigen::MatrixXd ms;                         // exp(log_ms), once instead of in every outer fold

  Pairs pairs() const { return Pairs{*t, *s, corr}; }
  // The nearest GPU of b that is neither d nor e.
  int anchor_without(int b, int d, int e) const {
    for (int a : s->order[std::size_t(b)])
      if (t->in_train[std::size_t(a)] && a != d && a != e) return a;
    return -1;
  }
  Eigen::VectorXd refit(int d, int e) const {
    const Pairs p = pairs();
    std::vector<Pair> kept;
    for (int b : t->devices)
      if (b != d && b != e) p.add(b, anchor_without(b, d, e), kept);
    std::vector<const Pair*> refs;
    for (const auto& q : kept) refs.push_back(&q);
    return p.refit(refs);
  }
  // The correction fitted without GPUs d and e: the base fit less their pairs and those anchored on
  // them, plus the re-anchored GPUs' pairs with their next nearest.
  Eigen::VectorXd theta(int d, int e) const {
    if (k == 0) return {};
    if (!ls) return refit(d, e);
    const Index r = ls->rank();
    if (r > max_rank) return refit(d, e);
    double m[max_rank * max_rank], rhs[max_rank];  // r x r, column-major: I - removed + added, and Q^T y likewise
    for (Index j = 0; j < r * r; ++j) m[j] = j % (r + 1) == 0;
    for (Index j = 0; j < r; ++j) rhs[j] = ls->z()[j];
    Index count = base_count;
    auto change = [&](const UpdatableLs::Change& c, int sign) {
      if (!c.rows) return;
      const double* g = c.gram.data();
      for (Index j = 0; j < r * r; ++j) m[j] += sign * g[j];
      for (Index j = 0; j < r; ++j) rhs[j] += sign * c.rhs[j];
      count += sign * c.rows;
    };
    for (int x : {d, e}) {
      change(block[0][std::size_t(x)], -1);
      for (int b : anchored_on[std::size_t(x)]) {
        if (b == d || b == e) continue;
        change(block[0][std::size_t(b)], -1);
        const int j = near[1][std::size_t(b)] != d && near[1][std::size_t(b)] != e ? 1 : 2;
        change(block[j][std::size_t(b)], +1);
      }
    }
    if (count < k) return Eigen::VectorXd::Zero(k);
    if (auto solved = ls->solve(m, rhs)) return std::move(*solved);
    return refit(d, e);  // (nearly) singular without d and e
  }
};

TwoOut::TwoOut(std::shared_ptr<const Table> all, std::shared_ptr<const Shared> shared, std::vector<int> correction)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  i.t = std::move(all), i.s = std::move(shared), i.corr = std::move(correction);
  i.k = Index(i.corr.size());
  i.ms = i.t->log_ms.array().unaryExpr([](double v) { return std::exp(v); });  // std::exp, as before
  const std::size_t n = i.s->order.size();
  for (auto& v : i.near) v.assign(n, -1);
  i.anchored_on.resize(n);
  for (int b : i.t->devices) {
    int j = 0;
    for (int a : i.s->order[std::size_t(b)])
      if (i.t->in_train[std::size_t(a)] && j < 3) i.near[j++][std::size_t(b)] = a;
    if (i.near[0][std::size_t(b)] >= 0) i.anchored_on[std::size_t(i.near[0][std::size_t(b)])].push_back(b);
  }
  if (i.k == 0) return;
  const Pairs p = i.pairs();
  std::vector<Pair> base;
  std::vector<std::pair<std::size_t, std::size_t>> range(n, {0, 0});  // each GPU's base rows
  for (int b : i.t->devices) {
    const std::size_t before = base.size();
    p.add(b, i.near[0][std::size_t(b)], base);
    range[std::size_t(b)] = {before, base.size()};
  }
  i.base_count = Index(base.size());
  if (i.base_count < i.k) return;  // every fold refitted (zero where it has too few pairs)
  auto rows_of = [&](const std::vector<Pair>& pairs, Eigen::MatrixXd& x, Eigen::VectorXd& y) {
    x.resize(Index(pairs.size()), i.k), y.resize(x.rows());
    for (Index r = 0; r < x.rows(); ++r) p.row(pairs[std::size_t(r)], x.row(r), y[r]);
  };
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  rows_of(base, x, y);
  i.ls = std::make_unique<UpdatableLs>(x, y);
  for (auto& v : i.block) v.resize(n);
  for (int b : i.t->devices) {
    std::vector<Index> own;
    for (std::size_t r = range[std::size_t(b)].first; r < range[std::size_t(b)].second; ++r) own.push_back(Index(r));
    i.block[0][std::size_t(b)] = i.ls->base_rows(own);
    for (int j : {1, 2}) {
      std::vector<Pair> next;
      p.add(b, i.near[j][std::size_t(b)], next);
      rows_of(next, x, y);
      i.block[j][std::size_t(b)] = i.ls->new_rows(x, y);
    }
  }
}

TwoOut::~TwoOut() = default;

Held TwoOut::held(int outer) const {
  const Impl& i = *impl_;
  const Pairs p = i.pairs();
  Held held;
  held.predicted.reserve(std::size_t(i.t->log_ms.size()));
  held.measured.reserve(std::size_t(i.t->log_ms.size()));
  for (int e : i.t->devices) {
    if (e == outer) continue;
    const Eigen::VectorXd theta = i.theta(outer, e);
    for (int w = 0; w < int(i.t->workloads.size()); ++w) {
      if (!p.present(e, w)) continue;
      held.predicted.push_back(std::exp(p.predict(e, w, theta, outer)));
      held.measured.push_back(i.ms(e, w));
    }
  }
  return held;
}

}  // namespace volperf::model::nearest
