#include "plan/workload.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/stats.hpp"
#include "core/util.hpp"
#include "plan/rows.hpp"

namespace volperf::plan {
namespace {

using nlohmann::json;

std::string dollars(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  // Thousands separated: prices of fleets run to millions.
  const std::string digits = buf;
  std::string out = "$";
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

}  // namespace

void choose_fleets(WorkloadResult& r, const std::vector<KindLoads>& kinds) {
  const auto start = std::chrono::steady_clock::now();
  const Workload& w = r.workload;
  r.kinds = kinds.size();
  // Sizing levels: the predicted times, then each session's time at a quantile of its combined error.
  const std::vector<std::pair<std::string, double>> levels = {
      {"predicted", -1}, {"q50", 0.5}, {"q80", 0.8}, {"q90", 0.9}, {"q95", 0.95}, {"q99", 0.99}};
  // Error quantiles by band pair: every catalog GPU of one plan shares its bands.
  std::map<std::pair<const void*, const void*>, std::vector<double>> quantiles;
  auto factors = [&](const SessionLoad& s) -> const std::vector<double>& {
    const auto key = std::make_pair<const void*, const void*>(s.gpu_errors.get(), s.volume_errors.get());
    auto it = quantiles.find(key);
    if (it != quantiles.end()) return it->second;
    const ErrorBand none;
    const ErrorBand combined = ErrorBand::combine(s.volume_errors ? *s.volume_errors : none, s.gpu_errors ? *s.gpu_errors : none);
    std::vector<double> f;
    for (const auto& [label, q] : levels)
      f.push_back(q < 0 || combined.empty() ? 1.0 : std::exp(stats::quantile(combined.log_errors(), q)));
    return quantiles.emplace(key, std::move(f)).first->second;
  };
  struct Candidate {
    const KindLoads* kind;
    Packing packing;
    std::string sizing;
    double price;
  };
  std::vector<Candidate> candidates;
  std::set<std::string> unpriced;
  // Why kinds cannot serve the mix, the fastest first (the fastest kind's reason is the one that matters).
  std::vector<std::pair<double, std::string>> unserved;
  for (const KindLoads& k : kinds) {
    if (!k.why.empty()) {
      unserved.emplace_back(k.gpu->bandwidth_gbs, k.gpu->name + ": " + k.why);
      continue;
    }
    std::set<int> counts;
    bool served = false;
    for (std::size_t l = 0; l < levels.size(); ++l) {
      std::vector<SessionLoad> sized = k.sessions;
      // Sized for a quantile, a user may need more than a whole GPU (or group): then it gets one of its own,
      // the most this kind can give it (its chance is what the probability says).
      // Never below the predicted time: every fleet keeps every GPU within the headroom as predicted.
      for (auto& s : sized) {
        const double predicted = s.frame_ms;
        s.frame_ms *= factors(s)[l] * (levels[l].second < 0 ? 1 : s.shift);
        if (levels[l].second >= 0) s.frame_ms = std::max(predicted, std::min(s.frame_ms, (1 - w.headroom) * 1000 / s.fps));
      }
      Packing p = pack(sized, k.usable_bytes, w.headroom);
      if (!p.feasible) {
        if (l == 0) {  // not even at the predicted times: this kind cannot serve the mix
          unserved.emplace_back(k.gpu->bandwidth_gbs, k.gpu->name + ": " + p.why);
          break;
        }
        continue;
      }
      served = true;
      if (!counts.insert(p.gpus).second) continue;
      if (!k.gpu->price_usd) continue;
      const double price = *k.gpu->price_usd * p.gpus;
      if (w.budget_usd && price > *w.budget_usd) {
        ++r.over_budget;
        continue;
      }
      candidates.push_back({&k, std::move(p), levels[l].first, price});
    }
    r.kinds_served += served;
    if (served && !k.gpu->price_usd) unpriced.insert(k.gpu->name);
  }
  r.without_price.assign(unpriced.begin(), unpriced.end());
  std::stable_sort(unserved.begin(), unserved.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < unserved.size() && i < 5; ++i) r.unserved.push_back(unserved[i].second);
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.price != b.price ? a.price < b.price : a.packing.gpus < b.packing.gpus;
  });
  // Probabilities cheapest first, up to the first fleet at >= 99 % (every later one costs more and cannot be
  // the cheapest at any level), and at least the ten cheapest.
  bool certain = false;
  for (const Candidate& c : candidates) {
    if (certain && r.fleets.size() >= 10) break;
    const KindLoads& k = *c.kind;
    // The probability of the loads as predicted (not as sized): sizing chose the packing only.
    const FleetProbability prob = meet_probability(k.sessions, c.packing, w.headroom);
    Fleet f;
    f.gpu = k.gpu->name;
    f.vendor = k.gpu->vendor;
    f.count = c.packing.gpus;
    f.nodes = (f.count + w.gpus_per_node - 1) / w.gpus_per_node;
    f.lower_bound = c.packing.lower_bound;
    f.exact = c.packing.exact;
    f.unit_price = *k.gpu->price_usd;
    f.price_usd = c.price;
    f.price_source = k.gpu->price_source;
    f.p_meets_all = prob.all;
    f.p_method = prob.method;
    f.sizing = c.sizing;
    for (std::size_t s = 0; s < k.sessions.size(); ++s) {
      FleetSession fs = k.shown[s];
      fs.p_meets = prob.per_session[s];
      fs.gpus = 0;
      for (const Bin& b : c.packing.bins) fs.gpus += b.users[s] ? b.group : 0;
      f.sessions.push_back(fs);
    }
    for (const Bin& b : c.packing.bins) {
      FleetGpu g;
      g.group = b.group;
      g.usable_bytes = k.usable_bytes;
      std::set<int> volumes;
      for (std::size_t s = 0; s < k.sessions.size(); ++s) {
        if (!b.users[s]) continue;
        const SessionLoad& x = k.sessions[s];
        g.users.emplace_back(x.name, b.users[s]);
        g.utilisation += b.users[s] * x.load_per_user();
        g.memory_bytes += b.users[s] * x.image_bytes + (volumes.insert(x.volume).second ? x.volume_bytes : 0);
      }
      f.gpus.push_back(std::move(g));
    }
    certain = certain || prob.all >= 0.99;
    r.fleets.push_back(std::move(f));
  }
  double best = -1;
  for (std::size_t i = 0; i < r.fleets.size(); ++i)
    if (std::isfinite(r.fleets[i].p_meets_all) && r.fleets[i].p_meets_all > best) {
      best = r.fleets[i].p_meets_all;
      r.pareto.push_back(int(i));
    }
  for (double level : {0.5, 0.8, 0.95}) {
    WorkloadPick pick{level, -1};
    for (std::size_t i = 0; i < r.fleets.size() && pick.fleet < 0; ++i)
      if (r.fleets[i].p_meets_all >= level) pick.fleet = int(i);
    r.picks.push_back(pick);
  }

  // The first line, by the same rule as plan's: what the fleets say, never more.
  int users = 0;
  for (const auto& s : w.sessions) users += s.users;
  const std::string mix = std::to_string(w.sessions.size()) + " session(s), " + std::to_string(users) + " user(s)";
  auto fleet_text = [&](const Fleet& f) {
    return std::to_string(f.count) + " x " + f.gpu + " (" + std::to_string(f.nodes) + " node(s) of up to " +
           std::to_string(w.gpus_per_node) + ", " + dollars(f.price_usd) + ")";
  };
  if (r.fleets.empty()) {
    if (r.kinds_served == 0)
      r.message = "No GPU kind serves " + mix + (r.unserved.empty() ? "" : "; the fastest: " + r.unserved.front());
    else
      r.message = "No priced fleet serves " + mix + (w.budget_usd ? " within " + dollars(*w.budget_usd) : "") + ": " +
                  std::to_string(r.kinds_served) + " GPU kind(s) could, " + std::to_string(r.over_budget) +
                  " fleet(s) over the budget, " + std::to_string(r.without_price.size()) + " kind(s) without a price";
  } else if (r.picks[0].fleet >= 0) {
    const Fleet& f = r.fleets[std::size_t(r.picks[0].fleet)];
    r.message = "Cheapest fleet likely to serve " + mix + " (P >= 50 %): " + fleet_text(f) +
                ", P(every session meets its rate) = " + percent_text(f.p_meets_all);
    for (std::size_t i = 1; i < r.picks.size(); ++i) {
      r.message += "; at >= " + percent_text(r.picks[i].level) + ": ";
      r.message += r.picks[i].fleet >= 0 ? fleet_text(r.fleets[std::size_t(r.picks[i].fleet)]) + ", " +
                                               percent_text(r.fleets[std::size_t(r.picks[i].fleet)].p_meets_all)
                                         : std::string("none") + (w.budget_usd ? " within the budget" : "");
    }
  } else if (!r.pareto.empty()) {
    const Fleet& f = r.fleets[std::size_t(r.pareto.back())];
    r.message = "No fleet" + std::string(w.budget_usd ? " within " + dollars(*w.budget_usd) : "") +
                " is likely to serve " + mix + ": the best chance is " + fleet_text(f) + " at P = " + percent_text(f.p_meets_all);
  } else {
    r.message = "Cheapest fleet for " + mix + " at the predicted times: " + fleet_text(r.fleets.front()) +
                "; no validated error, so the probability that it holds is unknown";
  }
  r.optimise_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

WorkloadResult plan_workload(const store::Database& db, bool cache_writable, const std::vector<CatalogGpu>& catalog,
                             const Workload& w, const std::vector<WorkloadInput>& inputs) {
  WorkloadResult r;
  r.workload = w;
  std::map<std::string, int> volume_ids;
  std::vector<int> volume_of;
  std::vector<std::map<std::string, const PlanRow*>> single(w.sessions.size());
  std::vector<std::map<std::string, SplitRow>> split(w.sessions.size());
  std::vector<std::optional<SplitPlanResult>> split_plans(w.sessions.size());
  std::vector<std::string> no_time(w.sessions.size());
  for (std::size_t i = 0; i < w.sessions.size(); ++i) {
    PlanRequest q = inputs[i].request;
    q.vendor = w.vendor;
    q.top.reset();
    q.max_price.reset();
    q.fps = w.sessions[i].fps;
    q.budget_ms = 1000.0 / w.sessions[i].fps;
    r.plans.push_back(plan(db, cache_writable, catalog, q));
    volume_of.push_back(volume_ids.emplace(inputs[i].volume_key, int(volume_ids.size())).first->second);
  }
  for (std::size_t i = 0; i < w.sessions.size(); ++i) {
    const PlanResult& p = r.plans[i];
    if (p.memory_only) no_time[i] = "session '" + w.sessions[i].name + "' has no time on any GPU";
    bool needs_split = false;
    for (const PlanRow& row : p.rows) {
      if (row.source != "catalog") continue;
      single[i][row.name] = &row;
      needs_split = needs_split || !row.memory.fits;
    }
    if (needs_split && !p.memory_only) {
      PlanRequest q = p.request;
      split_plans[i] = plan_split(db, cache_writable, catalog, q, inputs[i].split);
      for (const SplitRow& row : split_plans[i]->rows)
        if (row.gpus > 0 && row.row.source == "catalog") split[i][row.row.name] = row;
      for (const auto& warn : split_plans[i]->warnings) r.warnings.push_back(w.sessions[i].name + " (split): " + warn);
    }
  }
  std::vector<KindLoads> kinds;
  for (const CatalogGpu& gpu : catalog) {
    if (w.vendor && gpu.vendor != *w.vendor) continue;
    KindLoads k;
    k.gpu = &gpu;
    k.usable_bytes = gpu.vram_gb * 1e9 * usable_vram_share;
    for (std::size_t i = 0; i < w.sessions.size() && k.why.empty(); ++i) {
      const WorkloadSession& s = w.sessions[i];
      if (!no_time[i].empty()) {
        k.why = no_time[i];
        break;
      }
      const auto it = single[i].find(gpu.name);
      if (it == single[i].end() || !(it->second->predicted_ms > 0)) {
        k.why = s.name + ": no predicted time on this GPU";
        break;
      }
      const PlanRow* row = it->second;
      SessionLoad x;
      x.name = s.name, x.users = s.users, x.fps = s.fps, x.volume = volume_of[i];
      const MemoryNeed& need = r.plans[i].need;
      x.image_bytes = need.image;
      FleetSession shown{s.name, s.users, 0, 1, row->predicted_ms, row->low_ms, row->high_ms, row->confidence};
      if (row->memory.fits) {
        x.frame_ms = row->predicted_ms;
        x.volume_bytes = need.volume + need.bricks + need.transfer_function;
        x.shift = row->error_shift, x.gpu_errors = row->gpu_errors, x.volume_errors = row->volume_errors;
      } else {
        const auto sp = split[i].find(gpu.name);
        if (sp == split[i].end()) {
          k.why = s.name + ": its volume (" + format_size(need.total()) + ") fits no split of up to " +
                  std::to_string(max_split_gpus) + " of this GPU";
          break;
        }
        const PlanRow& srow = sp->second.row;
        x.group = sp->second.gpus;
        x.frame_ms = srow.predicted_ms;
        x.volume_bytes = std::max(0.0, srow.memory.needed_bytes - need.image);
        x.shift = srow.error_shift, x.gpu_errors = srow.gpu_errors, x.volume_errors = srow.volume_errors;
        shown = {s.name, s.users, 0, x.group, srow.predicted_ms, srow.low_ms, srow.high_ms, srow.confidence};
      }
      k.sessions.push_back(std::move(x));
      k.shown.push_back(shown);
    }
    kinds.push_back(std::move(k));
  }
  std::set<std::string> seen;  // one warning said once, naming the first session it came from
  for (std::size_t i = 0; i < w.sessions.size(); ++i)
    for (const auto& warn : r.plans[i].warnings)
      if (seen.insert(warn).second) r.warnings.push_back(w.sessions[i].name + ": " + warn);
  choose_fleets(r, kinds);
  for (std::size_t i = 0; i < w.sessions.size(); ++i)
    if (!no_time[i].empty()) {
      // Every kind fails alike: the session's own answer says what to collect.
      r.message = "No fleet for this workload: session '" + w.sessions[i].name + "' has no time on any GPU. " +
                  r.plans[i].message;
      break;
    }
  return r;
}

}  // namespace volperf::plan
