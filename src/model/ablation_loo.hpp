#pragma once
// The unseen-GPU ablation's cross-validations from one fit per workload (ablation_loo.cpp).
#include <optional>

#include "model/linear_model.hpp"
#include "model/validate.hpp"

namespace volperf::model {

// run_folds of this fixed-feature per-workload model under UnseenGpu without intervals, every fold's
// prediction, R^2 and error from the row-deletion identities of one fit per workload; nullopt where
// they do not apply (a GPU with two rows of one workload, categorical features, a fit without spare rows).
std::optional<FoldRun> unseen_gpu_ablation_folds(const Dataset& data, const LinearSpec& spec);

}  // namespace volperf::model
