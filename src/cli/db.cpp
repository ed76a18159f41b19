// volperf db init|info|check: create, describe and verify the performance database.
#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "store/database.hpp"

namespace volperf::cli {
namespace {

void run_init(const Globals& g) {
  auto db = store::Database::open(g.db_path);
  if (g.json)
    print_json({{"path", g.db_path}, {"db_schema_version", db.schema_version()}});
  else
    std::printf("%s: schema version %d\n", g.db_path.c_str(), db.schema_version());
}

// info and check only read: a database in a read-only folder or on a read-only medium works, nothing is created.
constexpr store::OpenOptions read_only{.create = false, .read_only = true};

void run_info(const Globals& g) {
  auto db = store::Database::open(g.db_path, read_only);
  const auto counts = store::table_counts(db);
  if (g.json) {
    nlohmann::json tables = nlohmann::json::object();
    for (const auto& [name, n] : counts) tables[name] = n;
    print_json({{"path", g.db_path},
                {"db_schema_version", db.schema_version()},
                {"latest_schema_version", store::latest_schema_version()},
                {"application_id", store::application_id},
                {"tables", tables}});
    return;
  }
  std::printf("database        %s\nschema version  %d (this volperf writes %d)\n", g.db_path.c_str(),
              db.schema_version(), store::latest_schema_version());
  Table table({"table", "rows"});
  for (const auto& [name, n] : counts) table.add({name, std::to_string(n)});
  table.print();
}

void run_check(Globals& g) {
  store::CheckResult result;
  try {
    auto db = store::Database::open(g.db_path, read_only);
    result = store::check(db);
  } catch (const Error& e) {
    // A file too damaged to open is a check result too: --json readers get it on stdout as well.
    if (!g.json || e.kind() != ErrorKind::Database) throw;
    print_json({{"path", g.db_path}, {"ok", false}, {"problems", nlohmann::json::array({std::string(e.what())})}});
    throw;
  }
  if (g.json)
    print_json({{"path", g.db_path}, {"ok", result.problems.empty()}, {"problems", result.problems}});
  else if (result.problems.empty())
    std::printf("%s: ok\n", g.db_path.c_str());
  for (const auto& p : result.problems) log::error(g.db_path + ": " + p);
  if (!result.problems.empty()) g.exit_code = exit_code(ErrorKind::Database);
}

void setup_db(CLI::App& parent, Globals& g) {
  CLI::App* db = parent.add_subcommand("db", "Create, describe and verify the performance database");
  db->require_subcommand(1, 1);
  db->add_subcommand("init", "Create the database (or migrate it to this version's schema)")
      ->callback([&g] { run_init(g); });
  db->add_subcommand("info", "Schema version, path and row counts")->callback([&g] { run_info(g); });
  db->add_subcommand("check", "Integrity and foreign-key check; exit 5 on any problem")
      ->callback([&g] { run_check(g); });
}

VOLPERF_COMMAND("db", setup_db);

}  // namespace
}  // namespace volperf::cli
