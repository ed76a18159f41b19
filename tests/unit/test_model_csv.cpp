// The shared strict CSV reader (src/core/csv.hpp).
#include <catch2/catch.hpp>

#include "core/csv.hpp"
#include "core/error.hpp"

using volperf::csv::Table;

namespace {

// The message of the input error a parse raises (fails the test when none is raised).
std::string input_error(const std::string& text) {
  try {
    Table::parse(text, "t.csv");
  } catch (const volperf::Error& e) {
    CHECK(e.kind() == volperf::ErrorKind::Input);
    return e.what();
  }
  FAIL("no error for: " << text);
  return "";
}

}  // namespace

TEST_CASE("CSV: quoted fields, CRLF, a byte order mark and the starting line of each record", "[model]") {
  const auto t = Table::parse("\xEF\xBB\xBF" "a,b\r\n1,\"x, y\"\r\n\r\n2,\"two\nlines\"\r\n3,\"say \"\"hi\"\"\"\r\n", "t.csv");
  REQUIRE(t.header() == std::vector<std::string>{"a", "b"});
  REQUIRE(t.size() == 3);
  CHECK(t.rows()[0].line == 2);
  CHECK(t.rows()[0].cells[1] == "x, y");
  CHECK(t.rows()[1].line == 4);  // after a blank line
  CHECK(t.rows()[1].cells[1] == "two\nlines");
  CHECK(t.rows()[2].line == 6);  // the quoted newline counted
  CHECK(t.rows()[2].cells[1] == "say \"hi\"");
  CHECK(t.number(t.rows()[2], 0) == 3);
}

TEST_CASE("CSV: structural errors name the file and line", "[model]") {
  CHECK_THAT(input_error(""), Catch::Contains("t.csv: empty file"));
  CHECK_THAT(input_error("a,b\n1,2\n3\n"), Catch::StartsWith("t.csv:3: 1 fields where the header has 2"));
  CHECK_THAT(input_error("a,a\n1,2\n"), Catch::StartsWith("t.csv:1: column 'a' appears twice"));
  CHECK_THAT(input_error("a,b\n1,x\"y\n"), Catch::StartsWith("t.csv:2: malformed CSV"));
  CHECK_THAT(input_error("a,b\n1,\"open\n"), Catch::StartsWith("t.csv:2: unterminated quoted field"));
}

TEST_CASE("CSV: numbers are strict and errors name line, column and value", "[model]") {
  const auto t = Table::parse("x,y\n1.5e3,nan\n+2,inf\n3 ,abc\n,4\n", "t.csv");
  const auto& r = t.rows();
  CHECK(t.number(r[0], 0) == 1500);
  CHECK(t.number(r[1], 0) == 2);
  CHECK(t.number(r[2], 0) == 3);  // unquoted fields lose surrounding spaces
  auto message = [&](std::size_t row, std::size_t col) -> std::string {
    try {
      t.number(r[row], col);
    } catch (const volperf::Error& e) {
      return e.what();
    }
    return "";
  };
  CHECK(message(0, 1) == "t.csv:2: column 'y': 'nan' is not a finite number");
  CHECK(message(1, 1) == "t.csv:3: column 'y': 'inf' is not a finite number");
  CHECK(message(2, 1) == "t.csv:4: column 'y': 'abc' is not a number");
  CHECK(message(3, 0) == "t.csv:5: column 'x': empty cell where a number is required");
  CHECK_FALSE(t.optional_number(r[3], 0).has_value());
  CHECK_THROWS_WITH(t.require("z"), Catch::StartsWith("t.csv:1: missing column 'z' (the header has: x,y)"));
  CHECK(t.integer(r[0], 0) == 1500);
  const auto fraction = Table::parse("n\n2.5\n", "i.csv");
  CHECK_THROWS_WITH(fraction.integer(fraction.rows()[0], 0), "i.csv:2: column 'n': '2.5' is not an integer");
}

TEST_CASE("CSV: quote() round-trips through the reader", "[model]") {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"x\"", " padded ", "two\nlines"};
  std::string text = "f\n";
  for (const auto& f : fields) text += volperf::csv::quote(f) + "\n";
  const auto t = Table::parse(text, "q.csv");
  REQUIRE(t.size() == fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) CHECK(t.rows()[i].cells[0] == fields[i]);
}

TEST_CASE("CSV dialect: comments outside quotes, an optional header, lines kept", "[model]") {
  volperf::csv::Dialect d;
  d.comments = true;
  d.default_header = {"x", "y"};
  const auto plain = Table::parse("# about\n1,2 # first\n\n  # indented\n\"#3\",\"a\nb # kept\"\n", "c.csv", d);
  CHECK(plain.header() == std::vector<std::string>{"x", "y"});
  CHECK(plain.header_line() == 0);
  REQUIRE(plain.size() == 2);
  CHECK(plain.rows()[0].line == 2);
  CHECK(plain.rows()[0].cells == std::vector<std::string>{"1", "2"});
  CHECK(plain.rows()[1].line == 5);
  CHECK(plain.rows()[1].cells == std::vector<std::string>{"#3", "a\nb # kept"});
  const auto headed = Table::parse("# c\nX,why\n1,2\n", "h.csv", d);
  CHECK(headed.header() == std::vector<std::string>{"X", "why"});  // recognised by its first cell, any case
  CHECK(headed.header_line() == 2);
  REQUIRE(headed.size() == 1);
  CHECK(headed.rows()[0].line == 3);
  CHECK(Table::parse("", "e.csv", d).size() == 0);  // no header needed, so an empty file has no rows
  CHECK_THROWS_WITH(Table::parse("1,2\n3\n", "f.csv", d), Catch::StartsWith("f.csv:2: 1 fields where 2 are expected (x,y)"));
  // Without the dialect '#' is data, as before.
  const auto strict = Table::parse("a\n#1\n", "s.csv");
  CHECK(strict.rows()[0].cells[0] == "#1");
}
