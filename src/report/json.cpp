// The JSON report: folds[] and summary[] carry exactly the fields documented in docs/models.md ("Reading a
// report"); the other sections (per-fold features, vendors, ablation) sit beside them.
#include <cmath>
#include <set>

#include "core/json_number.hpp"
#include "model/model.hpp"
#include "report/report.hpp"

namespace volperf::report {
namespace {

nlohmann::json dataset_json(const model::Dataset& d) {
  std::set<std::string> vendors, sources;
  for (const auto& dev : d.devices) vendors.insert(dev.vendor);
  for (const auto& w : d.workloads) sources.insert(w.source);
  return {{"devices", d.devices.size()}, {"workloads", d.workloads.size()}, {"timings", d.rows.size()},
          {"vendors", vendors}, {"sources", sources}};
}

}  // namespace

nlohmann::json to_json(const Report& r) {
  const model::Dataset& d = *r.data;
  nlohmann::json folds = nlohmann::json::array(), summary = nlohmann::json::array(),
                 detail = nlohmann::json::array(), features = nlohmann::json::array();
  for (const auto& v : r.validations) {
    const auto& s = v.summary;
    for (const auto& p : v.predictions) {
      const auto& o = d.rows[p.row];
      folds.push_back({{"model", s.model},
                       {"device", d.devices[std::size_t(o.device)].name},
                       {"workload", d.workloads[std::size_t(o.workload)].name},
                       {"measured_ms", p.measured_ms},
                       {"predicted_ms", json_number(p.predicted_ms)},
                       {"low_ms", json_number(p.low_ms)},
                       {"high_ms", json_number(p.high_ms)},
                       {"rel_error", json_number(p.rel_error)}});
    }
    summary.push_back({{"model", s.model},
                       {"median_rel_error", json_number(s.median_rel_error)},
                       {"mean_rel_error", json_number(s.mean_rel_error)},
                       {"r2", json_number(s.r2)},
                       {"coverage_80", json_number(s.coverage_80)},
                       {"fit_ms", s.fit_ms}});
    nlohmann::json by_vendor = nlohmann::json::object();
    for (const auto& [vendor, e] : s.median_by_vendor) by_vendor[vendor] = json_number(e);
    std::string description;
    bool thesis = false, baseline = false;
    for (const auto& info : model::model_catalog())
      if (info.name == s.model) description = info.description, thesis = info.thesis, baseline = info.baseline;
    detail.push_back({{"model", s.model}, {"description", description}, {"thesis", thesis}, {"baseline", baseline},
                      {"rows", s.rows}, {"predicted", s.predicted}, {"r2_log", json_number(s.r2_log)},
                      {"median_rel_error_by_vendor", by_vendor}});
    for (const auto& f : v.folds)
      features.push_back({{"model", s.model}, {"held_out", f.held_out}, {"kept_features", f.kept},
                          {"train_r2", json_number(f.train_r2)}, {"test_r2", json_number(f.test_r2)},
                          {"median_rel_error", json_number(f.median_rel_error)}, {"fit_ms", f.fit_ms},
                          {"inner_errors", f.inner_errors}});
  }
  nlohmann::json ablation = nlohmann::json::array();
  for (const auto& a : r.ablation)
    ablation.push_back({{"features", a.features}, {"time", a.log_time ? "log" : "linear"},
                        {"train_r2", json_number(a.train_r2)}, {"test_r2", json_number(a.test_r2)},
                        {"median_rel_error", json_number(a.median_rel_error)}});
  const auto* best = r.best();
  nlohmann::json out = {{"report", model::to_string(r.scheme)},
          {"title", title(r)},
          {"database", r.database},
          {"filter", r.filter},
          {"generated_at", r.generated_at},
          {"tool_version", r.tool_version},
          {"dataset", dataset_json(d)},
          {"best_model", best ? nlohmann::json(best->summary.model) : nlohmann::json(nullptr)},
          {"not_applicable", r.not_applicable},
          {"folds", folds},
          {"summary", summary},
          {"summary_detail", detail},
          {"fold_features", features},
          {"ablation", ablation}};
  if (r.scheme == model::Scheme::Transfer) out["from"] = r.from_type, out["to"] = r.to_type;
  if (!r.train_source.empty()) out["train_source"] = r.train_source, out["test_source"] = r.test_source;
  if (r.by_architecture) out["held_out"] = "architecture";
  return out;
}

}  // namespace volperf::report
