#pragma once
// Internal to store/: the row copying of `volperf merge` (merge.cpp validates, refuses conflicts and owns
// the transaction). Statements are written against schema "src."; for_alias points them at one source.
#include <string>

#include "store/database.hpp"
#include "store/merge.hpp"

namespace volperf::store::merge_detail {

std::string for_alias(std::string sql, const std::string& alias);

// Copies everything of one attached source that the target lacks; `added` names every table merged.
MergeCounts merge_one(const Database& db, const std::string& alias);

}  // namespace volperf::store::merge_detail
