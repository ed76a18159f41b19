// work-rates: the work-based unseen-volume model. On one device a frame costs a launch, a cost per ray
// and a cost per sample, and a sample costs more the less of it neighbouring rays share in the caches:
//   t = launch + per_ray x rays + per_sample x samples + per_sparse_sample x samples x voxels_per_pixel
//       + per_brick x bricks_visited (x voxels_per_pixel) + ...
// with every rate >= 0 (the project's NNLS), so a time is never negative. The work is the kernel's count
// for collected volumes and the brick-grid estimate for a volume that was never rendered.
//
// Where the rows carry their configurations (collected volumes), the rates are fitted on every
// configuration of the training volumes (each with its own work and sampling density, core/footprint.hpp)
// and a volume's time is the mean of its frames' predictions: the mean of the work over a sequence hides
// that one frame's samples cost three times another's (a view whose neighbouring rays read disjoint
// voxels), which is what the volume-mean fit could not see. Without configurations (older databases,
// hand-made data) the fit is on each volume's mean work, where a sample costs more once the working set
// spills a cache level (samples x log2 working set, or samples beyond a cache size W).
// Fitted per device on the training volumes only, each frame weighted by 1 / sqrt(its time) (fit_rates
// says why); the terms are chosen by forward selection scored by nested leave-one-volume-out
// cross-validation on the training volumes, by the RMS of the held-out volumes' log errors.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "model/model_impl.hpp"
#include "model/nnls.hpp"
#include "core/stats.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

struct Point {
  int workload;  // index in the dataset: the unit the inner folds hold out
  FrameWork work;
};

using Frames = std::vector<const FrameWork*>;

bool has_work(const Workload& w) { return std::isfinite(w.rays) && std::isfinite(w.samples) && w.rays >= 0 && w.samples >= 0; }

// "rays", "samples", "bricks_visited"; "samples*vpp" and "bricks_visited*vpp" (scaled by the voxels per
// pixel), "samples*log2(1+vpp)"; "samples*log_ws" (samples x log2 of the working set in KiB, 0 below 1 KiB:
// a sample costs more the more cache levels its bricks spill over) or "samples_uncached>W" (the samples of
// scenes whose working set exceeds W bytes). Every term is >= 0; NaN where its work is not known.
double term_value(const std::string& term, const FrameWork& f) {
  if (term == "rays") return f.rays;
  if (term == "samples") return f.samples;
  if (term == "bricks_visited") return f.bricks_visited;
  if (term == "samples*vpp") return f.samples * f.voxels_per_pixel;
  if (term == "samples*log2(1+vpp)") return f.samples * std::log2(1.0 + f.voxels_per_pixel);
  if (term == "bricks_visited*vpp") return f.bricks_visited * f.voxels_per_pixel;
  if (term == "samples*log_ws")
    return std::isfinite(f.working_set_bytes) ? f.samples * std::log2(std::max(f.working_set_bytes, 1024.0) / 1024.0)
                                        : std::numeric_limits<double>::quiet_NaN();
  const auto gt = term.find('>');
  if (gt == std::string::npos) throw std::invalid_argument("work-rates: unknown term '" + term + "'");
  if (!std::isfinite(f.working_set_bytes)) return std::numeric_limits<double>::quiet_NaN();
  return f.working_set_bytes > std::stod(term.substr(gt + 1)) ? f.samples : 0.0;
}

struct Rates {
  Eigen::VectorXd coefficients;  // launch, then one per term; empty when there was nothing to fit
  bool converged = true;
};

Rates fit_rates(const Frames& frames, const std::vector<std::string>& terms) {
  Rates r;
  const Eigen::Index n = Eigen::Index(frames.size()), k = Eigen::Index(terms.size()) + 1;
  if (n == 0) return r;
  Eigen::MatrixXd a(n, k);
  Eigen::VectorXd y(n);
  std::vector<std::string> names = {"launch"};
  names.insert(names.end(), terms.begin(), terms.end());
  for (Eigen::Index i = 0; i < n; ++i) {
    const FrameWork& f = *frames[std::size_t(i)];
    a(i, 0) = 1.0;
    for (Eigen::Index j = 1; j < k; ++j) {
      const double v = term_value(terms[std::size_t(j - 1)], f);
      a(i, j) = std::isfinite(v) ? v : 0.0;
    }
    y[i] = f.ms;
  }
  // Each frame weighted by 1 / sqrt(its time), between absolute least squares (the heavy frames of the
  // large volumes decide the rates, and a small volume's held-out time came out 70-78 % high in every
  // collection) and relative least squares (each frame's residual over its own time, which cost the large
  // volumes' R^2): the variance of a sum of many independent small costs grows in proportion to it. Chosen
  // on three collections and confirmed on a fourth (docs/measurements.md, "weighted rates").
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = y[i] > 0 ? 1.0 / std::sqrt(y[i]) : 0.0;
    a.row(i) *= w;
    y[i] *= w;
  }
  const NnlsFit fit = fit_nnls(a, y, names);
  r.coefficients = fit.coefficients;
  r.converged = fit.converged;
  return r;
}

double predict_rates(const Rates& r, const std::vector<std::string>& terms, const FrameWork& f) {
  if (r.coefficients.size() == 0) return missing;
  double t = r.coefficients[0];
  for (std::size_t j = 0; j < terms.size(); ++j) {
    const double v = term_value(terms[j], f);
    if (!std::isfinite(v)) return missing;
    t += r.coefficients[Eigen::Index(j + 1)] * v;
  }
  return t;
}

// A volume's time: the mean of its frames' (or the one mean-work point's) predictions, times `scale`.
double predict_volume(const Rates& r, const std::vector<std::string>& terms, const Frames& frames, double scale = 1) {
  if (frames.empty()) return missing;
  double sum = 0;
  for (const FrameWork* f : frames) sum += predict_rates(r, terms, *f);
  return scale * sum / double(frames.size());
}

FrameWork mean_work(const Workload& w) {
  FrameWork f;
  f.rays = w.rays, f.samples = w.samples, f.working_set_bytes = w.working_set;
  return f;
}

class WorkRates : public Model {
 public:
  std::string name() const override { return "work-rates"; }
  std::string description() const override {
    return "per device t = launch + per-ray x rays + per-sample x samples (+ per-sample x voxels per pixel, + per-brick, "
           "+ per-sample x log2 working set), rates >= 0 by NNLS (frames weighted by 1/sqrt(ms)) on the counted work of every "
           "configuration of the other volumes; a volume's time is its frames' mean; terms by nested leave-one-volume-out CV "
           "(RMS log error)";
  }
  std::vector<std::string> feature_set() const override { return {"rays", "samples", "working_set"}; }
  bool handles(Scheme scheme) const override { return scheme == Scheme::UnseenVolume; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext&) override {
    cells_.clear();
    rates_.clear();
    // Frames only when every training row has them: a mix would fit mean-work points, whose sampling
    // density is unknown, beside frames.
    per_frame_ = !rows.empty();
    for (std::size_t r : rows) per_frame_ = per_frame_ && !data.rows[r].frames.empty();
    std::set<double> sets;
    for (std::size_t r : rows) {
      const auto& o = data.rows[r];
      const Workload& w = data.workloads[std::size_t(o.workload)];
      auto& points = cells_[data.devices[std::size_t(o.device)].key];
      if (per_frame_) {
        for (const auto& f : o.frames)
          if (std::isfinite(f.rays) && std::isfinite(f.samples) && std::isfinite(f.ms)) points.push_back({o.workload, f});
        continue;
      }
      if (!has_work(w)) continue;
      FrameWork f = mean_work(w);
      f.ms = o.time_ms;
      points.push_back({o.workload, f});
      if (std::isfinite(w.working_set)) sets.insert(w.working_set);
    }
    std::vector<std::string> candidates = {"rays", "samples"};
    if (per_frame_) {
      for (const char* t : {"bricks_visited", "samples*vpp", "samples*log2(1+vpp)", "bricks_visited*vpp", "samples*log_ws"})
        candidates.push_back(t);
    } else {
      candidates.push_back("samples*log_ws");
      // Cache sizes to try: half-way (geometrically) between consecutive training working sets.
      for (auto it = sets.begin(); it != sets.end() && std::next(it) != sets.end(); ++it)
        candidates.push_back("samples_uncached>" + std::to_string(std::llround(std::sqrt(std::max(1.0, *it) * *std::next(it)))));
    }
    const Selection chosen = forward_select({}, candidates, [&](const std::vector<std::string>& t) { return score(t); }, 3);
    terms_ = chosen.features;
    converged_ = true;
    for (const auto& [key, points] : cells_) {
      rates_[key] = fit_rates(frames_of(points, [](int) { return true; }), terms_);
      converged_ = converged_ && rates_[key].converged;
    }
    train_r2_ = in_sample_r2();
  }

  double predict_ms(const Device& device, const Workload& workload) const override {
    const auto it = rates_.find(device.key);
    if (it == rates_.end()) return missing;
    if (per_frame_) {
      Frames frames;
      for (const auto& f : workload.frames) frames.push_back(&f);
      return predict_volume(it->second, terms_, frames, workload.frames_scale);
    }
    if (!has_work(workload)) return missing;
    return predict_rates(it->second, terms_, mean_work(workload));
  }
  std::vector<std::string> kept_features() const override {
    std::vector<std::string> out = {"launch"};
    out.insert(out.end(), terms_.begin(), terms_.end());
    if (!converged_) out.push_back("(nnls not converged)");
    return out;
  }
  double train_r2() const override { return train_r2_; }

 private:
  // The frames of the points whose workload `keep` accepts.
  template <class Keep>
  static Frames frames_of(const std::vector<Point>& points, Keep keep) {
    Frames out;
    for (const auto& p : points)
      if (keep(p.workload)) out.push_back(&p.work);
    return out;
  }
  static double mean_ms(const Frames& frames) {
    double sum = 0;
    for (const FrameWork* f : frames) sum += f->ms;
    return sum / double(frames.size());
  }
  static std::set<int> workloads_of(const std::vector<Point>& points) {
    std::set<int> out;
    for (const auto& p : points) out.insert(p.workload);
    return out;
  }

  // Leave-one-volume-out inside the training data: each volume's time on a device predicted from that
  // device's other volumes, scored at the unit the outer folds are scored at (the volume's mean time), by
  // the RMS of the log errors: the median of ten inner folds cannot see the volumes it is worst on.
  double score(const std::vector<std::string>& terms) const {
    std::vector<double> predicted, measured;
    for (const auto& [key, points] : cells_)
      for (int w : workloads_of(points)) {
        const Frames held = frames_of(points, [w](int v) { return v == w; });
        const Frames rest = frames_of(points, [w](int v) { return v != w; });
        predicted.push_back(predict_volume(fit_rates(rest, terms), terms, held));
        measured.push_back(mean_ms(held));
      }
    return rms_log_error(predicted, measured);
  }

  double in_sample_r2() const {
    std::vector<double> fitted, measured;
    for (const auto& [key, points] : cells_)
      for (int w : workloads_of(points)) {
        const Frames frames = frames_of(points, [w](int v) { return v == w; });
        fitted.push_back(predict_volume(rates_.at(key), terms_, frames));
        measured.push_back(mean_ms(frames));
      }
    return stats::r_squared(measured, fitted);
  }

  std::map<std::string, std::vector<Point>> cells_;  // by device key
  std::map<std::string, Rates> rates_;
  std::vector<std::string> terms_;
  bool per_frame_ = false;
  bool converged_ = true;
  double train_r2_ = missing;
};

}  // namespace

std::unique_ptr<Model> make_work_rates() { return std::make_unique<WorkRates>(); }

}  // namespace volperf::model
