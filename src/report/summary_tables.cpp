#include "report/summary_tables.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "model/selection.hpp"
#include "report/report.hpp"
#include "report/summary_figures.hpp"

namespace volperf::report {
namespace {

std::string ms(double v) { return fixed(v, v >= 100 ? 1 : v >= 1 ? 3 : 4); }

const model::Validation* by_name(const std::vector<model::Validation>& list, const std::string& name) {
  for (const auto& v : list)
    if (v.summary.model == name) return &v;
  return nullptr;
}

}  // namespace

TextTable speed_vs_error_table(const Summary& s) {
  TextTable t{{"model", "GPU held out: median error", "mean", "coverage 80", "predicted", "fit + CV ms",
               "volume held out: median error", "mean", "coverage 80", "predicted", "fit + CV ms"},
              {},
              {false, true, true, true, true, true, true, true, true, true, true}};
  std::vector<std::string> names;
  for (const auto* list : {&s.logo, &s.lovo})
    for (const auto& v : *list)
      if (std::find(names.begin(), names.end(), v.summary.model) == names.end()) names.push_back(v.summary.model);
  for (const auto& name : names) {
    std::vector<std::string> row{name};
    for (const auto* list : {&s.logo, &s.lovo}) {
      const auto* v = by_name(*list, name);
      if (!v) {
        row.insert(row.end(), {"n/a", "", "", "", ""});
        continue;
      }
      const auto& m = v->summary;
      row.insert(row.end(), {percent(m.median_rel_error), percent(m.mean_rel_error), fixed(m.coverage_80, 2),
                             std::to_string(m.predicted) + "/" + std::to_string(m.rows), fixed(m.fit_ms, 1)});
    }
    t.rows.push_back(row);
  }
  return t;
}

TextTable runs_table(const Summary& s) {
  TextTable t{{"run", "kind", "device", "host", "started", "finished", "status", "image", "results", "volperf", "git"},
              {},
              {false, false, false, false, false, false, false, false, true, false, false}};
  for (const auto& r : s.provenance.runs)
    t.rows.push_back({r.uuid.substr(0, 8), r.kind, r.device, r.host, r.started_at, r.finished_at.empty() ? "-" : r.finished_at,
                      r.status, r.image.empty() ? "-" : r.image, std::to_string(r.results), r.tool_version,
                      r.git_revision.empty() ? "-" : r.git_revision});
  return t;
}

TextTable devices_table(const Summary& s) {
  TextTable t{{"device", "type", "vendor", "measured bandwidth GB/s", "measured FP32 GFLOPS", "fingerprint"},
              {},
              {false, false, false, true, true, false}};
  for (const auto& d : s.provenance.devices)
    t.rows.push_back({d.name, d.type, d.vendor, fixed(d.measured_bandwidth_gbs, 1), fixed(d.measured_fp32_gflops, 1),
                      d.fingerprint});
  return t;
}

TextTable sources_table(const Summary& s) {
  TextTable t{{"imported source", "description", "imported", "devices", "timings"}, {}, {false, false, false, true, true}};
  for (const auto& x : s.provenance.sources)
    t.rows.push_back({x.name, x.description, x.imported_at, std::to_string(x.devices), std::to_string(x.timings)});
  return t;
}

TextTable average_times_table(const Summary& s) {
  TextTable t{{"volume"}, {}, {false}};
  const auto devices = devices_in_order(s);
  for (int d : devices) t.header.push_back(s.device_label(d) + " ms"), t.numeric.push_back(true);
  for (int w : s.volumes_by_resolution()) {
    std::vector<std::string> row{volume_label(s.data.workloads[std::size_t(w)])};
    for (int d : devices) row.push_back(ms(measured_ms(s.data, d, w)));
    t.rows.push_back(row);
  }
  return t;
}

TextTable comparison_table(const Summary& s, int workload) {
  const Comparison c = compare_volume(s, workload);
  TextTable t{{"device"}, {}, {false}};
  for (const auto& series : c.series) t.header.push_back(series.label + " ms"), t.numeric.push_back(true);
  for (std::size_t i = 1; i < c.series.size(); ++i) t.header.push_back(c.series[i].label + " error"), t.numeric.push_back(true);
  for (std::size_t k = 0; k < c.devices.size(); ++k) {
    std::vector<std::string> row{s.device_label(c.devices[k])};
    for (const auto& series : c.series) row.push_back(ms(series.values[k]));
    const double measured = c.series.front().values[k];
    for (std::size_t i = 1; i < c.series.size(); ++i)
      row.push_back(percent(std::fabs(c.series[i].values[k] - measured) / measured));
    t.rows.push_back(row);
  }
  return t;
}

TextTable error_table(const Summary& s, const model::Validation& v) {
  TextTable t{{"device"}, {}, {false}};
  const auto volumes = s.volumes_by_resolution();
  for (int w : volumes) t.header.push_back(volume_label(s.data.workloads[std::size_t(w)])), t.numeric.push_back(true);
  for (int d : devices_in_order(s)) {
    std::vector<std::string> row{s.device_label(d)};
    for (int w : volumes) {
      const double m = measured_ms(s.data, d, w), p = held_out_ms(v, s.data, d, w);
      row.push_back(std::isfinite(m) && std::isfinite(p) ? percent(std::fabs(p - m) / m) : "-");
    }
    t.rows.push_back(row);
  }
  return t;
}

std::string collection_summary(const Summary& s) {
  std::set<std::string> types;
  std::size_t gpus = 0;
  for (int d : devices_in_order(s)) {
    types.insert(s.data.devices[std::size_t(d)].device_type);
    gpus += s.data.devices[std::size_t(d)].device_type == "gpu";
  }
  std::size_t collects = 0;
  for (const auto& r : s.provenance.runs) collects += r.kind == "collect";
  std::string out = std::to_string(devices_in_order(s).size()) + " device(s) (" + std::to_string(gpus) + " GPU(s)), " +
                    std::to_string(s.data.workloads.size()) + " volume(s), " + std::to_string(s.data.rows.size()) +
                    " volume averages from " + std::to_string(collects) + " collect run(s)";
  if (!s.provenance.first.empty()) out += " between " + s.provenance.first + " and " + s.provenance.last;
  out += ". Times are the collector's per-volume mean of per-configuration medians, shown at the image size most "
         "runs used (runs at other sizes scaled by pixel count).";
  if (gpus) {
    out += " Vendor figures of measured GPUs (bandwidth, FP32) come from the GPU catalog by name";
    if (!s.unmatched.empty()) {
      out += "; no catalog match for";
      for (const auto& n : s.unmatched) out += " '" + n + "'";
      out += ", so models that need them skip those GPUs";
    }
    out += ".";
  }
  if (gpus < types.size() || gpus == 0)
    out += " Devices that are not GPUs are labelled with their type: their times are CPU results, not GPU results.";
  return out;
}

std::string summary_guide() {
  return "Figure 4.8 shows what was measured. Each Figure 4.9 panel takes one volume and sets its measured time on "
         "every device beside held-out predictions: 'volume held out' predictions come from models fitted without "
         "that volume (the unseen-volume question), 'GPU held out' ones from models fitted without that device (the "
         "unseen-GPU question, the one the procurement planner asks). Figure 4.11 gives the relative error "
         "|predicted - measured| / measured of the best unseen-GPU model per device and volume; the thesis clipped "
         "its chart at 120 %, and so does this one (taller bars carry their value). The speed-vs-error table lists "
         "each model's median and mean error under both questions, how many held-out timings it could predict, and "
         "the wall time of its whole cross-validation on this machine.";
}

TextTable split_table(const Summary& s) {
  TextTable t{{"device", "volume", "parts", "configurations", "unsplit ms", "slowest part ms", "predicted",
               "error", "calibrated", "error", "imbalance", "predicted", "compositing ms (host)"},
              {},
              {false, false, true, true, true, true, true, true, true, true, true, true, true}};
  for (const auto& c : s.splits)
    t.rows.push_back({c.device, c.volume, std::to_string(c.parts),
                      c.predicted_configs < c.configs && c.predicted_configs > 0
                          ? std::to_string(c.predicted_configs) + " of " + std::to_string(c.configs)
                          : std::to_string(c.configs),
                      ms(c.unsplit_ms),
                      ms(c.measured_slowest_ms), ms(c.predicted_slowest_ms),
                      percent(model::relative_error(c.predicted_slowest_ms, c.measured_slowest_ms)),
                      ms(c.calibrated_slowest_ms), percent(model::relative_error(c.calibrated_slowest_ms, c.measured_slowest_ms)),
                      fixed(c.measured_imbalance, 2),
                      fixed(c.predicted_imbalance, 2), ms(c.composite_ms)});
  return t;
}

std::string split_guide() {
  return "Each configuration collected with --split N was also rendered as N kd parts, one after another on the "
         "same device. Slowest part and imbalance (slowest / mean part) are means over the configurations "
         "(\"3 of 4\": over the 3 whose work is known, measured and predicted alike); the prediction is the work model's from each part's counted work, fitted without the volume (unseen "
         "volume), with the device's measured empty frame as each part's fixed cost where it has one. Calibrated: that "
         "prediction times the median measured/predicted ratio of the device's other volumes (the split calibration "
         "plan --gpus applies, here left one volume out). "
         "Compositing ran in host memory and is not what the planner's interconnect term models.";
}

}  // namespace volperf::report
