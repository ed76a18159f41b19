// latency-throughput: the unseen-input model. On one device, one kernel (workload family) takes a
// fixed latency plus time proportional to the bytes it touches, t = a + b * bytes with a, b >= 0
// (the non-negative constraint the thesis asked for in 4.2.3), fitted per device and family from the
// other sizes. Cross-validation inside the training set chooses between that form, a power law
// (log t ~ log bytes) and the nearest known size.
#include <cmath>
#include <limits>
#include <map>

#include "model/linear_model.hpp"
#include "model/model_impl.hpp"
#include "model/ols.hpp"
#include "core/stats.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

struct Point {
  std::string workload;
  double bytes, ms;
};

enum class Form { Linear, PowerLaw, Nearest };

const char* form_name(Form f) { return f == Form::Linear ? "size" : f == Form::PowerLaw ? "log_size" : "nearest_size"; }

bool distinct_sizes(const std::vector<const Point*>& p) {
  for (const Point* q : p)
    if (q->bytes != p.front()->bytes) return true;
  return false;
}

// a + b * bytes with a, b >= 0: the unconstrained fit if feasible, else the better boundary fit.
double linear_nonnegative(const std::vector<const Point*>& p, double bytes) {
  const Eigen::Index n = Eigen::Index(p.size());
  Eigen::MatrixXd x(n, 1);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) x(i, 0) = p[std::size_t(i)]->bytes, y[i] = p[std::size_t(i)]->ms;
  OlsOptions plain;
  plain.diagnostics = false;  // a prediction needs the coefficients only (and this runs per point per fold)
  const auto full = fit_ols(x, y, {"size"}, plain);
  if (full.coefficients[0] >= 0 && full.coefficients[1] >= 0) return full.predict(Eigen::RowVectorXd::Constant(1, bytes));
  OlsOptions origin = plain;
  origin.intercept = false;
  const auto slope_only = fit_ols(x, y, {"size"}, origin);  // a = 0: positive data give b > 0
  const double mean = y.mean();                             // b = 0
  const double rss_slope = slope_only.residuals.squaredNorm(), rss_mean = (y.array() - mean).square().sum();
  return rss_slope < rss_mean ? slope_only.coefficients[0] * bytes : mean;
}

double power_law(const std::vector<const Point*>& p, double bytes) {
  const Eigen::Index n = Eigen::Index(p.size());
  Eigen::MatrixXd x(n, 1);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) x(i, 0) = std::log(p[std::size_t(i)]->bytes), y[i] = std::log(p[std::size_t(i)]->ms);
  OlsOptions plain;
  plain.diagnostics = false;
  return std::exp(fit_ols(x, y, {"log_size"}, plain).predict(Eigen::RowVectorXd::Constant(1, std::log(bytes))));
}

double nearest_size(const std::vector<const Point*>& p, double bytes) {
  const Point* best = p.front();
  for (const Point* q : p)
    if (std::fabs(std::log(q->bytes / bytes)) < std::fabs(std::log(best->bytes / bytes))) best = q;
  return best->ms;
}

double predict_from(const std::vector<const Point*>& p, double bytes, Form form) {
  if (p.empty() || !(bytes > 0)) return missing;
  if (form == Form::Nearest || !distinct_sizes(p)) return nearest_size(p, bytes);
  return form == Form::Linear ? linear_nonnegative(p, bytes) : power_law(p, bytes);
}

class LatencyThroughput : public Model {
 public:
  std::string name() const override { return "latency-throughput"; }
  std::string description() const override {
    return "per device and workload family t = latency + bytes / throughput (both >= 0) from the other sizes; "
           "form (linear, power law, nearest size) chosen by nested leave-one-workload-out CV";
  }
  std::vector<std::string> feature_set() const override { return {"size", "log_size", "nearest_size"}; }
  bool handles(Scheme scheme) const override { return scheme == Scheme::UnseenVolume; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext&) override {
    cells_.clear();
    for (std::size_t r : rows) {
      const auto& o = data.rows[r];
      const Workload& w = data.workloads[std::size_t(o.workload)];
      if (!(w.bytes > 0)) continue;
      cells_[cell(data.devices[std::size_t(o.device)], w)].push_back({workload_key(w), w.bytes, o.time_ms});
    }
    double best = std::numeric_limits<double>::infinity();
    for (Form f : {Form::Linear, Form::PowerLaw, Form::Nearest}) {
      const double s = score(f);
      if (s < best - 0.002) best = s, form_ = f;  // prefer the earlier, simpler-to-read form on ties
    }
    train_r2_ = in_sample_r2();
    std::vector<double> predicted, measured;
    held_out(form_, predicted, measured);
    inner_errors_ = log_errors(predicted, measured);
  }
  std::vector<double> inner_log_errors() const override { return inner_errors_; }

  double predict_ms(const Device& device, const Workload& workload) const override {
    const auto it = cells_.find(cell(device, workload));
    if (it == cells_.end()) return missing;
    return predict_from(pointers(it->second, workload_key(workload)), workload.bytes, form_);
  }
  std::vector<std::string> kept_features() const override { return {form_name(form_)}; }
  double train_r2() const override { return train_r2_; }

 private:
  static std::string cell(const Device& d, const Workload& w) { return d.key + '\x1f' + w.source + '\x1f' + w.family; }

  static std::vector<const Point*> pointers(const std::vector<Point>& points, const std::string& exclude) {
    std::vector<const Point*> out;
    for (const auto& p : points)
      if (p.workload != exclude) out.push_back(&p);
    return out;
  }

  // Leave-one-workload-out inside the training data: each point predicted from its cell's others.
  void held_out(Form form, std::vector<double>& predicted, std::vector<double>& measured) const {
    for (const auto& [key, points] : cells_)
      for (const auto& p : points) {
        predicted.push_back(predict_from(pointers(points, p.workload), p.bytes, form));
        measured.push_back(p.ms);
      }
  }
  double score(Form form) const {
    std::vector<double> predicted, measured;
    held_out(form, predicted, measured);
    return median_relative_error(predicted, measured);
  }

  double in_sample_r2() const {
    std::vector<double> fitted, measured;
    for (const auto& [key, points] : cells_)
      for (const auto& p : points) {
        fitted.push_back(predict_from(pointers(points, ""), p.bytes, form_));
        measured.push_back(p.ms);
      }
    return stats::r_squared(measured, fitted);
  }

  std::map<std::string, std::vector<Point>> cells_;
  Form form_ = Form::Linear;
  double train_r2_ = missing;
  std::vector<double> inner_errors_;
};

}  // namespace

std::unique_ptr<Model> make_latency_throughput() { return std::make_unique<LatencyThroughput>(); }

}  // namespace volperf::model
