#include "store/merge_copy.hpp"

#include <map>
#include <set>

#include "core/error.hpp"

namespace volperf::store::merge_detail {

std::string for_alias(std::string sql, const std::string& alias) {
  for (std::size_t at = sql.find("src."); at != std::string::npos; at = sql.find("src.", at + alias.size()))
    sql.replace(at, 3, alias);
  return sql;
}

namespace {

// The rows of one table to copy: `local_id` is the target's own INTEGER PRIMARY KEY (left out, SQLite
// assigns a new one; empty for WITHOUT ROWID tables), `remap` gives the target value of each column that
// holds another table's local id (through the joins in `from`), and `from` joins and filters the source
// rows, read as `x`.
struct Copy {
  std::string table;
  std::string local_id;
  std::map<std::string, std::string> remap;
  std::string from;
};

// Every other column is copied under its own name, taken from the target's PRAGMA table_info: the source
// has the same schema version (merge refuses any other), so a column a migration adds is carried over
// without a change here.
std::int64_t copy_rows(const Database& db, const std::string& alias, const Copy& copy) {
  std::string names, values;
  std::set<std::string> seen;
  Statement s = db.prepare("SELECT name FROM pragma_table_info(?, 'main') ORDER BY cid");
  s.bind(1, copy.table);
  while (s.step()) {
    const std::string column = s.text(0);
    seen.insert(column);
    if (column == copy.local_id) continue;
    const auto mapped = copy.remap.find(column);
    names += (names.empty() ? "" : ", ") + column;
    values += (values.empty() ? "" : ", ") + (mapped == copy.remap.end() ? "x." + column : mapped->second);
  }
  // A renamed or dropped column must fail loudly here rather than copy ids unmapped.
  std::vector<std::string> expected;
  for (const auto& [column, value] : copy.remap) expected.push_back(column);
  if (!copy.local_id.empty()) expected.push_back(copy.local_id);
  for (const auto& column : expected)
    if (!seen.count(column))
      throw Error(ErrorKind::Runtime, "merge: table " + copy.table + " has no column " + column);
  db.exec(for_alias("INSERT INTO main." + copy.table + " (" + names + ") SELECT " + values + " FROM src." +
                        copy.table + " x " + copy.from,
                    alias));
  return db.changes();
}

const std::string device_map = "JOIN src.device sd ON sd.device_id = x.device_id "
                               "JOIN main.device md ON md.fingerprint = sd.fingerprint ";
const std::string volume_map = "JOIN src.volume sv ON sv.volume_id = x.volume_id "
                               "JOIN main.volume mv ON mv.content_hash = sv.content_hash ";
const std::string configuration_map = "JOIN src.configuration sc ON sc.configuration_id = x.configuration_id "
                                      "JOIN main.configuration mc ON mc.config_hash = sc.config_hash ";
const std::string run_map = "JOIN temp.run_map map ON map.src_id = x.run_id ";

}  // namespace

MergeCounts merge_one(const Database& db, const std::string& alias) {
  MergeCounts c;
  auto copy = [&](const Copy& what) { c.added[what.table] = copy_rows(db, alias, what); };
  auto exec = [&](const std::string& sql) { db.exec(for_alias(sql, alias)); };

  // Rows with natural keys: added where the key is new (refuse_conflicts saw to equal content otherwise).
  copy({"device", "device_id", {}, "WHERE x.fingerprint NOT IN (SELECT fingerprint FROM main.device)"});
  copy({"volume", "volume_id", {}, "WHERE x.content_hash NOT IN (SELECT content_hash FROM main.volume)"});
  copy({"configuration", "configuration_id", {},
        "WHERE x.config_hash NOT IN (SELECT config_hash FROM main.configuration)"});
  copy({"external_source", "source_id", {}, "WHERE x.name NOT IN (SELECT name FROM main.external_source)"});
  copy({"external_timing", "timing_id", {{"source_id", "ms.source_id"}, {"device_id", "md.device_id"}},
        "JOIN src.external_source ss ON ss.source_id = x.source_id JOIN main.external_source ms ON ms.name = ss.name " +
            device_map + "WHERE true ON CONFLICT (source_id, device_id, workload) DO NOTHING"});

  // A temp table `name` (src_id, dst_id) filled by `rows`, the source's local ids and the target's.
  auto id_map = [&](const std::string& name, const std::string& rows) {
    exec("DROP TABLE IF EXISTS temp." + name);
    exec("CREATE TEMP TABLE " + name + " (src_id INTEGER PRIMARY KEY, dst_id INTEGER)");
    exec("INSERT INTO temp." + name + " (src_id, dst_id) " + rows);
  };
  // Runs new to the target, with everything that hangs off them; temp tables map their local ids. A run
  // already there is skipped whole, so merging twice adds nothing.
  id_map("run_map", "SELECT run_id, NULL FROM src.run WHERE uuid NOT IN (SELECT uuid FROM main.run)");
  const std::int64_t new_runs = db.changes();
  c.runs_skipped = db.scalar_int(for_alias("SELECT count(*) FROM src.run", alias)) - new_runs;
  copy({"run", "run_id", {{"device_id", "md.device_id"}},
        run_map + "LEFT JOIN src.device sd ON sd.device_id = x.device_id "
                  "LEFT JOIN main.device md ON md.fingerprint = sd.fingerprint ORDER BY x.run_id"});
  exec(R"(UPDATE temp.run_map SET dst_id = (SELECT m.run_id FROM main.run m JOIN src.run s ON s.uuid = m.uuid
                                            WHERE s.run_id = temp.run_map.src_id))");
  copy({"device_measurement", "measurement_id", {{"run_id", "map.dst_id"}, {"device_id", "md.device_id"}},
        run_map + device_map});

  copy({"config_result", "result_id",
        {{"run_id", "map.dst_id"}, {"volume_id", "mv.volume_id"}, {"configuration_id", "mc.configuration_id"}},
        run_map + volume_map + configuration_map + "ORDER BY x.result_id"});
  // A result's key within its run is (volume, seq): UNIQUE (run_id, volume_id, seq).
  id_map("result_map", R"(SELECT s.result_id, m.result_id FROM src.config_result s
          JOIN temp.run_map map ON map.src_id = s.run_id
          JOIN src.volume sv ON sv.volume_id = s.volume_id JOIN main.volume mv ON mv.content_hash = sv.content_hash
          JOIN main.config_result m ON m.run_id = map.dst_id AND m.volume_id = mv.volume_id AND m.seq = s.seq)");
  copy({"sample", "", {{"result_id", "map.dst_id"}}, "JOIN temp.result_map map ON map.src_id = x.result_id"});
  copy({"anchor_result", "", {{"run_id", "map.dst_id"}, {"volume_id", "mv.volume_id"}}, run_map + volume_map});
  // Split frames of those results (schema 13): a split's key is (result, parts): UNIQUE (result_id, parts).
  copy({"split_result", "split_id", {{"result_id", "map.dst_id"}},
        "JOIN temp.result_map map ON map.src_id = x.result_id ORDER BY x.split_id"});
  id_map("split_map", R"(SELECT s.split_id, m.split_id FROM src.split_result s
          JOIN temp.result_map map ON map.src_id = s.result_id
          JOIN main.split_result m ON m.result_id = map.dst_id AND m.parts = s.parts)");
  copy({"split_part", "", {{"split_id", "map.dst_id"}}, "JOIN temp.split_map map ON map.src_id = x.split_id"});

  // Frame runs (schema 8): a frame's key within its run is (role, seq): UNIQUE (run_id, role, seq).
  copy({"frame", "frame_id",
        {{"run_id", "map.dst_id"}, {"volume_id", "mv.volume_id"}, {"configuration_id", "mc.configuration_id"}},
        run_map + volume_map + configuration_map + "ORDER BY x.frame_id"});
  id_map("frame_map", R"(SELECT s.frame_id, m.frame_id FROM src.frame s
          JOIN temp.run_map map ON map.src_id = s.run_id
          JOIN main.frame m ON m.run_id = map.dst_id AND m.role = s.role AND m.seq = s.seq)");
  copy({"frame_feature", "", {{"frame_id", "map.dst_id"}}, "JOIN temp.frame_map map ON map.src_id = x.frame_id"});
  copy({"frame_model", "model_id", {{"run_id", "map.dst_id"}}, run_map});

  for (const char* t : {"run_map", "result_map", "split_map", "frame_map"}) exec(std::string("DROP TABLE temp.") + t);
  return c;
}

}  // namespace volperf::store::merge_detail
