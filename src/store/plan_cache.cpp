#include "store/plan_cache.hpp"

#include <nlohmann/json.hpp>

#include "core/util.hpp"

namespace volperf::store {

std::optional<PlanCacheEntry> find_plan_cache(const Database& db, const std::string& fingerprint) {
  Statement s = db.prepare(
      "SELECT rows, predicted, median_rel_error, mean_rel_error, log_errors, cv_ms, coverage_80, ratios FROM plan_cache "
      "WHERE fingerprint = ?");
  s.bind_all(fingerprint);
  if (!s.step()) return std::nullopt;
  PlanCacheEntry e;
  e.rows = s.int64(0);
  e.predicted = s.int64(1);
  e.median_rel_error = s.real_or_null(2);
  e.mean_rel_error = s.real_or_null(3);
  e.log_errors = nlohmann::json::parse(s.text(4)).get<std::vector<double>>();
  e.cv_ms = s.real(5);
  e.coverage_80 = s.real_or_null(6);
  if (const auto ratios = s.text_or_null(7)) e.ratios = nlohmann::json::parse(*ratios).get<std::vector<double>>();
  return e;
}

void replace_plan_cache(const Database& db, const std::string& fingerprint, const std::string& model,
                        const std::string& scheme, const std::string& data_kind, const PlanCacheEntry& e) {
  Transaction tx(db);
  db.prepare("DELETE FROM plan_cache WHERE model = ? AND scheme = ? AND data_kind = ?")
      .bind_all(model, scheme, data_kind)
      .run();
  db.prepare(
         "INSERT OR REPLACE INTO plan_cache (fingerprint, model, scheme, data_kind, rows, predicted, "
         "median_rel_error, mean_rel_error, coverage_80, log_errors, ratios, cv_ms, created_at) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind_all(fingerprint, model, scheme, data_kind, e.rows, e.predicted, e.median_rel_error, e.mean_rel_error,
                e.coverage_80, nlohmann::json(e.log_errors).dump(),
                e.ratios.empty() ? std::nullopt : std::optional<std::string>(nlohmann::json(e.ratios).dump()), e.cv_ms,
                util::utc_now_iso8601())
      .run();
  tx.commit();
}

}  // namespace volperf::store
