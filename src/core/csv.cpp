#include "core/csv.hpp"

#include <csv.h>

#include <algorithm>
#include <filesystem>
#include <cstring>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace volperf::csv {
namespace {

// State shared with libcsv's C callbacks. The input is fed one physical line at a time so that the
// line being parsed is known whenever a callback fires.
struct Collector {
  long current_line = 0;
  std::vector<std::string> record;
  long record_line = 0;
  std::vector<Row> records;
};

void on_field(void* data, std::size_t length, void* self) {
  auto& c = *static_cast<Collector*>(self);
  std::string field(static_cast<const char*>(data), data ? length : 0);
  if (c.record.empty()) {
    // A quoted field may span lines: the record starts where its first field started.
    c.record_line = c.current_line - long(std::count(field.begin(), field.end(), '\n'));
  }
  c.record.push_back(std::move(field));
}

void on_record(int, void* self) {
  auto& c = *static_cast<Collector*>(self);
  c.records.push_back({c.record_line, std::move(c.record)});
  c.record.clear();
}

std::string shown(std::string_view value) {
  constexpr std::size_t limit = 40;
  if (value.size() <= limit) return "'" + std::string(value) + "'";
  return "'" + std::string(value.substr(0, limit)) + "...'";
}

std::string lowered(std::string_view text) {
  std::string s(text);
  for (auto& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// A physical line as the parser gets it under Dialect::comments: without a comment ('#' outside quotes to
// the end of the line), and as a bare newline when only blanks are left, which libcsv skips. `quoted`
// carries whether a quoted field is open from one line to the next (doubled quotes toggle it twice).
std::string without_comment(std::string_view line, bool& quoted) {
  const bool quoted_at_start = quoted;
  std::size_t end = 0;
  for (; end < line.size(); ++end) {
    if (line[end] == '"') quoted = !quoted;
    else if (line[end] == '#' && !quoted) break;
  }
  const bool newline = !line.empty() && line.back() == '\n';
  std::string kept(line.substr(0, end == line.size() && newline ? end - 1 : end));
  if (!quoted_at_start && kept.find_first_not_of(" \t\r") == std::string::npos) kept.clear();
  return newline || end < line.size() ? kept + "\n" : kept;
}

}  // namespace

std::optional<double> parse_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

Table Table::read(const std::string& path, const Dialect& dialect) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail_input(path, "is a directory, not a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_input(path, std::string("cannot open the file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail_input(path, "cannot read the file");
  return parse(text.str(), path, dialect);
}

Table Table::parse(std::string_view text, const std::string& file, const Dialect& dialect) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI | CSV_APPEND_NULL) != 0)
    throw Error(ErrorKind::Runtime, file + ": cannot initialise the CSV parser");
  struct Free {
    csv_parser* p;
    ~Free() { csv_free(p); }
  } free_parser{&parser};

  Collector c;
  std::size_t pos = 0;
  bool quoted = false;
  while (pos < text.size()) {
    const std::size_t newline = text.find('\n', pos);
    const std::size_t end = newline == std::string_view::npos ? text.size() : newline + 1;
    ++c.current_line;
    std::string_view line = text.substr(pos, end - pos);
    std::string stripped;
    if (dialect.comments) line = stripped = without_comment(line, quoted);
    const std::size_t n = line.size();
    if (csv_parse(&parser, line.data(), n, on_field, on_record, &c) != n)
      fail_input(file, c.current_line, "malformed CSV (" + std::string(csv_strerror(csv_error(&parser))) +
                                           "): a quote inside an unquoted field or text after a closing quote");
    pos = end;
  }
  if (csv_fini(&parser, on_field, on_record, &c) != 0)
    fail_input(file, c.record_line ? c.record_line : c.current_line, "unterminated quoted field");

  const auto& implicit = dialect.default_header;
  const bool has_header = implicit.empty() || (!c.records.empty() && !c.records.front().cells.empty() &&
                                               lowered(c.records.front().cells.front()) == lowered(implicit.front()));
  if (has_header && c.records.empty()) fail_input(file, "empty file: a header row is required");
  Table t;
  t.file_ = file;
  t.header_ = has_header ? std::move(c.records.front().cells) : implicit;
  t.header_line_ = has_header ? c.records.front().line : 0;
  std::set<std::string> seen;
  for (const auto& name : t.header_) {
    if (name.empty()) fail_input(file, t.header_line_, "the header has an empty column name");
    if (!seen.insert(name).second) fail_input(file, t.header_line_, "column '" + name + "' appears twice in the header");
  }
  for (const auto& column : dialect.required) t.require(column);
  std::string expected = "the header has " + std::to_string(t.header_.size());
  if (!has_header) {
    expected = std::to_string(t.header_.size()) + " are expected (";
    for (std::size_t i = 0; i < implicit.size(); ++i) expected += (i ? "," : "") + implicit[i];
    expected += ")";
  }
  for (std::size_t i = has_header ? 1 : 0; i < c.records.size(); ++i) {
    Row& row = c.records[i];
    if (row.cells.size() != t.header_.size())
      fail_input(file, row.line, std::to_string(row.cells.size()) + " fields where " + expected);
    t.rows_.push_back(std::move(row));
  }
  return t;
}

std::optional<std::size_t> Table::find(std::string_view column) const {
  const auto it = std::find(header_.begin(), header_.end(), column);
  if (it == header_.end()) return std::nullopt;
  return std::size_t(it - header_.begin());
}

std::size_t Table::require(std::string_view column) const {
  if (auto i = find(column)) return *i;
  std::string have;
  for (const auto& h : header_) have += (have.empty() ? "" : ",") + h;
  const std::string problem = "missing column '" + std::string(column) + "' (the header has: " + have + ")";
  if (header_line_ == 0) fail_input(file_, problem);
  fail_input(file_, header_line_, problem);
}

void Table::fail(const Row& row, std::size_t column, const std::string& problem) const {
  fail_input(file_, row.line, "column '" + header_.at(column) + "': " + problem);
}

const std::string& Table::nonempty(const Row& row, std::size_t column) const {
  const std::string& v = row.cells[column];
  if (v.empty()) fail(row, column, "empty cell");
  return v;
}

double Table::number(const Row& row, std::size_t column) const {
  const std::string& v = row.cells[column];
  if (v.empty()) fail(row, column, "empty cell where a number is required");
  if (auto d = parse_double(v)) return *d;
  const auto lower = lowered(v);
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
    fail(row, column, shown(v) + " is not a finite number");
  fail(row, column, shown(v) + " is not a number");
}

std::optional<double> Table::optional_number(const Row& row, std::size_t column) const {
  if (row.cells[column].empty()) return std::nullopt;
  return number(row, column);
}

std::int64_t Table::integer(const Row& row, std::size_t column) const {
  const double d = number(row, column);
  if (d != std::floor(d) || std::fabs(d) > 9.0e15) fail(row, column, shown(row.cells[column]) + " is not an integer");
  return std::int64_t(d);
}

std::string quote(std::string_view field) {
  const bool padded = !field.empty() && (field.front() == ' ' || field.front() == '\t' || field.back() == ' ' ||
                                         field.back() == '\t');  // unquoted, the reader would trim them
  if (!padded && field.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(field);
  std::string out = "\"";
  for (char ch : field) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string line(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + quote(fields[i]);
  return out + "\n";
}

}  // namespace volperf::csv
