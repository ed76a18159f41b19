#pragma once
// Shared by the merge tests: a database's row count per table, to compare before and after a merge.
#include <cstdint>
#include <map>
#include <string>

#include "store/database.hpp"

namespace volperf::test {

inline std::map<std::string, std::int64_t> table_counts_of(const std::string& path) {
  auto db = store::Database::open(path, {.create = false, .read_only = true});
  std::map<std::string, std::int64_t> out;
  for (const auto& [table, n] : store::table_counts(db)) out[table] = n;
  return out;
}

}  // namespace volperf::test
