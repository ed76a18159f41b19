#include "store/runs.hpp"

namespace volperf::store {

namespace {

std::optional<StoredRun> collect_run(Statement& q) {
  if (!q.step()) return std::nullopt;
  return StoredRun{q.int64(0), q.text(1), q.text(2), q.text(3), q.text(4), q.text(5)};
}

std::optional<StoredRun> frame_run(Statement& q) {
  if (!q.step()) return std::nullopt;
  StoredRun r;
  r.uuid = q.text(0);
  r.parameters = q.text(1);
  return r;
}

}  // namespace

std::optional<StoredRun> latest_unfinished_collect_run(const Database& db, const std::string& host) {
  Statement q = db.prepare(R"(SELECT r.run_id, r.uuid, r.status, r.parameters, d.fingerprint, d.name FROM run r
                              JOIN device d USING (device_id) WHERE r.kind = 'collect' AND r.host = ?
                              AND r.status IN ('partial', 'running', 'failed')
                              ORDER BY r.started_at DESC, r.run_id DESC LIMIT 1)");
  q.bind_all(host);
  return collect_run(q);
}

std::optional<StoredRun> find_collect_run(const Database& db, const std::string& uuid) {
  Statement q = db.prepare(R"(SELECT r.run_id, r.uuid, r.status, r.parameters, d.fingerprint, d.name FROM run r
                              JOIN device d USING (device_id) WHERE r.kind = 'collect' AND r.uuid = ?)");
  q.bind_all(uuid);
  return collect_run(q);
}

std::vector<std::pair<std::int64_t, std::string>> collect_runs(const Database& db) {
  Statement q = db.prepare("SELECT run_id, uuid FROM run WHERE kind = 'collect'");
  std::vector<std::pair<std::int64_t, std::string>> out;
  while (q.step()) out.emplace_back(q.int64(0), q.text(1));
  return out;
}

std::optional<StoredRun> latest_complete_frame_run(const Database& db) {
  Statement q = db.prepare("SELECT uuid, parameters FROM run WHERE kind = 'frame' AND status = 'complete' "
                           "ORDER BY started_at DESC, run_id DESC LIMIT 1");
  return frame_run(q);
}

std::optional<StoredRun> find_frame_run(const Database& db, const std::string& uuid) {
  Statement q = db.prepare("SELECT uuid, parameters FROM run WHERE kind = 'frame' AND uuid = ?");
  q.bind_all(uuid);
  return frame_run(q);
}

void reopen_run(const Database& db, std::int64_t run_id) {
  db.prepare("UPDATE run SET status = 'running', status_reason = NULL, finished_at = NULL WHERE run_id = ?")
      .bind_all(run_id)
      .run();
}

void set_run_parameters(const Database& db, std::int64_t run_id, const nlohmann::json& parameters) {
  db.prepare("UPDATE run SET parameters = ? WHERE run_id = ?").bind_all(parameters.dump(), run_id).run();
}

}  // namespace volperf::store
