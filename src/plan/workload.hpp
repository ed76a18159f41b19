#pragma once
// volperf plan --workload FILE: the cheapest fleets of one GPU kind that serve a mix of sessions (many users
// on many data sets, each at its frame rate and image), with the probability that every session meets its
// rate (plan/fleet.hpp; docs/procurement.md, "Workload mix"; the file's schema in docs/cli.md).
//
// Each session is planned as `plan` plans one volume (its rows give each catalog GPU's predicted frame time
// and errors); a volume one GPU of a kind cannot hold is planned as `plan --gpus auto` plans it (groups of N
// GPUs holding its parts). Per GPU kind, fleets are packed with the frame times sized at the predicted time
// and at quantiles of their errors, priced, and ranked by price; the Pareto set of price against probability
// and the cheapest fleet at >= 50, 80 and 95 % are picked out.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plan/fleet.hpp"
#include "plan/planner.hpp"
#include "plan/split_plan.hpp"

namespace volperf::plan {

inline constexpr int max_workload_sessions = 100;
inline constexpr int max_session_users = 10000;

struct WorkloadSession {
  std::string name;
  std::string volume;       // a volume file (relative to the workload file), or empty: file_size
  VolumeShape shape;        // from file_size, dims and bits (a volume file's own shape once read)
  int width = 1920, height = 1080;
  double fps = 30;
  int users = 1;
};

struct Workload {
  std::string file;
  std::vector<WorkloadSession> sessions;
  int gpus_per_node = 8;
  double headroom = 0.2;                // each GPU busy at most 1 - headroom of the time at the predicted times
  std::optional<double> budget_usd;
  std::optional<std::string> vendor;    // NVIDIA, AMD or Intel
};

// Throws Error(Input) "FILE: sessions[2].fps: must be ..." for anything not a valid workload.
Workload parse_workload(const nlohmann::json& j, const std::string& file);
Workload load_workload(const std::string& path);  // reads and parses; a file that is not JSON is Error(Input)

struct FleetSession {
  std::string name;
  int users = 0, gpus = 0, group = 1;  // GPUs serving it; group: GPUs per copy (N for a split)
  double predicted_ms = model::missing, low_ms = model::missing, high_ms = model::missing;
  double confidence = model::missing;  // the plan row's: one user alone on one GPU (or group)
  double p_meets = model::missing;     // in this fleet: every GPU serving it keeps its rate
};

struct FleetGpu {  // one GPU of the fleet, or one group of a split session
  int group = 1;
  std::vector<std::pair<std::string, int>> users;  // session name, users
  double utilisation = 0;                          // busy share at the predicted times
  double memory_bytes = 0, usable_bytes = 0;       // per GPU
};

struct Fleet {
  std::string gpu, vendor;
  int count = 0, nodes = 0, lower_bound = 0;
  bool exact = false;  // the least count for its sizing (else first fit decreasing, lower_bound beside it)
  double unit_price = model::missing, price_usd = model::missing;
  std::string price_source;
  double p_meets_all = model::missing;
  std::string p_method;  // "exact", "monte-carlo" or "none"
  std::string sizing;    // "predicted" or "q80" (frame times at their errors' 80 % quantile) ...
  std::vector<FleetSession> sessions;
  std::vector<FleetGpu> gpus;
};

struct WorkloadPick {
  double level = 0;        // 0.5, 0.8, 0.95
  int fleet = -1;          // index into fleets, -1: none reaches it
};

struct WorkloadResult {
  Workload workload;
  std::vector<PlanResult> plans;   // per session: its one-GPU plan (basis, warnings)
  std::vector<Fleet> fleets;       // ranked by price (then probability); at most one per (kind, count)
  std::vector<int> pareto;         // indices into fleets: cheapest first, each more likely than the last
  std::vector<WorkloadPick> picks;
  std::size_t kinds = 0, kinds_served = 0, over_budget = 0;
  std::vector<std::string> without_price;  // GPU kinds that serve the mix but have no price
  std::vector<std::string> unserved;       // "GPU: why" for kinds that cannot serve it (a few)
  std::string message;
  std::vector<std::string> warnings;
  double optimise_seconds = 0;  // packing and probabilities, after the session plans
};

// What plan_workload needs per session beyond its request: how to estimate each part's work for a split
// (plan --gpus; unset for a size-only session).
struct WorkloadInput {
  PlanRequest request;
  SplitRequest split;
  std::string volume_key;  // sessions with one key share their volume (its error, its resident copy)
};

WorkloadResult plan_workload(const store::Database& db, bool cache_writable, const std::vector<CatalogGpu>& catalog,
                             const Workload& workload, const std::vector<WorkloadInput>& inputs);

// The fleets and picks from per-kind session loads (plan_workload's second half, apart for tests and the
// benchmark): `loads[k]` the sessions on kind k, empty where the kind cannot serve them (`why[k]`).
struct KindLoads {
  const CatalogGpu* gpu = nullptr;
  std::vector<SessionLoad> sessions;
  std::vector<FleetSession> shown;  // per session: the row's prediction and interval
  double usable_bytes = 0;
  std::string why;                  // non-empty: this kind cannot serve the mix
};
void choose_fleets(WorkloadResult& result, const std::vector<KindLoads>& kinds);

}  // namespace volperf::plan
