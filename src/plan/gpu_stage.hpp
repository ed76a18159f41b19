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
  // How far the device lies beyond the devices the stage's error was measured on (1: inside), e.g. a
  // catalog GPU's bandwidth over the largest imported GPU's: the row's interval is widened by its cube
  // root each side, as the volume step widens beyond the collected sizes.
  double extrapolation_factor = 1;
};

struct GpuStage {
  std::string method;  // "model", "cpu-to-gpu-transfer" or "bandwidth-scaling"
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

// No GPU measured, imported timings of two or more CPUs and three or more GPUs: the registry model with the
// lowest CPU-to-GPU transfer error on them (transfer_candidates), fitted on them plus the measured CPUs'
// step-1 times of the requested volume; its band is that transfer's held-out errors. Without enough
// imported data, a measured CPU or a usable candidate, `predict` is empty (warnings say why where there is
// something to say) and the caller scales by bandwidth.
GpuStage transfer_stage(const store::Database& db, CvCache& cache, const model::Dataset& collected,
                        const TimesByKey& times, const model::Workload& request);
const std::vector<std::string>& transfer_candidates();

// The candidate with the lowest median error among those that predict at least 90 % of the held-out
// rows, or null.
const CrossValidated* best_of(const std::vector<CrossValidated>& cvs);
// A candidate's figures as basis.candidates lists them.
ModelScore score_of(const CrossValidated& cv);
// A cross-validation as the error source a plan names in basis.errors (the caller adds the description).
ErrorSource error_source(const CrossValidated& cv, const std::string& kind, const std::string& transfer,
                         const std::string& data, std::size_t devices);

// Candidates the planner chooses from on the >= 3 GPU path, in registry terms.
const std::vector<std::string>& model_candidates();

}  // namespace volperf::plan
