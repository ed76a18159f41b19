#pragma once
// Strict CSV input shared by every command that reads tables (fit, import, catalog, transfer functions),
// and the quoting every CSV output uses (export, frame --csv). Parsing is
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

// What a reader accepts beyond RFC 4180 with a header row; the defaults are plain strict CSV.
struct Dialect {
  // Columns the header must have: checked before the rows, so a missing column is reported as that.
  std::vector<std::string> required;
  // '#' outside quotes starts a comment that runs to the end of the line; a line holding nothing but
  // blanks and a comment is skipped like an empty one.
  bool comments = false;
  // Non-empty: the header row is optional. A first record whose first cell is this header's first cell
  // (ignoring case) is the header; otherwise every record is data and these are the column names.
  std::vector<std::string> default_header;
};

struct Row {
  long line = 0;  // 1-based physical line on which the record starts (the header is line 1)
  std::vector<std::string> cells;
};

class Table {
 public:
  // Reads and parses a file; every problem is an ErrorKind::Input naming the file (and line).
  static Table read(const std::string& path, const Dialect& dialect = {});
  // Parses text already in memory; `file` names it in messages.
  static Table parse(std::string_view text, const std::string& file, const Dialect& dialect = {});

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  long header_line() const { return header_line_; }  // 0 when the file has none (Dialect::default_header)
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
  long header_line_ = 0;
  std::vector<Row> rows_;
};

// The one quoting rule of every CSV volperf writes (RFC 4180, so Table reads it back field for field): a
// field holding a comma, quote, CR or LF, or starting or ending with a space or tab (which the reader
// trims from unquoted fields), is quoted with its quotes doubled; any other field is written as it is.
std::string quote(std::string_view field);
// One record: the fields quoted as above, separated by commas, with a trailing "\n".
std::string line(const std::vector<std::string>& fields);

// Strict parse of a whole string as a finite double; nullopt for anything else.
std::optional<double> parse_double(std::string_view text);

}  // namespace volperf::csv
