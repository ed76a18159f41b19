#pragma once
// What `volperf export` writes: one query per table, whose column names are the CSV header and the JSON field
// names. The caller steps the statement and formats the cells.
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

// The names `export --what` accepts, sorted.
std::vector<std::string> export_names();
// The prepared query of one of them; std::out_of_range for any other name.
Statement export_query(const Database& db, const std::string& what);

}  // namespace volperf::store
