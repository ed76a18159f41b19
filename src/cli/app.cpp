#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "build_info.hpp"
#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/host_memory.hpp"
#include "core/log.hpp"
#include "core/output.hpp"
#include "core/paths.hpp"
#include "device/opencl.hpp"

namespace volperf::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

const std::vector<std::string>& help_order() {
  static const std::vector<std::string> order = {"devices", "bench",  "volumes", "render", "collect", "merge",
                                                 "import",  "report", "plan",    "catalog", "frame",  "fit",
                                                 "export",  "db",     "loo-speed"};
  return order;
}

void print_json(nlohmann::json document) {
  nlohmann::json out = {{"schema_version", json_schema_version}};
  for (auto& [key, value] : document.items()) out[key] = std::move(value);
  std::printf("%s\n", out.dump(2).c_str());
}

void Table::print() const {
  std::vector<std::size_t> width(headers_.size());
  for (std::size_t c = 0; c < headers_.size(); ++c) width[c] = headers_[c].size();
  for (const auto& row : rows_)
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < width.size(); ++c) {
      std::string cell = c < cells.size() ? cells[c] : "";
      s += cell + std::string(width[c] - std::min(width[c], cell.size()) + (c + 1 < width.size() ? 2 : 0), ' ');
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    std::printf("%s\n", s.c_str());
  };
  line(headers_);
  for (const auto& row : rows_) line(row);
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024 && u < 4) {
    bytes /= 1024;
    ++u;
  }
  return format_fixed(bytes, u == 0 ? 0 : 2) + " " + units[u];
}

ImageSize parse_image_size(const std::string& text, int min_side, int max_side) {
  const std::string expected = "--image must be WIDTHxHEIGHT (e.g. 512x512), not '" + text + "'";
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) fail_usage(expected);
  ImageSize size;
  for (auto [part, side] : {std::pair{text.substr(0, x), &size.width}, std::pair{text.substr(x + 1), &size.height}}) {
    if (part.find_first_not_of("0123456789") != std::string::npos) fail_usage(expected);
    // Digits only but too many for an int: out of range, not malformed.
    *side = part.size() > 6 ? max_side + 1 : std::stoi(part);
  }
  if (size.width < min_side || size.height < min_side || size.width > max_side || size.height > max_side)
    fail_usage("--image " + text + ": each side must be " + std::to_string(min_side) + ".." + std::to_string(max_side));
  return size;
}

std::string format_fixed(double value, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << value;
  return s.str();
}

static const char* footer = R"(Exit codes:
  0  success
  1  runtime failure (I/O, OpenCL runtime, a kernel that failed)
  2  usage error (unknown subcommand or option, invalid value)
  3  bad input data (volume files, CSV files, headers)
  4  no usable OpenCL platform or device
  5  database unusable (missing directory, locked, newer schema, not a volperf database, damaged)

Run 'volperf <subcommand> --help' for the options of one subcommand.)";

namespace {

// The registered subcommands in help_order(), each checked to add the subcommand it is registered as.
void add_commands(CLI::App& app, Globals& g) {
  auto& commands = registry();
  const auto& order = help_order();
  auto place = [&order](const Command& c) {
    const auto it = std::find(order.begin(), order.end(), c.name);
    if (it == order.end())
      throw Error(ErrorKind::Runtime, "subcommand '" + c.name + "' has no place in cli::help_order()");
    return it - order.begin();
  };
  std::sort(commands.begin(), commands.end(), [&](const Command& a, const Command& b) { return place(a) < place(b); });
  const CLI::App& built = app;
  for (auto& c : commands) {
    c.setup(app, g);
    if (built.get_subcommands([&c](const CLI::App* s) { return s->get_name() == c.name; }).size() != 1)
      throw Error(ErrorKind::Runtime,
                  "subcommand '" + c.name + "' was registered but its setup added no such subcommand");
  }
}

}  // namespace

int run(int argc, char** argv) {
  output::buffer_stdout();
  CLI::App app{"volperf: measured GPU performance for volume rendering, and the models that plan with it."};
  app.name("volperf");
  app.footer(footer);
  app.set_version_flag("--version", std::string(build::version) + " (" + build::git_revision + ")");
  app.require_subcommand(1, 1);
  app.fallthrough();

  Globals g;
  app.add_option("--db", g.db_path, "performance database (default db/volperf.sqlite where the working directory has a db/ "
                                    "folder, else ~/.local/share/volperf/volperf.sqlite)")
      ->envname("VOLPERF_DB");
  app.add_flag("--json", g.json, "machine-readable output on stdout (has a schema_version field)");
  auto* quiet = app.add_flag("-q,--quiet", g.quiet, "no progress or informational messages on stderr (warnings and "
                                                    "errors still appear: they qualify the result)");
  app.add_flag("-v,--verbose", g.verbose, "more detail on stderr")->excludes(quiet);
  app.parse_complete_callback([&g] {
    log::set_level(g.quiet ? log::Level::Quiet : g.verbose ? log::Level::Verbose : log::Level::Normal);
    if (g.db_path.empty()) g.db_path = paths::default_database();
  });

  try {  // a registration mistake leaves no command line to parse
    add_commands(app, g);
  } catch (const Error& e) {
    log::error(e.what());
    return exit_code(e.kind());
  }
  add_subcommand_footers(app);

  // Help and version text go to stdout too: a write error there is an error like any other.
  auto finish_help = [&app](const CLI::Error& e) {
    const int code = app.exit(e);
    try {
      output::finish_stdout();
    } catch (const Error& failure) {
      log::error(failure.what());
      return exit_code(failure.kind());
    }
    return code;
  };
  try {
    app.parse(argc, argv);
    // Here, not after run() returns: stdout's last buffer is written now, and a failure must change the exit code.
    output::finish_stdout();
    if (const double peak = host::peak_resident_bytes(); peak > 0)
      log::verbose("peak resident memory " + format_bytes(peak) + " (" + std::to_string(std::int64_t(peak)) + " bytes)");
  } catch (const CLI::CallForHelp& e) {
    return finish_help(e);
  } catch (const CLI::CallForAllHelp& e) {
    return finish_help(e);
  } catch (const CLI::CallForVersion& e) {
    return finish_help(e);
  } catch (const CLI::ParseError& e) {
    std::string message = e.what();
    if (app.get_subcommands().empty()) {
      for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--db") {
          ++i;
          continue;
        }
        if (!arg.empty() && arg[0] != '-') {
          message = "unknown subcommand '" + arg + "'; run 'volperf --help' for the list";
          break;
        }
      }
      if (argc == 1) message = "a subcommand is required; run 'volperf --help' for the list";
    }
    log::error(message);
    return exit_code(ErrorKind::Usage);
  } catch (const Error& e) {
    log::error(e.what());
    return exit_code(e.kind());
  } catch (const cl::Error& e) {
    log::error(std::string("OpenCL call ") + e.what() + " failed: " + device::cl_error_name(e.err()));
    return exit_code(ErrorKind::Runtime);
  } catch (const std::exception& e) {
    log::error(e.what());
    return exit_code(ErrorKind::Runtime);
  }
  return g.exit_code;
}

}  // namespace volperf::cli
