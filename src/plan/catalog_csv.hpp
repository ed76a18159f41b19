#pragma once
// The catalog's CSV reader, kept behind one function so it can later be swapped for the project's shared
// reader (src/core/csv.hpp) without touching the catalog's validation.
#include <string>
#include <string_view>
#include <vector>

namespace volperf::plan {

struct CsvRecord {
  long line = 0;  // 1-based line on which the record starts
  std::vector<std::string> cells;
};

// RFC 4180 records: comma-separated, cells optionally in double quotes ("" inside quotes is one quote,
// quoted cells may hold commas and line breaks), LF or CRLF line ends; blank lines are skipped. An
// unterminated quote or text after a closing quote is Error(Input) naming `file` and the line.
std::vector<CsvRecord> read_csv_records(std::string_view text, const std::string& file);

}  // namespace volperf::plan
