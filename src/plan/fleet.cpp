#include "plan/fleet.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <unordered_map>

#include "model/predictor.hpp"

namespace volperf::plan {
namespace {

// Loads within this of the capacity count as within it: a GPU filled exactly by its sized loads is full, not
// over (the sums of a few products round either way).
constexpr double load_tolerance = 1e-12;

std::string fixed(double value, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

struct Packer {
  const std::vector<SessionLoad>& sessions;
  std::vector<int> items;  // sessions packed per GPU (group 1)
  double usable, capacity, factor;
  mutable std::vector<char> seen;  // scratch: volumes already counted in fits()

  double load(std::size_t s) const { return sessions[s].load_per_user() * factor; }

  // A GPU holding `count` users of each session (by index into items) fits its load and its memory.
  bool fits(const std::vector<int>& count) const {
    double busy = 0, bytes = 0;
    for (std::size_t k = 0; k < items.size(); ++k) {
      if (!count[k]) continue;
      const SessionLoad& s = sessions[std::size_t(items[k])];
      busy += count[k] * load(std::size_t(items[k]));
      bytes += count[k] * s.image_bytes;
      if (!seen[std::size_t(s.volume)]) seen[std::size_t(s.volume)] = 1, bytes += s.volume_bytes;
    }
    for (std::size_t k = 0; k < items.size(); ++k) seen[std::size_t(sessions[std::size_t(items[k])].volume)] = 0;
    return busy <= capacity * (1 + load_tolerance) && bytes <= usable;
  }
};

// First fit decreasing: each user, heaviest first, into the first GPU with room.
std::vector<std::vector<int>> first_fit_decreasing(const Packer& p, const std::vector<int>& users) {
  std::vector<std::size_t> order(p.items.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p.load(std::size_t(p.items[a])) > p.load(std::size_t(p.items[b]));
  });
  std::vector<std::vector<int>> bins;
  for (std::size_t k : order)
    for (int u = 0; u < users[k]; ++u) {
      bool placed = false;
      for (auto& bin : bins) {
        ++bin[k];
        if (p.fits(bin)) {
          placed = true;
          break;
        }
        --bin[k];
      }
      if (!placed) {
        bins.emplace_back(p.items.size(), 0);
        bins.back()[k] = 1;
      }
    }
  return bins;
}

// The least GPUs by dynamic programming over the users left per session. A GPU's pattern is chosen to hold
// one user of the first session with users left (every solution has such a GPU) and to be maximal (no user
// left fits in beside it: adding users to a GPU never costs one elsewhere). Returns nullopt where the
// patterns examined pass `budget` (then first fit decreasing answers).
std::optional<std::vector<std::vector<int>>> exact_packing(const Packer& p, const std::vector<int>& users,
                                                           std::uint64_t budget) {
  const std::size_t n = p.items.size();
  std::vector<std::uint64_t> radix(n, 1);
  for (std::size_t k = 1; k < n; ++k) radix[k] = radix[k - 1] * std::uint64_t(users[k - 1] + 1);
  auto key = [&](const std::vector<int>& left) {
    std::uint64_t code = 0;
    for (std::size_t k = 0; k < n; ++k) code += radix[k] * std::uint64_t(left[k]);
    return code;
  };
  struct Entry {
    int bins = 0;
    std::vector<int> pattern;
  };
  std::unordered_map<std::uint64_t, Entry> memo;
  std::uint64_t examined = 0;
  bool over = false;
  std::function<int(std::vector<int>&)> solve = [&](std::vector<int>& left) -> int {
    std::size_t first = 0;
    while (first < n && left[first] == 0) ++first;
    if (first == n) return 0;
    const std::uint64_t code = key(left);
    if (auto it = memo.find(code); it != memo.end()) return it->second.bins;
    Entry best{std::numeric_limits<int>::max(), {}};
    std::vector<int> pattern(n, 0);
    std::function<void(std::size_t)> choose = [&](std::size_t k) {
      if (over) return;
      if (k == n) {
        if (++examined > budget) {
          over = true;
          return;
        }
        // Maximal: no user left fits beside the pattern.
        for (std::size_t j = first; j < n; ++j)
          if (pattern[std::size_t(j)] < left[j]) {
            ++pattern[j];
            const bool room = p.fits(pattern);
            --pattern[j];
            if (room) return;
          }
        for (std::size_t j = 0; j < n; ++j) left[j] -= pattern[j];
        const int rest = solve(left);
        for (std::size_t j = 0; j < n; ++j) left[j] += pattern[j];
        if (rest != std::numeric_limits<int>::max() && rest + 1 < best.bins) best = {rest + 1, pattern};
        return;
      }
      const int low = k == first ? 1 : 0;
      for (int c = left[k]; c >= low; --c) {
        pattern[k] = c;
        if (p.fits(pattern)) choose(k + 1);
        if (over) break;
      }
      pattern[k] = 0;
    };
    choose(first);
    if (over) return std::numeric_limits<int>::max();
    memo[code] = best;
    return best.bins;
  };
  std::vector<int> left = users;
  if (solve(left) == std::numeric_limits<int>::max() || over) return std::nullopt;
  std::vector<std::vector<int>> bins;
  while (true) {
    const auto it = memo.find(key(left));
    if (it == memo.end() || it->second.pattern.empty()) break;
    bins.push_back(it->second.pattern);
    for (std::size_t j = 0; j < n; ++j) left[j] -= it->second.pattern[j];
  }
  return bins;
}

// The thinned errors a probability sums over: the same evenly spaced quantiles ErrorBand::combine uses, so
// one session on one GPU gets exactly its row's confidence. An absent band is the single error 0.
std::vector<double> points(const std::shared_ptr<const ErrorBand>& band) {
  if (!band || band->empty()) return {0.0};
  return thinned(band->log_errors(), combine_points);
}

bool has_errors(const std::shared_ptr<const ErrorBand>& band) { return band && !band->empty(); }

}  // namespace

Packing pack(const std::vector<SessionLoad>& sessions, double usable_bytes, double headroom, double factor) {
  Packing out;
  const double capacity = 1 - headroom;
  int top_volume = 0;
  for (const auto& x : sessions) top_volume = std::max(top_volume, x.volume);
  Packer p{sessions, {}, usable_bytes, capacity, factor, std::vector<char>(std::size_t(top_volume + 1), 0)};
  std::vector<int> users;
  double total = 0;
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    const SessionLoad& x = sessions[s];
    const double one = x.load_per_user() * factor;
    if (x.users < 1) continue;
    if (!(one > 0) || !std::isfinite(one)) {
      out.why = x.name + ": no predicted frame time on this GPU";
      return out;
    }
    if (one > capacity * (1 + load_tolerance)) {
      out.why = x.name + ": one user at " + fixed(x.fps, 3) + " fps needs " + fixed(100 * one, 0) +
                " % of " + (x.group > 1 ? "a group of " + std::to_string(x.group) + " GPUs" : "a GPU") +
                ", more than the " + fixed(100 * capacity, 0) + " % the headroom leaves";
      return out;
    }
    if (x.volume_bytes + x.image_bytes > usable_bytes) {
      out.why = x.name + ": the volume and one image do not fit " +
                (x.group > 1 ? "each GPU of a group of " + std::to_string(x.group) : std::string("one GPU"));
      return out;
    }
    if (x.group > 1) {  // a split session's users share groups of its own: its parts fill their memory
      int per_group = int(std::floor(capacity * (1 + load_tolerance) / one));
      if (x.image_bytes > 0)
        per_group = std::min(per_group, int(std::floor((usable_bytes - x.volume_bytes) / x.image_bytes)));
      per_group = std::max(per_group, 1);
      for (int left = x.users; left > 0; left -= per_group) {
        Bin b{x.group, std::vector<int>(sessions.size(), 0)};
        b.users[s] = std::min(left, per_group);
        out.bins.push_back(std::move(b));
        out.lower_bound += x.group;
      }
      continue;
    }
    p.items.push_back(int(s));
    users.push_back(x.users);
    total += x.users * one;
  }
  out.lower_bound += int(std::ceil(total / capacity - 1e-9));
  std::uint64_t states = 1;
  for (int u : users) states = states > max_exact_states ? states : states * std::uint64_t(u + 1);
  std::optional<std::vector<std::vector<int>>> packed;
  if (!users.empty() && states <= max_exact_states) packed = exact_packing(p, users, 2 * max_exact_states);
  out.exact = packed.has_value() || users.empty();
  if (!packed) packed = first_fit_decreasing(p, users);
  for (const auto& bin : *packed) {
    Bin b{1, std::vector<int>(sessions.size(), 0)};
    for (std::size_t k = 0; k < p.items.size(); ++k) b.users[std::size_t(p.items[k])] = bin[k];
    out.bins.push_back(std::move(b));
  }
  for (const Bin& b : out.bins) out.gpus += b.group;
  out.feasible = true;
  return out;
}

FleetProbability meet_probability(const std::vector<SessionLoad>& sessions, const Packing& packing, double headroom) {
  FleetProbability out;
  const std::size_t n = sessions.size();
  out.per_session.assign(n, model::missing);
  bool any = false;
  for (const auto& s : sessions) any = any || has_errors(s.gpu_errors) || has_errors(s.volume_errors);
  if (!packing.feasible || !any) {
    out.all = model::missing;
    out.method = "none";
    return out;
  }
  const double capacity = 1 - headroom;
  // The GPU errors: one draw for the kind, each session at the same quantile of its own band (the bands of
  // sessions on one kind are one model's; where they differ, the draws are comonotone).
  std::vector<std::vector<double>> g(n);
  std::size_t draws_g = 0;
  for (std::size_t s = 0; s < n; ++s) g[s] = points(sessions[s].gpu_errors), draws_g = std::max(draws_g, g[s].size());
  auto g_at = [&](std::size_t s, std::size_t i) {
    const auto& v = g[s];
    return v.size() == draws_g ? v[i] : v[std::min(v.size() - 1, std::size_t((double(i) + 0.5) / double(draws_g) * double(v.size())))];
  };
  // The volume errors: one draw per volume.
  std::map<int, std::vector<double>> volume_points;
  for (const auto& s : sessions)
    if (!volume_points.count(s.volume)) volume_points[s.volume] = points(s.volume_errors);
  std::vector<int> volume_ids;
  for (const auto& [id, pts] : volume_points) volume_ids.push_back(id);
  auto volume_index = [&](int id) { return std::size_t(std::lower_bound(volume_ids.begin(), volume_ids.end(), id) - volume_ids.begin()); };
  // Per GPU: its sessions, and whether it holds more than one volume.
  bool mixed = false;
  for (const Bin& b : packing.bins) {
    std::set<int> vols;
    for (std::size_t s = 0; s < n; ++s)
      if (b.users[s]) vols.insert(sessions[s].volume);
    mixed = mixed || vols.size() > 1;
  }
  // The load a GPU's user u of session s adds at error e: u x fps x t x shift x e^e / 1000.
  auto base = [&](const Bin& b, std::size_t s) {
    return b.users[s] * sessions[s].fps * sessions[s].frame_ms * sessions[s].shift / 1000.0;
  };
  double all = 0;
  std::vector<double> per(n, 0.0);
  if (!mixed) {
    out.method = "exact";
    // Given g, volume V meets on every GPU serving it iff v <= log(capacity / load without v) on each, i.e.
    // g_s + v <= log(capacity / load_s) for one session; counted as sums, as ErrorBand::combine does.
    for (std::size_t i = 0; i < draws_g; ++i) {
      std::vector<double> chance(volume_ids.size(), 1.0);  // of each volume's sessions meeting
      std::vector<double> session_chance(n, 1.0);
      for (std::size_t vi = 0; vi < volume_ids.size(); ++vi) {
        const auto& vs = volume_points[volume_ids[vi]];
        // Each GPU serving this volume: (its load at v = 0 and this g, the sessions it serves).
        struct Served {
          double load;
          std::vector<std::size_t> sessions;
          const Bin* bin;
        };
        std::vector<Served> gpus;
        for (const Bin& b : packing.bins) {
          Served x{0, {}, &b};
          for (std::size_t s = 0; s < n; ++s)
            if (b.users[s] && sessions[s].volume == volume_ids[vi]) x.load += base(b, s) * std::exp(g_at(s, i)), x.sessions.push_back(s);
          if (!x.sessions.empty()) gpus.push_back(std::move(x));
        }
        if (gpus.size() == 1 && gpus[0].sessions.size() == 1) {
          // One GPU, one session: e = g + v within log(capacity / load), the row's own comparison.
          const std::size_t s = gpus[0].sessions[0];
          const double limit = std::log(capacity / base(*gpus[0].bin, s));
          std::size_t ok = 0;
          for (double v : vs) ok += g_at(s, i) + v <= limit;
          chance[vi] = session_chance[s] = double(ok) / double(vs.size());
          continue;
        }
        std::size_t ok = 0;
        std::vector<std::size_t> ok_session(n, 0);
        for (double v : vs) {
          bool every = true;
          std::set<std::size_t> failed;
          for (const auto& x : gpus)
            if (x.load * std::exp(v) > capacity * (1 + load_tolerance)) {
              every = false;
              failed.insert(x.sessions.begin(), x.sessions.end());
            }
          ok += every;
          for (std::size_t s = 0; s < n; ++s)
            if (sessions[s].volume == volume_ids[vi]) ok_session[s] += !failed.count(s);
        }
        chance[vi] = double(ok) / double(vs.size());
        for (std::size_t s = 0; s < n; ++s)
          if (sessions[s].volume == volume_ids[vi]) session_chance[s] = double(ok_session[s]) / double(vs.size());
      }
      double product = 1;
      for (double c : chance) product *= c;
      all += product;
      for (std::size_t s = 0; s < n; ++s) per[s] += session_chance[s];
    }
  } else {
    out.method = "monte-carlo";
    // Fewer GPU-error points than the exact path (evenly spaced quantiles of each band) times a fixed-seed
    // sample of the volume errors: draws_g x monte_carlo_draws scenarios, each GPU's load a short sum.
    const std::size_t mc_g = std::min<std::size_t>(draws_g, 50);
    std::vector<std::vector<double>> eg(mc_g, std::vector<double>(n));
    for (std::size_t i = 0; i < mc_g; ++i)
      for (std::size_t s = 0; s < n; ++s)
        eg[i][s] = std::exp(g_at(s, std::min(draws_g - 1, std::size_t((double(i) + 0.5) / double(mc_g) * double(draws_g)))));
    std::mt19937_64 rng(20261225);
    std::vector<std::vector<double>> ev(monte_carlo_draws, std::vector<double>(volume_ids.size()));
    for (auto& draw : ev)
      for (std::size_t vi = 0; vi < volume_ids.size(); ++vi) {
        const auto& pts = volume_points[volume_ids[vi]];
        draw[vi] = std::exp(pts[std::uniform_int_distribution<std::size_t>(0, pts.size() - 1)(rng)]);
      }
    struct Term {
      std::size_t session, volume;
      double base;
    };
    std::vector<std::vector<Term>> terms;  // per GPU
    for (const Bin& b : packing.bins) {
      auto& t = terms.emplace_back();
      for (std::size_t s = 0; s < n; ++s)
        if (b.users[s]) t.push_back({s, volume_index(sessions[s].volume), base(b, s)});
    }
    const double limit = capacity * (1 + load_tolerance);
    std::vector<char> failed(n);
    for (std::size_t i = 0; i < mc_g; ++i) {
      std::size_t ok = 0;
      std::vector<std::size_t> ok_session(n, 0);
      for (const auto& draw : ev) {
        std::fill(failed.begin(), failed.end(), 0);
        bool every = true;
        for (const auto& t : terms) {
          double load = 0;
          for (const Term& x : t) load += x.base * eg[i][x.session] * draw[x.volume];
          if (load > limit) {
            every = false;
            for (const Term& x : t) failed[x.session] = 1;
          }
        }
        ok += every;
        for (std::size_t s = 0; s < n; ++s) ok_session[s] += !failed[s];
      }
      all += double(ok) / double(ev.size());
      for (std::size_t s = 0; s < n; ++s) per[s] += double(ok_session[s]) / double(ev.size());
    }
    draws_g = mc_g;
  }
  out.all = all / double(draws_g);
  for (std::size_t s = 0; s < n; ++s) out.per_session[s] = sessions[s].users > 0 ? per[s] / double(draws_g) : 1.0;
  return out;
}

}  // namespace volperf::plan
