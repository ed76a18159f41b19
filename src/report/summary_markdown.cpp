// The collection report in Markdown: the same sections as the HTML one, each figure as its table.
#include <sstream>

#include "report/summary.hpp"
#include "report/summary_figures.hpp"
#include "report/summary_tables.hpp"

namespace volperf::report {
namespace {

std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void table(std::ostringstream& s, const TextTable& t) {
  s << "|";
  for (const auto& h : t.header) s << " " << cell(h) << " |";
  s << "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) s << (i < t.numeric.size() && t.numeric[i] ? "---:|" : "---|");
  s << "\n";
  for (const auto& row : t.rows) {
    s << "|";
    for (const auto& c : row) s << " " << cell(c) << " |";
    s << "\n";
  }
  s << "\n";
}

}  // namespace

std::string summary_markdown(const Summary& r) {
  std::ostringstream s;
  s << "# volperf collection report\n\n" << collection_summary(r) << "\n\nDatabase `" << r.database << "`"
    << (r.filter.empty() ? "" : " (" + r.filter + ")") << ". Generated " << r.generated_at << " by volperf "
    << r.tool_version << ".\n\n" << summary_guide() << "\n\n";
  for (const auto* note : {&r.logo_note, &r.lovo_note})
    if (!note->empty()) s << "> " << *note << "\n\n";
  s << "## Measured times (thesis Fig. 4.8)\n\n";
  table(s, average_times_table(r));
  s << "## Measured vs. predicted per volume (thesis Fig. 4.9)\n\n";
  for (int w : r.volumes_by_resolution()) {
    s << "### " << volume_label(r.data.workloads[std::size_t(w)]) << "\n\n";
    table(s, comparison_table(r, w));
  }
  if (const auto* best = r.best(model::Scheme::UnseenGpu)) {
    s << "## Relative error per GPU, " << best->summary.model << ", GPU held out (thesis Fig. 4.11)\n\n";
    table(s, error_table(r, *best));
  }
  if (!r.splits.empty()) {
    s << "## Split frames: measured vs. predicted\n\n" << split_guide() << "\n\n";
    if (!r.split_note.empty()) s << "> " << r.split_note << "\n\n";
    table(s, split_table(r));
  }
  s << "## Speed vs. error of the models\n\n";
  table(s, speed_vs_error_table(r));
  s << "## Provenance\n\n### Runs\n\n";
  table(s, runs_table(r));
  s << "### Measured devices\n\n";
  table(s, devices_table(r));
  if (!r.provenance.sources.empty()) {
    s << "### Imported measurements (not used in these figures)\n\n";
    table(s, sources_table(r));
  }
  return s.str();
}

}  // namespace volperf::report
