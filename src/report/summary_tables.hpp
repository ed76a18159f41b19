#pragma once
// Tables of the collection report as rows of cells, written as HTML or Markdown by the writers.
#include <string>
#include <vector>

#include "report/summary.hpp"

namespace volperf::report {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric;  // right-aligned columns
};

TextTable speed_vs_error_table(const Summary& s);  // per model: both questions' errors and CV times
TextTable runs_table(const Summary& s);
TextTable devices_table(const Summary& s);
TextTable sources_table(const Summary& s);
TextTable average_times_table(const Summary& s);   // Fig. 4.8 as numbers
TextTable comparison_table(const Summary& s, int workload);  // Fig. 4.9 as numbers
TextTable error_table(const Summary& s, const model::Validation& v);  // Fig. 4.11 as numbers
TextTable split_table(const Summary& s);  // split frames: measured vs predicted slowest part and imbalance

// The report's opening paragraph: what was collected and what the figures can and cannot say.
std::string collection_summary(const Summary& s);
std::string summary_guide();
std::string split_guide();  // what the split table compares

}  // namespace volperf::report
