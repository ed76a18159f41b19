// One example per subcommand at the end of its --help, and the exit codes where a subcommand has more
// than the global table.
#include <map>

#include "cli/command.hpp"

namespace volperf::cli {

namespace {

const std::map<std::string, std::string>& examples() {
  static const std::map<std::string, std::string> e = {
      {"devices", "volperf devices --json"},
      {"bench", "volperf bench --device 0 --quick"},
      {"collect", "volperf collect --volumes db/volumes --quick"},
      {"render", "volperf render db/volumes/neghip_64x64x64_uint8.nhdr --image 512x512 --frames 10 --out frame.png"},
      {"frame", "volperf frame --volume db/volumes/neghip_64x64x64_uint8.nhdr --image 256x256 --csv frames.csv"},
      {"plan", "volperf plan --volume db/volumes/neghip_64x64x64_uint8.nhdr --fps 30 --image 1920x1080 --top 10"},
      {"catalog", "volperf catalog --search rtx 40"},
      {"volumes inspect", "volperf volumes inspect db/volumes/neghip_64x64x64_uint8.nhdr"},
      {"volumes generate", "volperf volumes generate --kind phantom --dims 128 128 128 --out vols"},
      {"volumes add", "volperf volumes add db/volumes"},
      {"volumes list", "volperf --json volumes list"},
      {"db init", "volperf --db lab.sqlite db init"},
      {"db info", "volperf --db lab.sqlite db info"},
      {"db check", "volperf --json db check"},
      {"export", "volperf export --what averages --format csv --out averages.csv"},
      {"import", "volperf import --devices devices.csv --timings timings.csv --source lab"},
      {"merge", "volperf --db all.sqlite merge node1.sqlite node2.sqlite"},
      {"fit", "volperf fit --csv data.csv --target ms --features bytes,pixels"},
      {"report logo", "volperf report logo --format md --out reports"},
      {"report lovo", "volperf report lovo --format json --out reports"},
      {"report summary", "volperf report summary --format html --out reports"},
  };
  return e;
}

const std::map<std::string, std::string>& exit_codes() {
  static const std::map<std::string, std::string> e = {
      {"collect", "Exit codes besides the global ones (volperf --help):\n"
                  "  130  stopped by SIGINT, 143 by SIGTERM, after the configuration in progress; the run is\n"
                  "       partial: continue it with --resume"},
      {"db check", "Exit code 5 also when the check finds a problem (listed on stderr, and in --json)."},
  };
  return e;
}

void add_footers(CLI::App* app, const std::string& path) {
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
    const std::string name = path.empty() ? sub->get_name() : path + " " + sub->get_name();
    std::string footer;
    if (auto it = examples().find(name); it != examples().end()) footer = "Example:\n  " + it->second;
    if (auto it = exit_codes().find(name); it != exit_codes().end()) footer += (footer.empty() ? "" : "\n\n") + it->second;
    if (!footer.empty()) sub->footer(footer);
    add_footers(sub, name);
  }
}

}  // namespace

void add_subcommand_footers(CLI::App& app) { add_footers(&app, ""); }

}  // namespace volperf::cli
