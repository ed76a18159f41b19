#include "report/summary_figures.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/stats.hpp"

namespace volperf::report {
namespace {

std::string scheme_words(model::Scheme s) { return s == model::Scheme::UnseenGpu ? "GPU held out" : "volume held out"; }

double relative(double predicted, double measured) {
  return std::isfinite(predicted) && measured > 0 ? std::fabs(predicted - measured) / measured : NAN;
}

std::string pixels_text(double pixels) {
  const double side = std::sqrt(pixels);
  return side == std::floor(side) ? std::to_string(int(side)) + "x" + std::to_string(int(side))
                                  : std::to_string(long(pixels)) + " pixels";
}

}  // namespace

double held_out_ms(const model::Validation& v, const model::Dataset& data, int device, int workload) {
  for (const auto& p : v.predictions) {
    const auto& o = data.rows[p.row];
    if (o.device == device && o.workload == workload) return p.predicted_ms;
  }
  return NAN;
}

double measured_ms(const model::Dataset& data, int device, int workload) {
  for (const auto& o : data.rows)
    if (o.device == device && o.workload == workload) return o.time_ms;
  return NAN;
}

std::vector<int> devices_in_order(const Summary& s) {
  std::set<int> used;
  for (const auto& o : s.data.rows) used.insert(o.device);
  std::vector<int> out(used.begin(), used.end());
  std::sort(out.begin(), out.end(), [&](int a, int b) { return s.device_label(a) < s.device_label(b); });
  return out;
}

std::string volume_label(const model::Workload& w) {
  if (!(w.voxels > 0)) return w.name;
  const double edge = std::cbrt(w.voxels);
  if (std::fabs(edge - std::round(edge)) < 1e-6) return w.name + " (" + std::to_string(long(std::round(edge))) + "^3)";
  return w.name + " (" + std::to_string(long(w.voxels)) + " voxels)";
}

Comparison compare_volume(const Summary& s, int workload) {
  Comparison c;
  c.volume = volume_label(s.data.workloads[std::size_t(workload)]);
  for (int d : devices_in_order(s))
    if (std::isfinite(measured_ms(s.data, d, workload))) c.devices.push_back(d);
  svg::Series measured{"measured", {}, "#D55E00"};
  for (int d : c.devices) measured.values.push_back(measured_ms(s.data, d, workload));
  c.series.push_back(measured);
  // The best unseen-volume model (the thesis's Fig. 4.9 question), the thesis model, the best unseen-GPU model.
  std::vector<std::pair<model::Scheme, const model::Validation*>> shown;
  std::set<std::string> seen;
  for (auto [scheme, v] : {std::pair{model::Scheme::UnseenVolume, s.best(model::Scheme::UnseenVolume)},
                           std::pair{model::Scheme::UnseenVolume, s.find(model::Scheme::UnseenVolume, "thesis-unseen-volume")},
                           std::pair{model::Scheme::UnseenGpu, s.best(model::Scheme::UnseenGpu)}})
    if (v && seen.insert(v->summary.model + model::to_string(scheme)).second) shown.emplace_back(scheme, v);
  const char* colors[] = {"#0072B2", "#009E73", "#CC79A7"};  // never the measured bars' colour
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const auto& [scheme, v] = shown[i];
    svg::Series p{v->summary.model + " (" + scheme_words(scheme) + ")", {}, colors[i % 3]};
    bool any = false;
    for (int d : c.devices) {
      p.values.push_back(held_out_ms(*v, s.data, d, workload));
      any = any || std::isfinite(p.values.back());
    }
    if (any) c.series.push_back(p);
    else c.silent.push_back(p.label);
  }
  return c;
}

svg::BarChart average_times_chart(const Summary& s) {
  svg::BarChart c;
  c.title = "Average ray-casting time per volume and device (thesis Fig. 4.8)";
  c.y_label = "mean of per-configuration medians (ms, " + pixels_text(s.image_pixels) + ")";
  double lo = INFINITY, hi = 0;
  for (const auto& o : s.data.rows) lo = std::min(lo, o.time_ms), hi = std::max(hi, o.time_ms);
  c.log_y = hi / lo > 30;
  for (int w : s.volumes_by_resolution()) c.categories.push_back(volume_label(s.data.workloads[std::size_t(w)]));
  for (int d : devices_in_order(s)) {
    svg::Series series{s.device_label(d), {}, ""};
    for (int w : s.volumes_by_resolution()) series.values.push_back(measured_ms(s.data, d, w));
    c.series.push_back(series);
  }
  c.width = std::max(760, int(c.categories.size() * (c.series.size() + 1)) * 14 + 260);
  return c;
}

svg::BarChart comparison_chart(const Summary& s, const Comparison& cmp) {
  svg::BarChart c;
  c.title = cmp.volume + ": measured vs. predicted per device (thesis Fig. 4.9)";
  c.y_label = "mean frame time (ms)";
  for (int d : cmp.devices) c.categories.push_back(s.device_label(d));
  c.series = cmp.series;
  c.width = std::max(760, int(c.categories.size() * (c.series.size() + 1)) * 14 + 260);
  return c;
}

svg::BarChart error_per_gpu_by_volume(const Summary& s, const model::Validation& v) {
  svg::BarChart c;
  c.title = "Relative error per GPU, " + v.summary.model + ", GPU held out (thesis Fig. 4.11)";
  c.y_label = "|predicted - measured| / measured (%)";
  c.y_max = 120;  // the thesis's scale; taller bars are clipped and labelled
  const auto devices = devices_in_order(s);
  for (int d : devices) c.categories.push_back(s.device_label(d));
  for (int w : s.volumes_by_resolution()) {
    svg::Series series{volume_label(s.data.workloads[std::size_t(w)]), {}, ""};
    for (int d : devices) series.values.push_back(100 * relative(held_out_ms(v, s.data, d, w), measured_ms(s.data, d, w)));
    c.series.push_back(series);
  }
  c.width = std::max(760, int(c.categories.size() * (c.series.size() + 1)) * 14 + 260);
  return c;
}

svg::BarChart error_per_gpu_by_model(const Summary& s, model::Scheme scheme) {
  svg::BarChart c;
  c.title = std::string("Median relative error per device and model, ") + scheme_words(scheme);
  c.y_label = "median relative error (%)";
  c.y_max = 200;
  const auto devices = devices_in_order(s);
  for (int d : devices) c.categories.push_back(s.device_label(d));
  for (const auto& v : scheme == model::Scheme::UnseenGpu ? s.logo : s.lovo) {
    std::map<int, std::vector<double>> errors;
    for (const auto& p : v.predictions)
      if (std::isfinite(p.rel_error)) errors[s.data.rows[p.row].device].push_back(p.rel_error);
    svg::Series series{v.summary.model, {}, ""};
    for (int d : devices) series.values.push_back(errors[d].empty() ? NAN : 100 * stats::median(errors[d]));
    c.series.push_back(series);
  }
  c.width = std::max(760, int(c.categories.size() * (c.series.size() + 1)) * 12 + 260);
  return c;
}

}  // namespace volperf::report
