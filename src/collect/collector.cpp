#include "collect/collector.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <set>
#include <utility>

#include "bench/bench.hpp"
#include "collect/device_lock.hpp"
#include "collect/empty_frame.hpp"
#include "collect/interleave.hpp"
#include "collect/interrupt.hpp"
#include "collect/records.hpp"
#include "collect/collection_run.hpp"
#include "collect/split_timing.hpp"
#include "collect/timing.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/stats.hpp"
#include "device/session.hpp"
#include "render/device_fit.hpp"
#include "render/probe.hpp"
#include "render/renderer.hpp"
#include "render/rounds.hpp"
#include "store/records.hpp"
#include "store/results.hpp"
#include "store/runs.hpp"
#include "store/volumes.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

namespace volperf::collect {

namespace {

std::string eta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const int s = int(seconds + 0.5);
  return std::to_string(s / 60) + "m" + (s % 60 < 10 ? "0" : "") + std::to_string(s % 60) + "s";
}

// A volume being timed: its data, renderer, pending configurations and their timings so far.
struct TimedVolume {
  TimedVolume(CollectionVolume& v, std::size_t i, volume::Volume data) : pv(v), index(i), volume(std::move(data)) {}
  CollectionVolume& pv;
  std::size_t index;  // in the run's volumes
  volume::Volume volume;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<std::size_t> pending;
  std::vector<ConfigTiming> timings;  // by sequence position
  std::unique_ptr<SplitTimer> splitter;
};

// One device, one run: bench, then every (volume, configuration) not yet stored for this run.
RunOutcome run_device(const store::Database& db, const device::DeviceInfo& info, CollectionRun& run) {
  DeviceLock lock(info.fingerprint, info.name);
  device::Session session(info);
  if (!session.profiling())
    log::warn(info.name + ": no profiling queue; kernel times fall back to the host clock");

  const std::int64_t device_id = collect::upsert_device(db, info);
  if (!run.run_id)
    start_run(db, run, device_id);
  else
    store::reopen_run(db, *run.run_id);
  RunOutcome out{run.run_uuid, info.name, "running", *run.run_id, 0,
                 int(run.volumes.size() * run.sequence.size()), {}};

  if (run.bench && !store::has_device_measurements(db, *run.run_id)) {
    log::info(info.name + ": micro-benchmarks");
    bench::BenchOptions bo;
    bo.quick = run.bench_quick;
    bench::run_benchmarks(session, bo, [&](const bench::BenchResult& r) {
      bench::store_result(db, *run.run_id, device_id, r);
    });
  }

  using clock = std::chrono::steady_clock;
  const auto started = clock::now();
  int done_here = 0;
  const int already = store::config_result_count(db, *run.run_id);
  out.configs_done = already;
  // Volumes that are not finished, in groups timed together: every round visits each configuration of every
  // volume in the group, so a spell of load (another process on the host) touches every volume a little
  // instead of one volume entirely (collect/interleave.hpp).
  std::vector<std::size_t> unfinished;                    // indices in run.volumes
  std::vector<std::set<int>> finished;                     // each one's stored sequence positions
  std::vector<std::uint64_t> unfinished_bytes;             // and the device bytes of its voxels
  for (std::size_t vi = 0; vi < run.volumes.size(); ++vi) {
    auto stored = store::stored_sequence_numbers(db, *run.run_id, run.volumes[vi].volume_id);
    if (stored.size() == run.sequence.size()) continue;
    const volume::Header h = volume::read_header(run.volumes[vi].path);
    unfinished.push_back(vi);
    finished.push_back(std::move(stored));
    unfinished_bytes.push_back(std::uint64_t(h.dims[0]) * h.dims[1] * h.dims[2] * volume::storage_bytes_per_voxel(h.type));
  }
  for (const auto& group : interleave_groups(unfinished_bytes, interleave_limit_bytes(info.global_mem_bytes))) {
    if (interrupted()) break;
    std::vector<std::unique_ptr<TimedVolume>> members;
    for (std::size_t g : group) {
      const std::size_t vi = unfinished[g];
      auto tv = std::make_unique<TimedVolume>(run.volumes[vi], vi, load_run_volume(run.volumes[vi]));
      render::check_fits_device(tv->volume, info, false);
      tv->renderer = std::make_unique<render::Renderer>(session, tv->volume);
      // The kernel variant and volume path by measurement on this device and volume; each stored result
      // records the pair it was timed with (schema 12).
      const render::PathChoice choice = render::probe_paths(*tv->renderer, run.sequence.front());
      log::info(info.name + " | " + tv->pv.name + ": " + (choice.packet ? "packet" : "scalar") + " kernel, " +
                render::to_string(choice.path) + " volume path (probe " + choice.to_json()["probe"].dump() + ")");
      // The fixed cost of a frame that takes no sample, once per run.
      store_empty_frame_once(db, *run.run_id, device_id, info.name, *tv->renderer, run.sequence.front(), run.timing);
      for (std::size_t seq = 0; seq < run.sequence.size(); ++seq)
        if (!finished[g].count(int(seq))) tv->pending.push_back(seq);
      tv->timings.resize(run.sequence.size());
      // With --split, each configuration is also rendered split right after its last slice (schema 13).
      if (run.split > 0) tv->splitter = std::make_unique<SplitTimer>(*tv->renderer, tv->volume, run.split, run.sequence);
      members.push_back(std::move(tv));
    }
    // The group's pending configurations in one list, volume by volume: one slice of each per round.
    std::vector<std::pair<TimedVolume*, std::size_t>> items;
    for (auto& tv : members)
      for (std::size_t seq : tv->pending) items.emplace_back(tv.get(), seq);
    // Every pending configuration gets one slice of its budget per round and is stored (one transaction)
    // right after its slice of the last round. An interruption stops after the current slice; what was not
    // stored yet is timed again from the start by --resume.
    const TimingOptions& o = run.timing;
    const int rounds = std::max(1, o.rounds);
    // One round's share of the budget; after the first round one untimed frame, because the previous
    // slice rendered another configuration.
    const TimingOptions slice{o.budget_ms / rounds, (o.min_reps + rounds - 1) / rounds,
                              std::max(1, o.max_reps / rounds), 1, 1};
    render::run_rounds(rounds, items.size(), {.slice = [&](int round, std::size_t k) {
        TimedVolume& tv = *items[k].first;
        const std::size_t seq = items[k].second;
        render::Renderer& renderer = *tv.renderer;
        // Progress in configurations' worth of timing: the finished ones plus this group's share so far.
        const double elapsed = std::chrono::duration<double>(clock::now() - started).count();
        const double in_group = (round * double(items.size()) + double(k)) / rounds;
        const double done_equiv = done_here + in_group;
        const double remaining = out.configs_total - out.configs_done - in_group;
        log::progress(info.name + " | " + tv.pv.name + " (" + std::to_string(tv.index + 1) + "/" +
                      std::to_string(run.volumes.size()) + ") | config " + std::to_string(seq + 1) + "/" +
                      std::to_string(run.sequence.size()) + " | round " + std::to_string(round + 1) + "/" +
                      std::to_string(rounds) + " | ETA " +
                      eta(done_equiv > 0 ? elapsed / done_equiv * remaining : NAN));
        ConfigTiming& t = tv.timings[seq];
        warm_up(renderer, run.sequence[seq], round == 0 ? o.warmup : slice.warmup, t);
        time_slice(renderer, run.sequence[seq], slice.budget_ms, slice.min_reps, slice.max_reps, t);
        if (round + 1 < rounds) return;
        finish_timing(renderer, run.sequence[seq], t);
        std::optional<store::SplitResult> split;
        if (tv.splitter && t.ok) split = tv.splitter->time(run.sequence[seq], std::max(1, o.min_reps));
        store_configuration(db, *run.run_id, tv.pv.volume_id, int(seq), run.sequence[seq], t, split);
        if (!t.ok) log::warn(info.name + " | " + tv.pv.name + " | config " + std::to_string(seq) + ": " + t.reason);
        // With one round, drift probes between configurations (with more, after each round below).
        if (rounds == 1 && anchor_after(int(seq), int(run.sequence.size())) && seq > 0) {
          const ConfigTiming anchor = time_configuration(renderer, run.sequence[0], o);
          if (anchor.ok) store_anchor(db, *run.run_id, tv.pv.volume_id, int(seq), anchor);
        }
        ++done_here;
        ++out.configs_done;
      },
      // Drift probe of every volume after each round: its first configuration again, for one slice.
      .after_round = [&](int round) {
        if (interrupted() || rounds == 1) return;
        for (auto& tv : members) {
          const ConfigTiming anchor = time_configuration(*tv->renderer, run.sequence[0], slice);
          const int position = int((round + 1) * run.sequence.size() - 1);  // in the volume's interleaved timeline
          if (anchor.ok) store_anchor(db, *run.run_id, tv->pv.volume_id, position, anchor);
        }
      },
      .stop = [] { return interrupted(); }});
  }
  log::progress_done();
  out.status = out.configs_done == out.configs_total ? "complete" : "partial";
  std::optional<std::string> reason;
  if (interrupted()) reason = "interrupted by signal " + std::to_string(interrupt_signal()) + "; resume with --resume " + run.run_uuid;
  store::finish_run(db, *run.run_id, out.status, reason);
  out.averages = run_averages(db, *run.run_id);
  return out;
}

}  // namespace

std::vector<RunOutcome> collect(const store::Database& db, const CollectOptions& options) {
  const auto devices = device::discover();
  std::vector<CollectionRun> runs = options.resume
                                        ? std::vector<CollectionRun>{resume_run(db, *options.resume, devices, options.settings_given)}
                                        : new_runs(db, options, devices);
  InterruptGuard guard;
  std::vector<RunOutcome> outcomes;
  for (CollectionRun& run : runs) {
    if (interrupted()) break;
    try {
      outcomes.push_back(run_device(db, run.device, run));
    } catch (...) {
      if (run.run_id) {
        try {
          store::finish_run(db, *run.run_id, "failed", "stopped by an error; see the collector's log");
        } catch (...) {
        }
      }
      throw;
    }
  }
  return outcomes;
}

std::vector<VolumeAverage> run_averages(const store::Database& db, std::int64_t run_id) {
  std::vector<VolumeAverage> out;
  std::vector<double> variance_sums;
  for (const auto& r : store::run_results(db, run_id)) {
    if (out.empty() || out.back().volume_hash != r.volume_hash) {
      VolumeAverage a;
      a.device = r.device;
      a.device_fingerprint = r.device_fingerprint;
      a.volume = r.volume;
      a.volume_hash = r.volume_hash;
      out.push_back(a);
      variance_sums.push_back(0);
    }
    VolumeAverage& a = out.back();
    if (r.status != "ok") {
      ++a.failed_configs;
      continue;
    }
    ++a.configs;
    a.mean_ms += r.median_ms;
    // Standard error of a median ~ 1.2533 sigma / sqrt(n), sigma ~ 1.4826 MAD for normal-like noise.
    const double se = 1.2533 * 1.4826 * r.mad_ms / std::sqrt(double(std::max<std::int64_t>(1, r.n)));
    variance_sums.back() += se * se;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    VolumeAverage& a = out[i];
    if (a.configs == 0) continue;
    a.mean_ms /= a.configs;
    // Drift: the first configuration measured again during the run. Slow changes of the machine's speed
    // move every configuration together, so their relative spread applies to the mean undivided.
    const std::vector<double> medians = store::anchor_medians(db, run_id, a.volume_hash);
    if (medians.size() >= 2) {
      const auto s = stats::summarize(medians);
      a.drift_rel = s.cv;
      a.anchors = int(medians.size());
    }
    const double statistical = std::sqrt(variance_sums[i]) / a.configs;
    const double drift = a.drift_rel * a.mean_ms;
    a.spread_ms = 1.96 * std::sqrt(statistical * statistical + drift * drift);
  }
  return out;
}

nlohmann::json to_json(const RunOutcome& o) {
  nlohmann::json averages = nlohmann::json::array();
  for (const auto& a : o.averages)
    averages.push_back({{"device", a.device},
                        {"device_fingerprint", a.device_fingerprint},
                        {"volume", a.volume},
                        {"volume_hash", a.volume_hash},
                        {"mean_ms", a.mean_ms},
                        {"spread_ms", a.spread_ms},
                        {"drift_rel", a.drift_rel},
                        {"anchors", a.anchors},
                        {"configs", a.configs},
                        {"failed_configs", a.failed_configs}});
  return {{"run_id", o.run_uuid},    {"device", o.device},         {"status", o.status},
          {"configs_done", o.configs_done}, {"configs_total", o.configs_total}, {"averages", averages}};
}

}  // namespace volperf::collect
