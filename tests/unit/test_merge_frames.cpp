// Merge carries every table a run owns: a guard over the schema (a table neither merged nor listed as not
// merged, with a reason, fails), and a real `volperf frame` run merged into empty and non-empty databases.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <set>

#include "store/database.hpp"
#include "store/merge.hpp"
#include "merge_support.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using namespace volperf;
using test::run_volperf;

namespace {

std::set<std::string> tables(const store::Database& db) {
  std::set<std::string> out;
  for (const auto& [table, n] : store::table_counts(db)) out.insert(table);
  return out;
}

// Tables whose rows belong to a run: a foreign key to run, or to a table that has one.
std::set<std::string> run_owned(const store::Database& db) {
  std::set<std::string> owned = {"run"};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& t : tables(db)) {
      auto s = db.prepare("SELECT \"table\" FROM pragma_foreign_key_list(?)");
      s.bind(1, t);
      while (s.step())
        if (owned.count(s.text(0)) && owned.insert(t).second) grew = true;
    }
  }
  return owned;
}

// The rows of `table` as text, keyed by natural keys and without any local id, so two databases whose ids
// differ compare equal when their content does.
std::vector<std::string> dump(const std::string& path, const std::string& table) {
  auto db = store::Database::open(path, {.create = false, .read_only = true});
  const std::set<std::string> ids = {"frame_id", "model_id", "run_id", "volume_id", "configuration_id"};
  std::string values = "r.uuid";
  auto s = db.prepare("SELECT name FROM pragma_table_info(?)");
  s.bind(1, table);
  while (s.step())
    if (!ids.count(s.text(0))) values += " || '|' || quote(x." + s.text(0) + ")";
  std::string from = " FROM " + table + " x ";
  if (table == "frame_feature")
    from += "JOIN frame f USING (frame_id) JOIN run r ON r.run_id = f.run_id";
  else
    from += "JOIN run r USING (run_id)";
  if (table == "frame")
    values += " || '|' || (SELECT content_hash FROM volume WHERE volume_id = x.volume_id) || '|' || "
              "(SELECT config_hash FROM configuration WHERE configuration_id = x.configuration_id)";
  if (table == "frame_feature") values += " || '|' || f.role || f.seq";
  std::vector<std::string> rows;
  auto q = db.prepare("SELECT " + values + from);
  while (q.step()) rows.push_back(q.text(0));
  std::sort(rows.begin(), rows.end());
  return rows;
}

std::map<std::string, std::int64_t> counts_of(const std::string& path) { return test::table_counts_of(path); }

}  // namespace

TEST_CASE("every table is merged or listed as not merged with a reason, run-owned tables included", "[merge]") {
  test::TempDir dir;
  const auto source = dir.file("source.sqlite");
  store::Database::open(source);
  auto target = store::Database::open(dir.file("target.sqlite"));
  // What merge_one really copies, not a list kept beside it: every table it merged is named in `added`.
  const auto merged = store::merge_databases(target, {source}).at(0).added;
  const auto& not_merged = store::tables_not_merged();
  const auto owned = run_owned(target);
  CHECK(owned.count("sample"));  // the guard sees ownership through another table
  CHECK(owned.count("frame_feature"));
  for (const auto& table : tables(target)) {
    INFO("table " << table << (owned.count(table) ? " (its rows belong to a run)" : ""));
    CHECK(merged.count(table) + not_merged.count(table) == 1);
  }
  for (const auto& [table, reason] : not_merged) {
    INFO("listed as not merged: " << table);
    CHECK(tables(target).count(table));
    CHECK(reason.size() > 20);
  }
  for (const auto& [table, n] : merged) CHECK(tables(target).count(table));
}

TEST_CASE("a volperf frame run merges with every frame, feature and model, merging twice changes nothing", "[merge][frame]") {
  test::TempDir dir;
  const auto vol = volume::write_volume_set(volume::generate("phantom", {24, 24, 16}, 3), dir.path().string(), "phantom").nhdr;
  const auto source = dir.file("frames.sqlite"), empty = dir.file("empty.sqlite"), busy = dir.file("busy.sqlite");
  const auto made = run_volperf("--db " + source + " frame --volume " + vol +
                                " --image 32x24 --repeats 2 --warmup 0 --train 12 --test 4");
  INFO(made.err);
  REQUIRE(made.exit_code == 0);
  REQUIRE(dump(source, "frame").size() == 16);
  REQUIRE(!dump(source, "frame_feature").empty());
  REQUIRE(!dump(source, "frame_model").empty());
  {
    // A target whose ids differ from the source's: another volume and configuration come first.
    auto db = store::Database::open(busy);
    db.exec(R"(INSERT INTO volume (content_hash, name, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
                                   added_at) VALUES ('other-volume', 'other', 'nrrd', 8, 8, 8, 8, 'uint8', 512, 'now'))");
    db.exec("INSERT INTO configuration (config_hash, params) VALUES ('other-config', '{}'), ('other-2', '[]')");
  }
  for (const auto& target : {empty, busy}) {
    INFO("target " << target);
    const auto first = run_volperf("--json --db " + target + " merge " + source);
    INFO(first.err);
    REQUIRE(first.exit_code == 0);
    CHECK(nlohmann::json::parse(first.out)["merged"][0]["added"]["frame"] == 16);
    for (const char* table : {"frame", "frame_feature", "frame_model"}) {
      INFO(table);
      CHECK(dump(target, table) == dump(source, table));
    }
    const auto once = counts_of(target);
    const auto again = run_volperf("--json --db " + target + " merge " + source);
    REQUIRE(again.exit_code == 0);
    CHECK(nlohmann::json::parse(again.out)["merged"][0]["runs_skipped"] == 1);
    CHECK(counts_of(target) == once);
    CHECK(dump(target, "frame_feature") == dump(source, "frame_feature"));
  }
  // The merged database alone refits the run's model.
  const auto refit = run_volperf("--json --db " + busy + " frame --refit latest");
  INFO(refit.err);
  CHECK(refit.exit_code == 0);

  // The same run with one frame measured differently is a conflicting duplicate: named, nothing merged.
  const auto changed = dir.file("changed.sqlite");
  std::filesystem::copy_file(source, changed);
  store::Database::open(changed).exec("UPDATE frame SET median_ms = median_ms * 2, min_ms = min_ms * 2 WHERE seq = 3 AND role = 'test'");
  const auto before = test::read_file(busy);
  const auto refused = run_volperf("--db " + busy + " merge " + changed);
  CHECK(refused.exit_code == 3);
  CHECK_THAT(refused.err, Catch::Contains("conflicting duplicate frame") && Catch::Contains("test frame 3") &&
                              Catch::Contains(changed));
  CHECK(test::read_file(busy) == before);
}
