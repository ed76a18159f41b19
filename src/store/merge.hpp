#pragma once
// Merging databases of other machines into one. Rows are matched by their natural keys (device
// fingerprint, run UUID, volume content hash, configuration hash, external source name), so merging the
// same file twice adds nothing, and a row whose key matches but whose content differs is a conflict.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

struct MergeCounts {
  std::map<std::string, std::int64_t> added;  // table -> rows added
  std::int64_t runs_skipped = 0;              // already present, identical
};

// The tables merge leaves out on purpose, each with the reason. Every other table is merged and named in
// MergeCounts::added; a test fails on a table that is neither (so a new table cannot be forgotten).
const std::map<std::string, std::string>& tables_not_merged();

// Validates every source first (volperf file, same schema version, integrity and foreign keys), then
// merges all of them in one transaction: on any error the target is left exactly as it was.
std::vector<MergeCounts> merge_databases(const Database& target, const std::vector<std::string>& sources);

}  // namespace volperf::store
