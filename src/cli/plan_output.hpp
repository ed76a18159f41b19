#pragma once
// volperf plan's outputs: the JSON document and the ranked text table.
#include <nlohmann/json.hpp>

#include "plan/planner.hpp"

namespace volperf::cli {

nlohmann::json plan_json(const plan::PlanResult& result);
void print_plan(const plan::PlanResult& result);

}  // namespace volperf::cli
