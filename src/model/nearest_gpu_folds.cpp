// nearest-gpu's inner leave-one-GPU-out without refits from scratch. Leaving out training device e
// changes the correction's pair table in few rows: e's own pairs go, the pairs anchored on e go, and
// the devices whose nearest neighbour e was are re-paired with their second nearest. So the
// correction of every inner fold is a rank update of one fit (UpdatableLs), neighbours come from an
// order of all devices computed once per cross-validation, and a full report costs O(n^2) in devices
// instead of the O(n^4) of refitting every inner fold with fresh neighbour searches.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/stats.hpp"
#include "model/features.hpp"
#include "model/linear_model.hpp"
#include "model/nearest_gpu.hpp"
#include "model/ols.hpp"
#include "model/ols_update.hpp"

namespace volperf::model::nearest {

using Eigen::Index;

std::shared_ptr<const Shared> make_shared_part(const Dataset& data) {
  auto s = std::make_shared<Shared>();
  const int n = int(data.devices.size());
  s->order.resize(std::size_t(n));
  for (int a = 0; a < n; ++a) {
    std::vector<std::pair<double, int>> scored;
    for (int b = 0; b < n; ++b)
      if (b != a) scored.push_back({neighbour_score(data.devices[std::size_t(a)], data.devices[std::size_t(b)]), b});
    std::sort(scored.begin(), scored.end(), [&](const auto& x, const auto& y) {
      if (x.first != y.first) return x.first < y.first;
      return data.devices[std::size_t(x.second)].key < data.devices[std::size_t(y.second)].key;
    });
    for (const auto& [score, b] : scored) s->order[std::size_t(a)].push_back(b);
  }
  for (const auto& f : correction_pool) {
    Eigen::MatrixXd m(n, Index(data.workloads.size()));
    for (int d = 0; d < n; ++d)
      for (std::size_t w = 0; w < data.workloads.size(); ++w)
        m(d, Index(w)) = numeric_feature(f, data.devices[std::size_t(d)], data.workloads[w]);
    s->feature.push_back(std::move(m));
  }
  return s;
}

Table make_table(const Dataset& data, const std::vector<std::size_t>& rows) {
  Table t;
  t.in_train.assign(data.devices.size(), 0);
  std::vector<char> workload_used(data.workloads.size(), 0);
  for (std::size_t r : rows) t.in_train[std::size_t(data.rows[r].device)] = 1, workload_used[std::size_t(data.rows[r].workload)] = 1;
  for (std::size_t d = 0; d < data.devices.size(); ++d)
    if (t.in_train[d]) t.devices.push_back(int(d));
  std::sort(t.devices.begin(), t.devices.end(),
            [&](int a, int b) { return data.devices[std::size_t(a)].key < data.devices[std::size_t(b)].key; });
  for (std::size_t w = 0; w < data.workloads.size(); ++w)
    if (workload_used[w]) t.workloads.push_back(int(w));
  std::sort(t.workloads.begin(), t.workloads.end(), [&](int a, int b) {
    return workload_key(data.workloads[std::size_t(a)]) < workload_key(data.workloads[std::size_t(b)]);
  });
  std::vector<int> column(data.workloads.size(), -1);
  for (std::size_t i = 0; i < t.workloads.size(); ++i) column[std::size_t(t.workloads[i])] = int(i);
  t.log_ms = Eigen::MatrixXd::Constant(Index(data.devices.size()), Index(t.workloads.size()), missing);
  for (std::size_t r : rows) {
    const auto& o = data.rows[r];
    t.log_ms(o.device, column[std::size_t(o.workload)]) = std::log(o.time_ms);
  }
  return t;
}

int Pairs::anchor(int b, int skip) const {
  for (int a : s.order[std::size_t(b)])
    if (t.in_train[std::size_t(a)] && a != skip) return a;
  return -1;
}

void Pairs::add(int b, int a, std::vector<Pair>& out) const {
  if (a < 0) return;
  for (int w = 0; w < int(t.workloads.size()); ++w) {
    if (!present(b, w) || !present(a, w)) continue;
    bool finite = true;
    for (std::size_t j = 0; j < corr.size(); ++j) finite = finite && std::isfinite(feature(j, b, w) - feature(j, a, w));
    if (finite) out.push_back({b, a, w});
  }
}

void Pairs::row(const Pair& p, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> x, double& y) const {
  for (std::size_t j = 0; j < corr.size(); ++j) x[Index(j)] = feature(j, p.b, p.w) - feature(j, p.a, p.w);
  y = t.log_ms(p.b, p.w) - t.log_ms(p.a, p.w);
}

Eigen::VectorXd Pairs::refit(const std::vector<const Pair*>& pairs) const {
  const Index k = Index(corr.size());
  if (Index(pairs.size()) < k) return Eigen::VectorXd::Zero(k);
  Eigen::MatrixXd x(Index(pairs.size()), k);
  Eigen::VectorXd y(x.rows());
  for (Index i = 0; i < x.rows(); ++i) row(*pairs[std::size_t(i)], x.row(i), y[i]);
  OlsOptions o;
  o.intercept = false;
  o.diagnostics = false;  // the coefficients only
  return fit_ols(x, y, std::vector<std::string>(std::size_t(k), "c"), o).coefficients;
}

double Pairs::predict(int e, int w, const Eigen::VectorXd& theta, int skip) const {
  for (int a : s.order[std::size_t(e)]) {
    if (!t.in_train[std::size_t(a)] || a == skip || !present(a, w)) continue;
    double value = t.log_ms(a, w);
    for (std::size_t j = 0; j < corr.size(); ++j) value += (feature(j, e, w) - feature(j, a, w)) * theta[Index(j)];
    return value;
  }
  return missing;
}

Held fast_score(const Table& t, const Shared& s, const std::vector<int>& corr, Eigen::VectorXd* theta_out,
                double* r2) {
  const Pairs pairs{t, s, corr};
  const Index k = Index(corr.size());
  const std::size_t n = s.order.size();
  std::vector<int> first(n, -1);
  std::vector<std::vector<int>> anchored_on(n);  // training devices whose nearest training device is d
  std::vector<Pair> base, alternative;
  std::vector<std::vector<Index>> base_rows_of(n), alternative_rows_of(n);
  for (int b : t.devices) {
    first[std::size_t(b)] = pairs.anchor(b, -1);
    if (first[std::size_t(b)] < 0) continue;
    anchored_on[std::size_t(first[std::size_t(b)])].push_back(b);
    const std::size_t before = base.size(), alt_before = alternative.size();
    pairs.add(b, first[std::size_t(b)], base);
    pairs.add(b, pairs.anchor(b, first[std::size_t(b)]), alternative);
    for (std::size_t i = before; i < base.size(); ++i) {
      base_rows_of[std::size_t(b)].push_back(Index(i));
      base_rows_of[std::size_t(base[i].a)].push_back(Index(i));
    }
    for (std::size_t i = alt_before; i < alternative.size(); ++i) alternative_rows_of[std::size_t(b)].push_back(Index(i));
  }
  std::unique_ptr<UpdatableLs> ls;
  if (k > 0 && Index(base.size()) >= k) {
    Eigen::MatrixXd x(Index(base.size()), k);
    Eigen::VectorXd y(x.rows());
    for (Index i = 0; i < x.rows(); ++i) pairs.row(base[std::size_t(i)], x.row(i), y[i]);
    ls = std::make_unique<UpdatableLs>(x, y);
  }
  const Eigen::VectorXd full = k == 0 ? Eigen::VectorXd() : ls ? ls->coefficients() : Eigen::VectorXd::Zero(k);
  if (theta_out) *theta_out = full;

  Held held;
  for (int e : t.devices) {
    Eigen::VectorXd theta = full;
    if (k > 0) {
      // Without e: its pairs and those anchored on it go; the devices it anchored take their second nearest.
      std::vector<Index> removed = base_rows_of[std::size_t(e)];
      std::vector<Index> added;
      for (int b : anchored_on[std::size_t(e)])
        added.insert(added.end(), alternative_rows_of[std::size_t(b)].begin(), alternative_rows_of[std::size_t(b)].end());
      const Index count = Index(base.size()) - Index(removed.size()) + Index(added.size());
      std::optional<Eigen::VectorXd> updated;
      if (count < k) {
        updated = Eigen::VectorXd::Zero(k);
      } else if (ls) {
        Eigen::MatrixXd ax(Index(added.size()), k);
        Eigen::VectorXd ay(ax.rows());
        for (Index i = 0; i < ax.rows(); ++i) pairs.row(alternative[std::size_t(added[std::size_t(i)])], ax.row(i), ay[i]);
        updated = ls->changed(removed, ax, ay);
      }
      if (!updated) {  // singular after the change, or too few base pairs for an update: refit
        std::vector<char> gone(base.size(), 0);
        for (Index i : removed) gone[std::size_t(i)] = 1;
        std::vector<const Pair*> kept;
        for (std::size_t i = 0; i < base.size(); ++i)
          if (!gone[i]) kept.push_back(&base[i]);
        for (Index i : added) kept.push_back(&alternative[std::size_t(i)]);
        updated = pairs.refit(kept);
      }
      theta = *updated;
    }
    for (int w = 0; w < int(t.workloads.size()); ++w) {
      if (!pairs.present(e, w)) continue;
      held.predicted.push_back(std::exp(pairs.predict(e, w, theta)));
      held.measured.push_back(std::exp(t.log_ms(e, w)));
    }
  }
  if (r2) {
    std::vector<double> measured, fitted;  // log ms, as NearestGpu::in_sample_r2
    for (int b : t.devices)
      for (int w = 0; w < int(t.workloads.size()); ++w) {
        if (!pairs.present(b, w)) continue;
        const double p = std::exp(pairs.predict(b, w, full));
        if (!std::isfinite(p)) continue;
        measured.push_back(t.log_ms(b, w));
        fitted.push_back(std::log(p));
      }
    *r2 = stats::r_squared(measured, fitted);
  }
  return held;
}

}  // namespace volperf::model::nearest
