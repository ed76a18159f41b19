#pragma once
// volperf plan --gpus N|auto: how many of which GPU render a volume that one GPU cannot hold, or at a frame
// rate one GPU cannot reach, by sort-last parallel rendering. The volume is kd-split into N parts
// (scene/split.hpp), each GPU renders one part of it at the whole image and the partial images are
// composited in depth order. A frame takes its slowest part (each part's time from its estimated work by
// the same work model and catalog step as one volume: PlanRequest::part_work) plus compositing, plus the
// part's upload when it is not resident (plan/interconnect.hpp).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plan/interconnect.hpp"
#include "plan/planner.hpp"
#include "scene/split.hpp"
#include "scene/work_split.hpp"

namespace volperf::plan {

inline constexpr int max_split_gpus = 64;  // auto tries N = 1, 2, 4, ... up to this

struct SplitRequest {
  std::optional<int> gpus;  // N (a power of two, 1 to max_split_gpus); unset: auto
  bool resident = true;     // the parts stay on their GPUs between frames: no upload in the frame time
  // --volume: each part's estimated work (the CLI's estimate over the collector's sequence); unset
  // (--file-size): each part is timed by the size model at its own size, all parts alike.
  std::function<scene::SplitWorkEstimate(const scene::Split&)> part_work;
};

struct SplitOption {  // one N
  int gpus = 0;
  scene::Split split;
  std::vector<scene::Work> part_work;  // each part's mean estimated work (--volume only)
  double estimate_ms = model::missing;
  std::size_t largest = 0;             // the part with the most voxels
  double part_file_bytes = 0;
  MemoryNeed need;                     // per GPU: the largest part, its bricks, the image (and one to composite into)
  std::optional<PlanResult> plan;      // the slowest part's plan; unset when refused or no GPU holds a part
  std::string refused;                 // why there is no plan
};

struct SplitRow {
  PlanRow row;  // the frame time and its interval, memory per GPU, total price (N x price), fps per dollar
  int gpus = 0;  // 0: no N within the limit fits this GPU
  double unit_price = model::missing;
  double part_ms = model::missing, mean_part_ms = model::missing, imbalance = model::missing;
  double composite_ms = model::missing, upload_ms = model::missing;  // upload: in the frame only when not resident
  std::string dominant;  // "work", "imbalance", "compositing" or "upload"
  Interconnect link;
};

struct SplitPlanResult {
  PlanRequest request;
  std::optional<int> gpus;
  bool resident = true;
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  std::string shape_basis;  // where the split's shape came from (the file, --dims, or the size-only cube)
  std::vector<SplitOption> options;
  std::vector<SplitRow> rows;  // ranked by frame time; rows that fit no N last
  std::size_t filtered_out = 0;
  std::string message;
  std::vector<std::string> warnings;
  const PlanResult* first_plan() const;  // the basis and errors the rows rest on (the requested N's plan)
};

SplitPlanResult plan_split(const store::Database& db, bool cache_writable, const std::vector<CatalogGpu>& catalog,
                           const PlanRequest& request, const SplitRequest& split);

// The rows of one N from its plan: frame time, interval (the single-GPU band `single` as a floor,
// widened by the compositing term's assumed error), memory per GPU, price for N.
std::vector<SplitRow> split_rows(const SplitOption& option, const PlanResult* single, const std::vector<CatalogGpu>& catalog,
                                 const PlanRequest& request, bool resident);

// Per GPU the N the request asks for (auto: the smallest that fits and meets the target; without a target
// the smallest that fits; none meeting it: the fastest that fits), the price filter on N x the price,
// the ranking, --top and the answer. `by_gpu`: each GPU's rows by N ascending, keyed "source/name" in `order`.
void finish_split(SplitPlanResult& result, std::map<std::string, std::vector<SplitRow>>& by_gpu,
                  const std::vector<std::string>& order, const std::vector<CatalogGpu>& catalog);

}  // namespace volperf::plan
