// The collection report as JSON: measured and held-out predicted times per (device, volume, model).
#include "core/json_number.hpp"
#include "report/summary.hpp"
#include "report/summary_figures.hpp"

namespace volperf::report {
namespace {

nlohmann::json validations(const Summary& s, const std::vector<model::Validation>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& v : list) {
    nlohmann::json predictions = nlohmann::json::array();
    for (const auto& p : v.predictions) {
      const auto& o = s.data.rows[p.row];
      predictions.push_back({{"device", s.data.devices[std::size_t(o.device)].name},
                             {"volume", s.data.workloads[std::size_t(o.workload)].name},
                             {"measured_ms", p.measured_ms},
                             {"predicted_ms", json_number(p.predicted_ms)},
                             {"low_ms", json_number(p.low_ms)},
                             {"high_ms", json_number(p.high_ms)},
                             {"rel_error", json_number(p.rel_error)}});
    }
    out.push_back({{"model", v.summary.model},
                   {"median_rel_error", json_number(v.summary.median_rel_error)},
                   {"mean_rel_error", json_number(v.summary.mean_rel_error)},
                   {"coverage_80", json_number(v.summary.coverage_80)},
                   {"predicted", v.summary.predicted},
                   {"rows", v.summary.rows},
                   {"fit_ms", v.summary.fit_ms},
                   {"predictions", predictions}});
  }
  return out;
}

}  // namespace

nlohmann::json summary_json(const Summary& s) {
  nlohmann::json measured = nlohmann::json::array(), runs = nlohmann::json::array(), devices = nlohmann::json::array();
  for (const auto& o : s.data.rows)
    measured.push_back({{"device", s.data.devices[std::size_t(o.device)].name},
                        {"device_type", s.data.devices[std::size_t(o.device)].device_type},
                        {"volume", s.data.workloads[std::size_t(o.workload)].name},
                        {"mean_ms", o.time_ms}});
  for (const auto& r : s.provenance.runs)
    runs.push_back({{"uuid", r.uuid}, {"kind", r.kind}, {"device", r.device}, {"host", r.host},
                    {"started_at", r.started_at}, {"finished_at", r.finished_at}, {"status", r.status},
                    {"image", r.image}, {"results", r.results}, {"tool_version", r.tool_version},
                    {"git_revision", r.git_revision}});
  for (const auto& d : s.provenance.devices)
    devices.push_back({{"name", d.name}, {"type", d.type}, {"vendor", d.vendor}, {"fingerprint", d.fingerprint},
                       {"measured_bandwidth_gbs", json_number(d.measured_bandwidth_gbs)},
                       {"measured_fp32_gflops", json_number(d.measured_fp32_gflops)}});
  nlohmann::json splits = nlohmann::json::array();
  for (const auto& c : s.splits)
    splits.push_back({{"device", c.device}, {"volume", c.volume}, {"parts", c.parts}, {"configurations", c.configs},
                      {"predicted_configurations", c.predicted_configs},
                      {"unsplit_ms", json_number(c.unsplit_ms)}, {"slowest_part_ms", json_number(c.measured_slowest_ms)},
                      {"predicted_slowest_part_ms", json_number(c.predicted_slowest_ms)},
                      {"calibrated_slowest_part_ms", json_number(c.calibrated_slowest_ms)},
                      {"imbalance", json_number(c.measured_imbalance)},
                      {"predicted_imbalance", json_number(c.predicted_imbalance)},
                      {"composite_ms", json_number(c.composite_ms)}});
  const auto* best_logo = s.best(model::Scheme::UnseenGpu);
  const auto* best_lovo = s.best(model::Scheme::UnseenVolume);
  return {{"database", s.database},
          {"generated_at", s.generated_at},
          {"tool_version", s.tool_version},
          {"image_pixels", s.image_pixels},
          {"measured", measured},
          {"logo", validations(s, s.logo)},
          {"lovo", validations(s, s.lovo)},
          {"logo_note", s.logo_note},
          {"lovo_note", s.lovo_note},
          {"splits", splits},
          {"split_note", s.split_note},
          {"best_logo", best_logo ? nlohmann::json(best_logo->summary.model) : nlohmann::json(nullptr)},
          {"best_lovo", best_lovo ? nlohmann::json(best_lovo->summary.model) : nlohmann::json(nullptr)},
          {"provenance", {{"runs", runs}, {"devices", devices}, {"first", s.provenance.first}, {"last", s.provenance.last}}}};
}

}  // namespace volperf::report
