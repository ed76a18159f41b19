// The HTML report: one self-contained file (inline CSS and SVG, no scripts, nothing fetched).
// Plots are built from report::svg charts; add a plot by adding a function that returns a chart.
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/stats.hpp"
#include "core/util.hpp"
#include "report/report.hpp"
#include "report/svg.hpp"

namespace volperf::report {
namespace {

using svg::escape;

const char* report_css = R"(body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:3px 8px}
td.n{text-align:right}th{background:#f3f3f3}details{margin:.5em 0}figure{margin:1.5em 0}
figcaption{font-size:13px;color:#555;max-width:760px}.note{color:#555;font-size:13px})";

// The thesis model answering this question, for the comparison plots.
std::string thesis_model(model::Scheme s) { return s == model::Scheme::UnseenVolume ? "thesis-unseen-volume" : "thesis-unseen-gpu"; }

std::vector<const model::Validation*> compared(const Report& r) {
  std::vector<const model::Validation*> out;
  std::set<std::string> seen;
  for (const auto* v : {r.best(), r.find(thesis_model(r.scheme)), r.find("naive-ratio")})
    if (v && seen.insert(v->summary.model).second) out.push_back(v);
  return out;
}

svg::BarChart summary_chart(const Report& r) {
  svg::BarChart c;
  c.title = "Median relative error by model";
  c.y_label = "median relative error (%)";
  c.y_max = 200;
  std::set<std::string> vendors;
  for (const auto& d : r.data->devices) vendors.insert(d.vendor);
  svg::Series all{"all devices", {}, ""};
  std::map<std::string, svg::Series> per;
  for (const auto& v : r.validations) {
    c.categories.push_back(v.summary.model);
    all.values.push_back(100 * v.summary.median_rel_error);
    for (const auto& vendor : vendors) {
      const auto it = v.summary.median_by_vendor.find(vendor);
      per[vendor].label = vendor;
      per[vendor].values.push_back(it == v.summary.median_by_vendor.end() ? NAN : 100 * it->second);
    }
  }
  c.series.push_back(all);
  for (auto& [vendor, series] : per) c.series.push_back(series);
  return c;
}

// Median error per held-out group (device for UnseenGpu, workload family for UnseenVolume) for the compared models.
svg::BarChart per_group_chart(const Report& r) {
  const auto& d = *r.data;
  const bool logo = r.scheme == model::Scheme::UnseenGpu;
  svg::BarChart c;
  c.title = logo ? "Median relative error per held-out GPU" : "Median relative error per workload family";
  c.y_label = "median relative error (%)";
  c.y_max = 200;
  std::set<std::string> groups;
  for (const auto& o : d.rows) groups.insert(logo ? d.devices[std::size_t(o.device)].name : d.workloads[std::size_t(o.workload)].family);
  c.categories.assign(groups.begin(), groups.end());
  for (const auto* v : compared(r)) {
    std::map<std::string, std::vector<double>> errors;
    for (const auto& p : v->predictions) {
      const auto& o = d.rows[p.row];
      if (std::isfinite(p.rel_error))
        errors[logo ? d.devices[std::size_t(o.device)].name : d.workloads[std::size_t(o.workload)].family].push_back(p.rel_error);
    }
    svg::Series s{v->summary.model, {}, ""};
    for (const auto& g : c.categories) s.values.push_back(errors[g].empty() ? NAN : 100 * stats::median(errors[g]));
    c.series.push_back(s);
  }
  c.width = std::max(760, int(c.categories.size()) * 28 + 220);
  return c;
}

svg::Scatter measured_vs_predicted(const Report& r) {
  const auto& d = *r.data;
  svg::Scatter c;
  c.title = "Measured vs. predicted (held out)";
  c.x_label = "measured time (ms, as recorded by the source)";
  c.y_label = "predicted time (ms)";
  c.log_x = c.log_y = c.diagonal = true;
  for (const auto* v : compared(r)) {
    svg::ScatterSeries s{v->summary.model, {}, ""};
    int hidden = 0;
    for (const auto& p : v->predictions) {
      if (!(p.predicted_ms > 0)) {
        hidden += std::isfinite(p.predicted_ms);
        continue;
      }
      const auto& o = d.rows[p.row];
      s.points.push_back({p.measured_ms, p.predicted_ms,
                          d.devices[std::size_t(o.device)].name + " / " + d.workloads[std::size_t(o.workload)].name});
    }
    if (hidden) s.label += " (" + std::to_string(hidden) + " predictions <= 0 not shown)";
    c.series.push_back(s);
  }
  return c;
}

void figure(std::ostringstream& s, const std::string& chart, const std::string& caption) {
  s << "<figure>" << chart << "<figcaption>" << escape(caption) << "</figcaption></figure>\n";
}

void summary_table(std::ostringstream& s, const Report& r) {
  s << "<table><tr><th>model</th><th>median rel. error</th><th>mean rel. error</th><th>R&sup2; (ms)</th>"
       "<th>R&sup2; (log)</th><th>coverage 80</th><th>predicted</th><th>fit + CV ms</th></tr>\n";
  for (const auto& v : r.validations) {
    const auto& m = v.summary;
    s << "<tr><td>" << escape(m.model) << "</td><td class=n>" << percent(m.median_rel_error) << "</td><td class=n>"
      << percent(m.mean_rel_error) << "</td><td class=n>" << fixed(m.r2, 3) << "</td><td class=n>" << fixed(m.r2_log, 3)
      << "</td><td class=n>" << fixed(m.coverage_80, 2) << "</td><td class=n>" << m.predicted << "/" << m.rows << "</td><td class=n>" << fixed(m.fit_ms, 0) << "</td></tr>\n";
  }
  s << "</table>\n";
}

void detail_tables(std::ostringstream& s, const Report& r) {
  const auto& d = *r.data;
  if (!r.ablation.empty()) {
    s << "<h2>Feature ablation (thesis Tables 4.7 and 4.8)</h2><table><tr><th>features</th><th>time</th>"
         "<th>train R&sup2;</th><th>test R&sup2;</th><th>median rel. error</th></tr>\n";
    for (const auto& a : r.ablation)
      s << "<tr><td>" << escape(a.label) << "</td><td>" << (a.log_time ? "log" : "linear") << "</td><td class=n>"
        << fixed(a.train_r2, 3) << "</td><td class=n>" << fixed(a.test_r2, 3) << "</td><td class=n>"
        << percent(a.median_rel_error) << "</td></tr>\n";
    s << "</table>\n";
  }
  s << "<h2>Per model: features kept and held-out predictions</h2>\n";
  for (const auto& v : r.validations) {
    s << "<details><summary>" << escape(v.summary.model) << "</summary><table><tr><th>held out</th><th>kept features"
      << "</th><th>train R&sup2;</th><th>test R&sup2;</th><th>median rel. error</th></tr>\n";
    for (const auto& f : v.folds) {
      s << "<tr><td>" << escape(f.held_out) << "</td><td>" << escape(util::join(f.kept, ", ")) << "</td><td class=n>" << fixed(f.train_r2, 3)
        << "</td><td class=n>" << fixed(f.test_r2, 3) << "</td><td class=n>" << percent(f.median_rel_error) << "</td></tr>\n";
    }
    s << "</table><table><tr><th>device</th><th>workload</th><th>measured ms</th><th>predicted ms</th><th>80 % interval ms</th><th>rel. error</th></tr>\n";
    for (const auto& p : v.predictions) {
      const auto& o = d.rows[p.row];
      s << "<tr><td>" << escape(d.devices[std::size_t(o.device)].name) << "</td><td>"
        << escape(d.workloads[std::size_t(o.workload)].name) << "</td><td class=n>" << fixed(p.measured_ms, 4)
        << "</td><td class=n>" << fixed(p.predicted_ms, 4) << "</td><td class=n>" << fixed(p.low_ms, 4) << " - "
        << fixed(p.high_ms, 4) << "</td><td class=n>" << percent(p.rel_error) << "</td></tr>\n";
    }
    s << "</table></details>\n";
  }
}

}  // namespace

std::string to_html(const Report& r) {
  std::ostringstream s;
  s << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(title(r))
    << "</title><style>" << report_css << "</style></head><body>\n<h1>" << escape(title(r)) << "</h1>\n";
  s << "<p class=note>" << r.data->devices.size() << " devices, " << r.data->workloads.size() << " workloads, "
    << r.data->rows.size() << " timings from " << escape(r.database) << (r.filter.empty() ? "" : " (" + escape(r.filter) + ")")
    << ". Generated " << escape(r.generated_at) << " by volperf " << escape(r.tool_version) << ".</p>\n<p>"
    << escape(how_to_read(r)) << "</p>\n<h2>Summary</h2>\n";
  summary_table(s, r);
  if (const auto* best = r.best()) s << "<p>Best model: <b>" << escape(best->summary.model) << "</b>.</p>\n";
  figure(s, svg::render(summary_chart(r)), "Bars above 200 % are clipped and labelled with their value.");
  figure(s, svg::render(per_group_chart(r)), "The best model beside the thesis model and the naive reference.");
  figure(s, svg::render(measured_vs_predicted(r)), "Log-log; the dashed line is a perfect prediction.");
  detail_tables(s, r);
  s << "</body></html>\n";
  return s.str();
}

}  // namespace volperf::report
