#pragma once
// Cross-validation results kept between `volperf plan` runs, keyed by a fingerprint of the data and the
// model (plan/cv_cache.hpp computes the key and decides when to use them).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

struct PlanCacheEntry {
  std::int64_t rows = 0, predicted = 0;
  std::optional<double> median_rel_error, mean_rel_error, coverage_80;  // none where not finite
  std::vector<double> log_errors;
  std::vector<double> ratios;  // scheme 'extrapolation': the size ratio of each error (else empty)
  double cv_ms = 0;
};

// Throws Error(Database) where the table is missing (an older database opened read-only).
std::optional<PlanCacheEntry> find_plan_cache(const Database& db, const std::string& fingerprint);
// Replaces every entry of the model, scheme and data kind by this one, in one transaction.
void replace_plan_cache(const Database& db, const std::string& fingerprint, const std::string& model,
                        const std::string& scheme, const std::string& data_kind, const PlanCacheEntry& entry);

}  // namespace volperf::store
