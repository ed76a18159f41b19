#pragma once
// Subcommands register themselves from their own files (src/cli/<name>.cpp) with
// VOLPERF_COMMAND(name, setup); cli/app.cpp builds the command line from the registry, in the fixed order
// of help_order() (static initialisation runs the registrars in link order, which must not show).
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/run.hpp"

namespace volperf::cli {

// Version of the --json output shapes; bump when a field changes meaning or disappears.
inline constexpr int json_schema_version = 1;

struct Globals {
  std::string db_path;  // --db, or VOLPERF_DB, else paths::default_database() (set once the line is parsed)
  bool json = false;
  bool quiet = false;
  bool verbose = false;
  int exit_code = 0;  // a command that finishes but must report failure (e.g. db check) sets this
};

using Setup = std::function<void(CLI::App& parent, Globals& globals)>;

struct Command {
  std::string name;  // the subcommand its setup adds
  Setup setup;
};

std::vector<Command>& registry();
// Every subcommand's name in the order `volperf --help` lists them: the order of the work (what the machine
// has, measuring it, collecting, the models and the planner, then the tools). A registered command missing
// here, or a setup that does not add the subcommand it is registered as, stops volperf at start (exit 1).
const std::vector<std::string>& help_order();

struct Registrar {
  Registrar(std::string name, Setup setup) { registry().push_back({std::move(name), std::move(setup)}); }
};

#define VOLPERF_CONCAT_INNER(a, b) a##b
#define VOLPERF_CONCAT(a, b) VOLPERF_CONCAT_INNER(a, b)
#define VOLPERF_COMMAND(name, setup) \
  static const ::volperf::cli::Registrar VOLPERF_CONCAT(volperf_command_, __COUNTER__)(name, setup)

// Prints a JSON document on stdout with the top-level "schema_version" field every --json output has.
void print_json(nlohmann::json document);

// Fixed-width text table for human output on stdout.
class Table {
 public:
  explicit Table(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void print() const;
  bool empty() const { return rows_.empty(); }

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

std::string format_bytes(double bytes);  // "8.00 GiB"

// An example (and extra exit codes) at the end of every subcommand's --help; cli/examples.cpp.
void add_subcommand_footers(CLI::App& app);

// --image WIDTHxHEIGHT, both sides within [min_side, max_side]; a usage error (exit 2) otherwise.
struct ImageSize {
  int width = 0, height = 0;
};
ImageSize parse_image_size(const std::string& text, int min_side = 1, int max_side = 16384);
std::string format_fixed(double value, int decimals);

}  // namespace volperf::cli
