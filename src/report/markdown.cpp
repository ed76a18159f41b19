#include <set>
#include <sstream>

#include "core/util.hpp"
#include "report/report.hpp"

namespace volperf::report {
namespace {

std::string comma_list_or_none(const std::vector<std::string>& items) {
  const std::string s = util::join(items, ", ");
  return s.empty() ? "(none)" : s;
}

std::string cell(std::string text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

std::string to_markdown(const Report& r) {
  const model::Dataset& d = *r.data;
  std::set<std::string> vendors;
  for (const auto& dev : d.devices) vendors.insert(dev.vendor);
  std::ostringstream s;
  s << "# " << title(r) << "\n\n";
  s << "Data: " << d.devices.size() << " devices (" << comma_list_or_none({vendors.begin(), vendors.end()}) << "), "
    << d.workloads.size() << " workloads, " << d.rows.size() << " timings from `" << r.database << "`"
    << (r.filter.empty() ? "" : " (" + r.filter + ")") << ". Generated " << r.generated_at << " by volperf "
    << r.tool_version << ".\n\n" << how_to_read(r) << "\n\n";

  s << "## Summary\n\n| model | median rel. error | mean rel. error | R^2 (ms) | R^2 (log) | coverage 80 | predicted | fit + CV ms |";
  for (const auto& v : vendors) s << " median " << cell(v) << " |";
  s << "\n|---|---:|---:|---:|---:|---:|---:|---:|";
  for (std::size_t i = 0; i < vendors.size(); ++i) s << "---:|";
  s << "\n";
  for (const auto& v : r.validations) {
    const auto& m = v.summary;
    s << "| " << m.model << " | " << percent(m.median_rel_error) << " | " << percent(m.mean_rel_error) << " | "
      << fixed(m.r2, 3) << " | " << fixed(m.r2_log, 3) << " | " << fixed(m.coverage_80, 2) << " | " << m.predicted << "/" << m.rows << " | "
      << fixed(m.fit_ms, 0) << " |";
    for (const auto& vendor : vendors) {
      const auto it = m.median_by_vendor.find(vendor);
      s << " " << (it == m.median_by_vendor.end() ? "-" : percent(it->second)) << " |";
    }
    s << "\n";
  }
  if (const auto* best = r.best()) s << "\nBest model: **" << best->summary.model << "**.\n";
  if (!r.not_applicable.empty())
    s << "\nNot applicable to this question (their form cannot predict it): " << comma_list_or_none(r.not_applicable) << ".\n";

  s << "\n## Features kept per fold\n\n| model | held out | kept features | train R^2 | test R^2 | median rel. error |\n"
       "|---|---|---|---:|---:|---:|\n";
  for (const auto& v : r.validations)
    for (const auto& f : v.folds)
      s << "| " << v.summary.model << " | " << cell(f.held_out) << " | " << cell(comma_list_or_none(f.kept)) << " | "
        << fixed(f.train_r2, 3) << " | " << fixed(f.test_r2, 3) << " | " << percent(f.median_rel_error) << " |\n";

  if (!r.ablation.empty()) {
    s << "\n## Feature ablation (thesis Tables 4.7 and 4.8)\n\n"
      << (r.scheme == model::Scheme::UnseenVolume ? "The unseen-volume model (one OLS fit across devices and workloads)"
                                          : "The unseen-GPU model (one OLS fit per workload)")
      << " with each feature choice; train and test R^2 are medians over the folds (test R^2 of one fold: its "
         "held-out predictions against the measurements, as the thesis scores a volume).\n\n"
         "| features | time | train R^2 | test R^2 | median rel. error |\n|---|---|---:|---:|---:|\n";
    for (const auto& a : r.ablation)
      s << "| " << a.label << " | " << (a.log_time ? "log" : "linear") << " | " << fixed(a.train_r2, 3) << " | "
        << fixed(a.test_r2, 3) << " | " << percent(a.median_rel_error) << " |\n";
  }

  s << "\n## Held-out predictions\n\n| model | device | workload | measured ms | predicted ms | 80 % interval ms | "
       "rel. error |\n|---|---|---|---:|---:|---:|---:|\n";
  for (const auto& v : r.validations)
    for (const auto& p : v.predictions) {
      const auto& o = d.rows[p.row];
      s << "| " << v.summary.model << " | " << cell(d.devices[std::size_t(o.device)].name) << " | "
        << cell(d.workloads[std::size_t(o.workload)].name) << " | " << fixed(p.measured_ms, 4) << " | "
        << fixed(p.predicted_ms, 4) << " | " << fixed(p.low_ms, 4) << " - " << fixed(p.high_ms, 4) << " | "
        << percent(p.rel_error) << " |\n";
    }
  return s.str();
}

}  // namespace volperf::report
