// The collection report as one self-contained HTML file: inline CSS and SVG, no scripts, nothing fetched.
#include <sstream>

#include "core/util.hpp"
#include "report/report.hpp"
#include "report/summary.hpp"
#include "report/summary_figures.hpp"
#include "report/summary_tables.hpp"
#include "report/svg.hpp"

namespace volperf::report {
namespace {

using svg::escape;

const char* summary_css = R"(body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:3px 8px}
td.n{text-align:right}th{background:#f3f3f3}figure{margin:1.5em 0;overflow-x:auto}
figcaption{font-size:13px;color:#555;max-width:900px}.note{color:#555;font-size:13px}
.warn{background:#fff4e0;border-left:4px solid #E69F00;padding:.5em 1em})";

void table(std::ostringstream& s, const TextTable& t) {
  s << "<table><tr>";
  for (const auto& h : t.header) s << "<th>" << escape(h) << "</th>";
  s << "</tr>\n";
  for (const auto& row : t.rows) {
    s << "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i)
      s << (i < t.numeric.size() && t.numeric[i] ? "<td class=n>" : "<td>") << escape(row[i]) << "</td>";
    s << "</tr>\n";
  }
  s << "</table>\n";
}

void figure(std::ostringstream& s, const std::string& attributes, const std::string& chart, const std::string& caption) {
  s << "<figure " << attributes << ">" << chart << "<figcaption>" << escape(caption) << "</figcaption></figure>\n";
}

}  // namespace

std::string summary_html(const Summary& r) {
  std::ostringstream s;
  const char* title = "volperf collection report";
  s << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << title << "</title><style>" << summary_css
    << "</style></head><body>\n<h1>" << title << "</h1>\n<p>" << escape(collection_summary(r)) << "</p>\n"
    << "<p class=note>Database " << escape(r.database) << (r.filter.empty() ? "" : " (" + escape(r.filter) + ")")
    << ". Generated " << escape(r.generated_at) << " by volperf " << escape(r.tool_version) << ".</p>\n<p>"
    << escape(summary_guide()) << "</p>\n";
  for (const auto* note : {&r.logo_note, &r.lovo_note})
    if (!note->empty()) s << "<p class=warn>" << escape(*note) << "</p>\n";

  s << "<h2>Measured times</h2>\n";
  figure(s, "id=\"fig-4-8\"", svg::render(average_times_chart(r)),
         "Volumes ordered by resolution, smallest left; one bar per device.");
  table(s, average_times_table(r));

  s << "<h2>Measured vs. predicted per volume</h2>\n";
  int index = 0;
  for (int w : r.volumes_by_resolution()) {
    const auto c = compare_volume(r, w);
    figure(s, "class=\"volume-plot\" id=\"fig-volume-" + std::to_string(index++) + "\"", svg::render(comparison_chart(r, c)),
           "Measured (first bar) and held-out predictions of " + c.volume +
               "; a negative bar is a negative predicted time, a known weakness of the thesis's linear model." +
               (c.silent.empty() ? "" : " No prediction here from: " + util::join(c.silent, ", ") + "."));
  }

  s << "<h2>Relative error per GPU</h2>\n";
  if (const auto* best = r.best(model::Scheme::UnseenGpu)) {
    figure(s, "id=\"fig-4-11\"", svg::render(error_per_gpu_by_volume(r, *best)),
           "One bar per volume; the best unseen-GPU model by median error.");
    table(s, error_table(r, *best));
  }
  if (!r.logo.empty())
    figure(s, "id=\"fig-error-logo\"", svg::render(error_per_gpu_by_model(r, model::Scheme::UnseenGpu)),
           "Median over the device's volumes, each model fitted without that device.");
  if (!r.lovo.empty())
    figure(s, "id=\"fig-error-lovo\"", svg::render(error_per_gpu_by_model(r, model::Scheme::UnseenVolume)),
           "Median over the device's volumes, each model fitted without the volume it predicts.");
  if (r.logo.empty() && r.lovo.empty()) s << "<p>No model could be cross-validated on this collection.</p>\n";

  if (!r.splits.empty()) {
    s << "<h2>Split frames: measured vs. predicted</h2>\n<p>" << escape(split_guide()) << "</p>\n";
    if (!r.split_note.empty()) s << "<p class=warn>" << escape(r.split_note) << "</p>\n";
    table(s, split_table(r));
  }
  s << "<h2>Speed vs. error of the models</h2>\n";
  table(s, speed_vs_error_table(r));
  s << "<h2>Provenance</h2>\n<h3>Runs</h3>\n";
  table(s, runs_table(r));
  s << "<h3>Measured devices</h3>\n";
  table(s, devices_table(r));
  if (!r.provenance.sources.empty()) {
    s << "<h3>Imported measurements (not used in these figures)</h3>\n";
    table(s, sources_table(r));
  }
  s << "</body></html>\n";
  return s.str();
}

}  // namespace volperf::report
