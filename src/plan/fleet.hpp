#pragma once
// plan --workload, the arithmetic: how many GPUs of one kind serve a mix of sessions, and the probability that
// every session then meets its frame rate (docs/procurement.md, "Workload mix").
//
// A session is `users` viewers of one volume at `fps`, each rendering their own frames. On a GPU kind the
// session's frame takes frame_ms (the plan's prediction; for a volume one GPU cannot hold, on a group of
// `group` GPUs holding its parts). Its users are time-shared: a GPU (or group) serving users u_s of sessions
// s is busy sum_s u_s x fps_s x t_s / 1000 of the time, which must stay within 1 - headroom. Each volume is
// resident once per GPU that serves it, each user needs their own image.
//
// Packing (the least GPU count for loads sized at a factor of the predicted times): exact by dynamic
// programming over the users left per session when that state space is small (max_exact_states), else first
// fit decreasing; `lower_bound` (total load / capacity, rounded up, and the groups split sessions need) is
// reported beside it, so the gap to the optimum is known for every answer.
//
// Probability: the measured time of session s on this kind is predicted x shift x exp(g + v), g the GPU
// step's held-out log error and v the volume step's (ErrorBand, empirical, no normal assumption). g is one
// draw for the whole kind: every session on it rests on the same transfer or model applied to the same GPU,
// so their errors move together. v is one draw per volume (sessions on one file share it), independent
// between volumes. P(all meet) averages over g (200 evenly spaced quantiles of its band, as
// ErrorBand::combine thins it); given g it is the product over volumes of each volume's chance (exact) where
// no GPU serves two volumes, else a Monte Carlo: 50 quantiles of g times monte_carlo_draws fixed-seed draws of
// the v's (method "monte-carlo", a standard error under 0.01).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plan/error_band.hpp"

namespace volperf::plan {

inline constexpr std::uint64_t max_exact_states = 200000;
inline constexpr int monte_carlo_draws = 2000;

struct SessionLoad {  // one session on one GPU kind
  std::string name;
  int users = 1;
  double fps = 0;
  double frame_ms = 0;        // predicted, on one GPU (group 1) or on the group
  int group = 1;              // GPUs per copy of the volume: 1, or N for a sort-last split
  int volume = 0;             // sessions with one volume id share their volume error (and their data on a GPU)
  double volume_bytes = 0;    // resident per GPU of the group: voxels, bricks, transfer function
  double image_bytes = 0;     // per user
  double shift = 1;           // the conservative factor the plan's confidence applies (size extrapolation)
  std::shared_ptr<const ErrorBand> gpu_errors, volume_errors;  // either may be empty or null
  double load_per_user() const { return fps * frame_ms / 1000.0; }  // busy share of one GPU (or group)
};

struct Bin {  // one GPU, or one group of `group` GPUs serving a split session
  int group = 1;
  std::vector<int> users;  // per session
};

struct Packing {
  bool feasible = false;
  std::string why;          // when not: which session cannot be served, and why
  std::vector<Bin> bins;
  int gpus = 0;             // sum of the bins' groups
  int lower_bound = 0;
  bool exact = false;       // the least count for these loads (dynamic programming)
};

// The least GPUs of one kind (usable_bytes of memory each, capacity 1 - headroom) for `sessions` with every
// frame time multiplied by `factor` (1: as predicted; exp of an error quantile: sized for that quantile).
Packing pack(const std::vector<SessionLoad>& sessions, double usable_bytes, double headroom, double factor = 1);

struct FleetProbability {
  double all = 0;                     // P(every session meets its rate on every GPU that serves it)
  std::vector<double> per_session;    // P(this session meets it)
  std::string method;                 // "exact", "monte-carlo" or "none" (no error distribution: NaN)
};

FleetProbability meet_probability(const std::vector<SessionLoad>& sessions, const Packing& packing, double headroom);

}  // namespace volperf::plan
