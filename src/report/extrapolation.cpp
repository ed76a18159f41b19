#include "report/extrapolation.hpp"

#include <cmath>
#include <cstdio>

#include "build_info.hpp"
#include "core/error.hpp"
#include "core/json_number.hpp"
#include "core/util.hpp"
#include "model/model.hpp"
#include "report/report.hpp"

namespace volperf::report {

ExtrapolationReport build_extrapolation(const model::Dataset& data, const std::string& model_name, double train_max_bytes) {
  if (!model::make_model(model_name)->handles(model::Scheme::UnseenVolume))
    fail_usage("--model " + model_name + " cannot predict an unseen volume");
  ExtrapolationReport r;
  r.model = model_name;
  r.data = &data;
  r.generated_at = util::utc_now_iso8601();
  r.tool_version = std::string(build::version) + " (" + build::git_revision + ")";
  r.validation = model::leave_larger_out(model_name, data);
  const double edges[] = {1, 2, 8, 64, 512, INFINITY};
  for (int i = 0; i + 1 < 6; ++i) r.bins.push_back(model::summarize(r.validation.errors, edges[i], edges[i + 1]));
  r.train_max_bytes = train_max_bytes;
  r.largest = model::fit_below(model_name, data, train_max_bytes);
  r.largest_summary = model::summarize(r.largest.errors);
  return r;
}

namespace {

nlohmann::json bin_json(const model::ExtrapolationSummary& b) {
  return {{"ratio_above", b.low}, {"ratio_to", json_number(b.high)}, {"errors", b.errors}, {"with_interval", b.with_interval},
          {"median_rel_error", json_number(b.median_rel_error)}, {"median_log_error", json_number(b.median_log_error)},
          {"coverage_80", json_number(b.coverage_80)}};
}

std::string ratio_text(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, x >= 10 ? "%.0f" : "%.2g", x);
  return buf;
}

}  // namespace

nlohmann::json to_json(const ExtrapolationReport& r) {
  nlohmann::json bins = nlohmann::json::array(), largest = nlohmann::json::array();
  for (const auto& b : r.bins) bins.push_back(bin_json(b));
  for (const auto& e : r.largest.errors) {
    const auto& o = r.data->rows[e.row];
    largest.push_back({{"volume", r.data->workloads[std::size_t(o.workload)].name},
                       {"device", r.data->devices[std::size_t(o.device)].name},
                       {"bytes", r.data->workloads[std::size_t(o.workload)].bytes}, {"ratio", e.ratio},
                       {"measured_ms", e.measured_ms}, {"predicted_ms", e.predicted_ms}, {"rel_error", e.rel_error},
                       {"low_ms", json_number(e.low_ms)}, {"high_ms", json_number(e.high_ms)}});
  }
  return {{"schema_version", 1},
          {"model", r.model},
          {"database", r.database},
          {"generated_at", r.generated_at},
          {"tool_version", r.tool_version},
          {"fits", r.validation.fits},
          {"fit_ms", r.validation.fit_ms},
          {"caps", model::default_extrapolation_caps()},
          {"by_ratio", bins},
          {"leave_largest_out", {{"train_max_bytes", r.train_max_bytes}, {"summary", bin_json(r.largest_summary)},
                                 {"predictions", largest}}}};
}

std::string to_markdown(const ExtrapolationReport& r) {
  std::string s = "# Larger volumes from smaller ones: " + r.model + "\n\n";
  s += "Database `" + r.database + "`, " + r.generated_at + ", volperf " + r.tool_version + ".\n\n";
  s += "Every collected volume predicted by `" + r.model + "` fitted only on smaller ones (all of them, and those of at "
       "most 1/8, 1/64, 1/512, 1/4096 of its bytes): " + std::to_string(r.validation.errors.size()) + " held-out timings from " +
       std::to_string(r.validation.fits) + " fits (" + fixed(r.validation.fit_ms / 1000, 1) + " s). The ratio is the held-out "
       "volume's bytes over the largest training volume's; bias is the median log(measured / predicted) (> 0: predicted too "
       "fast); coverage is the share inside the fit's own 80 % interval (its inner leave-one-volume-out errors).\n\n";
  s += "| size ratio | errors | median rel. error | bias | coverage 80 |\n|---|---|---|---|---|\n";
  for (const auto& b : r.bins)
    s += "| x" + ratio_text(b.low) + " to x" + ratio_text(b.high) + " | " + std::to_string(b.errors) + " | " +
         percent(b.median_rel_error) + " | " + fixed(b.median_log_error, 3) + " | " + fixed(b.coverage_80, 2) + " |\n";
  s += "\n## Leave the largest out\n\nFitted on the volumes of at most " + fixed(r.train_max_bytes / 1e6, 1) +
       " MB, predicting every larger one: " + std::to_string(r.largest_summary.errors) + " timings, median " +
       percent(r.largest_summary.median_rel_error) + ", coverage of the 80 % intervals " + fixed(r.largest_summary.coverage_80, 2) +
       ".\n\n| volume | device | ratio | measured ms | predicted ms | rel. error | in 80 % |\n|---|---|---|---|---|---|---|\n";
  for (const auto& e : r.largest.errors) {
    const auto& o = r.data->rows[e.row];
    s += "| " + r.data->workloads[std::size_t(o.workload)].name + " | " + r.data->devices[std::size_t(o.device)].name + " | x" +
         ratio_text(e.ratio) + " | " + fixed(e.measured_ms, 3) + " | " + fixed(e.predicted_ms, 3) + " | " + percent(e.rel_error) +
         " | " + (e.has_interval() ? (e.inside_interval() ? "yes" : "no") : "-") + " |\n";
  }
  return s;
}

}  // namespace volperf::report
