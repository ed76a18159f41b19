#pragma once
// volperf plan: which GPUs render this volume at this frame rate, how sure is that, and what does it cost.
//
// The answer is built in two steps from the database's own ray-caster timings (collect runs):
//  1. the requested volume's time on every measured device: its measurement when that volume was
//     collected there, else a size fit over the device's collected volumes (latency-throughput from the
//     model registry; the cube-root rule with only one size);
//  2. the catalog GPUs: with three or more measured GPUs, a registry model fitted on them (the best by
//     leave-one-GPU-out cross-validation unless one is named), whose held-out errors give the interval;
//     with fewer, the time of the nearest measured device scaled by measured bandwidth / catalog
//     bandwidth, plainly marked "error not validated", with a proxy band from imported cross-GPU
//     data when there is any.
// Times are computed at reference_pixels and scaled to the requested image by pixel count.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "plan/catalog.hpp"
#include "plan/error_band.hpp"
#include "plan/memory.hpp"
#include "scene/work.hpp"
#include "store/database.hpp"

namespace volperf::plan {

inline constexpr double reference_pixels = model::default_collect_pixels;
inline constexpr int min_model_gpus = 3;  // measured GPUs a model needs before its error means anything
// high / low of an interval beyond which a time is an order-of-magnitude guess: the ranking holds, the
// times do not, and meeting a target needs the whole interval within it.
inline constexpr double wide_interval_ratio = 10;

struct PlanRequest {
  std::string label;  // the volume's name, or "FILE_BYTES-byte volume"
  VolumeShape shape;
  std::optional<std::string> content_hash;  // --volume: matched against the collected volumes
  double fill = model::missing;
  // --volume: the file's estimated work per frame, the mean over the collector's sequence at the collected
  // image; step 1 then uses the work model. Unset (--file-size): the size fit.
  std::optional<scene::WorkEstimate> work;
  // A plan for one part of a sort-last split (plan/split_plan.hpp): every part's estimated work. Step 1 then
  // predicts each part on every measured device and keeps the slowest (the frame waits for it); `shape`
  // is then the largest part's and `work` is ignored.
  struct PartWork {
    scene::WorkEstimate work;
    double file_bytes = 0, voxels = 0;  // the part's, ghost layer included
  };
  std::vector<PartWork> part_work;
  // Per measured device (by name): the factor measured split parts took over the work model's prediction of
  // them (plan/split_check.hpp, split_calibration); step 1 multiplies each part's time by it.
  std::map<std::string, double> split_factor;
  int width = 512, height = 512;
  std::optional<double> budget_ms;  // from --fps or --budget-ms
  std::optional<double> fps;        // as given
  std::optional<std::string> vendor;
  std::optional<double> max_price;
  std::optional<int> top;
  std::optional<std::string> model;  // registry model for the >= 3 GPU path; best by CV when unset
  double coverage = 0.8;
};

struct PlanRow {
  std::string name, vendor, architecture, device_type = "gpu";
  std::string source;  // "catalog" or "measured"
  double predicted_ms = model::missing, low_ms = model::missing, high_ms = model::missing;
  double confidence = model::missing;  // P(frame time <= budget) from the error distribution; NaN: none
  bool meets_target = false;           // predicted within the budget and the volume fits; with a wide
                                       // interval: the whole interval within the budget
  bool wide_interval = false;          // the interval spans more than wide_interval_ratio: times are not known
  std::string interval_basis;          // "cv", "proxy", "size-fit-cv", "work-fit-cv", "measured" or "none"
  MemoryCheck memory;
  double vram_gb = model::missing;
  std::optional<double> price_usd;
  double fps_per_dollar = model::missing;
  std::string model;   // what produced the time
  std::string detail;  // how, in words (anchor and ratio, measured, size fit)
  std::vector<std::string> extrapolation;  // reasons the prediction lies outside the data it rests on
  // The errors behind the interval and confidence, apart (plan --workload combines sessions by them): the GPU
  // step's, shared by every volume on this GPU, and the volume step's, one per volume; either may be null.
  // The confidence is P(predicted x error_shift x exp(gpu + volume) <= budget).
  std::shared_ptr<const ErrorBand> gpu_errors, volume_errors;
  double error_shift = 1;
};

struct ErrorSource {
  std::string kind;         // "cv", "proxy", "size-fit-cv", "work-fit-cv"
  std::string transfer;     // what the errors measure: "cpu-to-gpu", "gpu-to-gpu", "volume-to-volume"
  std::string description;  // where the errors come from, in words
  std::string model, data;  // model name and data description
  std::size_t devices = 0, timings = 0, errors = 0;
  double median_rel_error = model::missing;
  double coverage_80 = model::missing;  // the cross-validation's held-out rows inside their 80 % interval
  bool from_cache = false;
  double cv_ms = 0;
};

struct ModelScore {  // the >= 3 GPU path: each candidate's leave-one-GPU-out figures
  std::string model;
  double median_rel_error = model::missing;
  std::size_t predicted = 0, rows = 0;
  bool from_cache = false;
};

struct PlanBasis {
  std::string method;  // "model", "cpu-to-gpu-transfer" or "bandwidth-scaling"
  std::string model;   // the step-2 model (or "bandwidth-scaling")
  std::size_t measured_devices = 0, measured_gpus = 0;
  std::vector<std::string> measured;  // "name (type)"
  bool validated = false;             // the interval is the model's own cross-validated error
  std::string note;                   // e.g. "error not validated: 1 measured device(s)"
  bool workload_measured = false;     // the requested volume itself was collected
  std::string volume_step;            // how step 1, the volume step, answered (its fit and form, or the cube-root rule)
  // What step 1 rested on: "work" (the file's estimated work and the work model), "size" (file size and
  // the size model: --file-size, or no counted work in the database) or "measured".
  std::string volume_basis;
  std::string volume_basis_note;      // why, in words
  double work_estimate_ms = model::missing;  // "work": the pre-pass's wall time (estimated by the caller)
  double work_model_ms = model::missing;     // "work": fitting the work model and predicting (CV from cache)
  std::vector<ErrorSource> errors;    // what the intervals are built from
  std::vector<ModelScore> candidates;
  double collected_pixels = model::missing;  // image size of the collected runs (most common)
  // Beyond the collected sizes: how the volume step's interval was made there (measured, or why not).
  std::string extrapolation_note;
};

// Step 1 of a split plan (PlanRequest::part_work): each part's time on each measured device.
struct PartTimes {
  std::vector<std::string> devices;     // measured devices (dataset order)
  std::vector<std::vector<double>> ms;  // [part][device], at the requested image
  std::vector<double> imbalance;        // per device: slowest / mean part
  double imbalance_median = model::missing;
  int slowest = -1;                     // the part slowest on the most devices: its work feeds step 2
};

struct PlanResult {
  PlanRequest request;
  PlanBasis basis;
  MemoryNeed need;
  PartTimes parts;                  // split plans only
  std::vector<PlanRow> rows;        // ranked by predicted time, after filters and --top
  std::size_t considered = 0;       // rows before filters
  std::size_t ranked = 0;           // rows after filters, before --top
  std::size_t filtered_out = 0, without_price = 0, without_prediction = 0;
  bool meets_any = false;
  bool ranking_only = false;        // some interval spans more than wide_interval_ratio
  bool memory_only = false;         // no time model reaches the request: rows say only whether it fits
  double widest_span = model::missing;  // the largest high / low among the rows
  std::optional<PlanRow> cheapest_meeting;  // among all ranked rows, also when --top leaves it out
  // What the answer counts (plan/rows.hpp likely_meets, surely_meets), among all ranked rows.
  std::size_t likely_meeting = 0, surely_meeting = 0;
  std::optional<PlanRow> cheapest_likely;
  std::string message;              // the one-line answer
  std::vector<std::string> warnings;
};

// Whether a time model of this database reaches a volume of `file_bytes` (within max_size_extrapolation of the
// collected sizes either way): where it does not, plan answers with memory rows only, and plan --volume need
// not read the file (a volume of that size cannot be one of the collected ones).
bool time_reaches(const store::Database& db, double file_bytes);

// `cache_writable`: cross-validations computed now may be stored in plan_cache. Throws Error(Input)
// when the database has no ray-caster timings to plan from.
PlanResult plan(const store::Database& db, bool cache_writable, const std::vector<CatalogGpu>& catalog,
                const PlanRequest& request);

}  // namespace volperf::plan
