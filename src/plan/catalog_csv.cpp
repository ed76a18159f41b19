#include "plan/catalog_csv.hpp"

#include "core/error.hpp"

namespace volperf::plan {

std::vector<CsvRecord> read_csv_records(std::string_view text, const std::string& file) {
  std::vector<CsvRecord> records;
  CsvRecord record;
  std::string cell;
  long line = 1;
  bool in_quotes = false, after_quote = false, record_has_text = false;
  record.line = line;

  auto end_cell = [&] {
    record.cells.push_back(std::move(cell));
    cell.clear();
    after_quote = false;
  };
  auto end_record = [&] {
    if (record_has_text) {
      end_cell();
      records.push_back(std::move(record));
    }
    record = CsvRecord{};
    cell.clear();
    after_quote = false;
    record_has_text = false;
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        in_quotes = false;
        after_quote = true;
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
      continue;
    }
    if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') continue;
    if (c == '\n') {
      end_record();
      record.line = ++line;
      continue;
    }
    record_has_text = true;
    if (c == ',') {
      end_cell();
    } else if (after_quote) {
      fail_input(file, line, "text after a closing quote");
    } else if (c == '"' && cell.empty()) {
      in_quotes = true;
    } else {
      cell += c;
    }
  }
  if (in_quotes) fail_input(file, record.line, "a quoted cell is not closed before the end of the file");
  end_record();
  return records;
}

}  // namespace volperf::plan
