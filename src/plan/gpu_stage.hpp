#pragma once
// Step 2 of a plan: a catalog GPU's time for the requested volume, at the reference image size.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "plan/catalog.hpp"
#include "plan/cv_cache.hpp"
#include "plan/error_band.hpp"
#include "plan/planner.hpp"
#include "plan/size_stage.hpp"
#include "store/database.hpp"

namespace volperf::plan {

struct GpuPrediction {
  double ms = model::missing;
  std::string detail;
  std::vector<std::string> extrapolation;
};

struct GpuStage {
  std::string method;  // "model" or "bandwidth-scaling"
  std::string model;
  bool validated = false;       // band is the model's own cross-validated error on ray-caster data
  bool uses_volume_fit = false;   // some training time of the requested volume came from step 1's fit
  ErrorBand band;               // step-2 errors: CV (model) or proxy (scaling); may be empty
  std::vector<ErrorSource> sources;
  std::vector<ModelScore> candidates;
  std::vector<std::string> warnings;
  std::function<GpuPrediction(const CatalogGpu&)> predict;
};

// Step 1's answer by device key, so datasets with other device orders can use it.
using TimesByKey = std::map<std::string, DeviceTime>;

// Fewer than min_model_gpus measured GPUs: the nearest measured device (GPUs first, by log bandwidth)
// times measured bandwidth / the catalog GPU's vendor bandwidth. The proxy band is the naive
// bandwidth-ratio model's leave-one-GPU-out error on imported cross-GPU timings, when there are any.
GpuStage scaling_stage(const store::Database& db, CvCache& cache, const model::Dataset& collected,
                       const TimesByKey& times);

// min_model_gpus or more: a registry model on the measured GPUs' ray-caster timings (the named one,
// or the candidate with the lowest leave-one-GPU-out median error), refitted with step 1's times of the
// requested volume added for GPUs that did not collect it. Without a usable candidate, `predict` is empty
// and the warnings say why.
GpuStage model_stage(CvCache& cache, const model::Dataset& gpus, const TimesByKey& times,
                     const model::Workload& request, int known, const std::optional<std::string>& forced);

// Candidates the planner chooses from on the >= 3 GPU path, in registry terms.
const std::vector<std::string>& model_candidates();

}  // namespace volperf::plan
