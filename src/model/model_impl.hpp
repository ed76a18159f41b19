#pragma once
// Factories of the models that are not plain LinearSpec configurations (see registry.cpp).
#include <memory>

#include "model/model.hpp"

namespace volperf::model {

std::unique_ptr<Model> make_nearest_gpu();
std::unique_ptr<Model> make_latency_throughput();
std::unique_ptr<Model> make_naive_ratio();
std::unique_ptr<Model> make_work_rates();

}  // namespace volperf::model
