#pragma once
// volperf plan's outputs: the JSON document and the ranked text table.
#include <nlohmann/json.hpp>

#include "plan/planner.hpp"
#include "plan/split_plan.hpp"

namespace volperf::cli {

// A share in the plan tables: "53 %", "-" where unknown.
std::string percent_cell(double share);

nlohmann::json plan_json(const plan::PlanResult& result);
nlohmann::json plan_row_json(const plan::PlanRow& row, std::size_t rank, bool has_target);
void print_plan(const plan::PlanResult& result);
// plan --gpus (cli/plan_split_output.cpp). Its JSON keeps plan's request, basis and rows keys; each row adds
// gpus, the per-GPU memory, the total price and the terms of the frame.
nlohmann::json split_plan_json(const plan::SplitPlanResult& result);
void print_split_plan(const plan::SplitPlanResult& result);

}  // namespace volperf::cli
