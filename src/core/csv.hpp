#pragma once
// Strict CSV input shared by every command that reads tables (fit, import, catalog). Parsing is
// libcsv's RFC 4180 strict mode; this layer adds what libcsv leaves to its caller: a header row with
// unique names, the same field count on every row, the physical line each record starts on, and
// typed cell access whose errors read "FILE:LINE: column 'c': 'value' is not a number".
// Unquoted fields lose surrounding spaces and tabs (libcsv's default); quoted ones keep them.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace volperf::csv {

struct Row {
  long line = 0;  // 1-based physical line on which the record starts (the header is line 1)
  std::vector<std::string> cells;
};

class Table {
 public:
  // Reads and parses a file; every problem is an ErrorKind::Input naming the file (and line).
  static Table read(const std::string& path);
  // Parses text already in memory; `file` names it in messages. Columns in `required` must be in the
  // header: checked before the rows, so a missing column is reported as that, not as a field count.
  static Table parse(std::string_view text, const std::string& file, const std::vector<std::string>& required = {});

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<Row>& rows() const { return rows_; }
  std::size_t size() const { return rows_.size(); }

  std::optional<std::size_t> find(std::string_view column) const;
  // The index of a column that must exist; otherwise an input error naming the header line.
  std::size_t require(std::string_view column) const;

  const std::string& text(const Row& row, std::size_t column) const { return row.cells[column]; }
  // Non-empty text; an empty cell is an error.
  const std::string& nonempty(const Row& row, std::size_t column) const;
  // A finite decimal number (no NaN, no Inf, nothing after the number).
  double number(const Row& row, std::size_t column) const;
  // Empty cell -> nullopt, else as number().
  std::optional<double> optional_number(const Row& row, std::size_t column) const;
  std::int64_t integer(const Row& row, std::size_t column) const;

  // Throws the input error "FILE:LINE: column 'c': problem" for a cell.
  [[noreturn]] void fail(const Row& row, std::size_t column, const std::string& problem) const;

 private:
  std::string file_;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

// Quotes a field for writing when it holds a comma, quote, CR or LF (RFC 4180), else returns it as is.
std::string quote(std::string_view field);

// Strict parse of a whole string as a finite double; nullopt for anything else.
std::optional<double> parse_double(std::string_view text);

}  // namespace volperf::csv
