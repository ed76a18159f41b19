#pragma once
// volperf plan --workload FILE (plan/workload.hpp): the session requests from the file, and the answer as a
// table, JSON or a self-contained HTML page.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "plan/workload.hpp"

namespace volperf::cli {

struct WorkloadOptions {
  std::string workload, prices, catalog, format = "table", out;
};

void run_plan_workload(const Globals& g, const WorkloadOptions& o);

nlohmann::json workload_json(const plan::WorkloadResult& r);
void print_workload(const plan::WorkloadResult& r);
std::string workload_html(const plan::WorkloadResult& r);

}  // namespace volperf::cli
