#include "collect/timing.hpp"

#include <chrono>

#include "core/error.hpp"
#include "device/opencl.hpp"
#include "store/results.hpp"

namespace volperf::collect {

namespace {

ConfigTiming failed(std::string reason) {
  ConfigTiming t;
  t.ok = false;
  t.reason = std::move(reason);
  return t;
}

}  // namespace

void guarded(ConfigTiming& t, const std::function<void()>& step) {
  if (!t.ok) return;
  try {
    step();
  } catch (const cl::Error& e) {
    t = failed(std::string("OpenCL error in ") + e.what() + ": " + device::cl_error_name(e.err()));
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Runtime) throw;
    t = failed(e.what());
  }
}

void warm_up(render::Renderer& renderer, const scene::RenderConfig& config, int frames, ConfigTiming& t,
             const render::RenderOptions& options) {
  guarded(t, [&] {
    for (int i = 0; i < frames && t.ok; ++i) {
      const auto frame = renderer.render(config, options);
      if (!frame.valid) t = failed("invalid frame in warm-up: " + frame.invalid_reason);
    }
  });
}

void time_slice(render::Renderer& renderer, const scene::RenderConfig& config, double budget_ms, int min_reps,
                int max_reps, ConfigTiming& t, const render::RenderOptions& options) {
  guarded(t, [&] {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    for (int n = 1;; ++n) {
      const auto frame = renderer.render(config, options);
      if (!frame.valid) {
        t = failed("invalid frame: " + frame.invalid_reason);
        return;
      }
      t.samples_ms.push_back(frame.kernel_ms);
      const double wall_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
      if ((wall_ms >= budget_ms && n >= min_reps) || n >= max_reps) break;
    }
  });
}

void finish_timing(render::Renderer& renderer, const scene::RenderConfig& config, ConfigTiming& t) {
  guarded(t, [&] {
    const auto counted = renderer.render(config, {.counters = true});
    if (!counted.valid) {
      t = failed("invalid frame: " + counted.invalid_reason);
      return;
    }
    t.counters = counted.counters;
    t.kernel_variant = renderer.packet_width(config) ? "packet" : "scalar";
    t.volume_path = render::to_string(renderer.volume_path(config));
    t.tf_path = render::to_string(renderer.tf_path(config));
    t.summary = stats::summarize(t.samples_ms);
    t.outliers = stats::outliers(t.samples_ms);
  });
}

ConfigTiming time_configuration(render::Renderer& renderer, const scene::RenderConfig& config,
                                const TimingOptions& o) {
  ConfigTiming t;
  warm_up(renderer, config, o.warmup, t);
  time_slice(renderer, config, o.budget_ms, o.min_reps, o.max_reps, t);
  finish_timing(renderer, config, t);
  return t;
}

void store_configuration(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, int seq,
                         const scene::RenderConfig& config, const ConfigTiming& t,
                         const std::optional<store::SplitResult>& split) {
  store::Transaction tx(db);
  store::ConfigResultRow r;
  r.run_id = run_id;
  r.volume_id = volume_id;
  r.configuration_id = store::configuration_id(db, scene::config_hash(config), scene::canonical_json(config));
  r.seq = seq;
  r.ok = t.ok;
  if (!t.ok) r.reason = t.reason;
  r.n = std::int64_t(t.ok ? t.samples_ms.size() : 0);
  if (t.ok) {
    r.median_ms = t.summary.median;
    r.min_ms = t.summary.min;
    r.mad_ms = t.summary.mad;
    r.mean_ms = t.summary.mean;
  }
  for (bool f : t.outliers) r.outliers += f;
  if (t.counters) {
    r.samples_taken = std::int64_t(t.counters->samples);
    r.rays_terminated = std::int64_t(t.counters->rays_terminated_early);
    r.bricks_skipped = std::int64_t(t.counters->bricks_skipped);
    r.rays = std::int64_t(t.counters->rays);
    r.bricks_visited = std::int64_t(t.counters->bricks_visited);
    if (t.counters->working_set_bytes) r.working_set_bytes = std::int64_t(*t.counters->working_set_bytes);
  }
  if (!t.kernel_variant.empty()) r.kernel_variant = t.kernel_variant;
  if (!t.volume_path.empty()) r.volume_path = t.volume_path;
  if (!t.tf_path.empty()) r.tf_path = t.tf_path;
  r.samples_ms = t.samples_ms;
  r.sample_outliers = t.outliers;
  store::insert_config_result(db, r);
  if (split) {
    store::SplitResult s = *split;
    s.run_id = run_id;
    s.volume_id = volume_id;
    s.seq = seq;
    store::insert_split_result(db, s);
  }
  tx.commit();
}

void store_anchor(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, int after_seq,
                  const ConfigTiming& t) {
  store::insert_anchor(db, {run_id, volume_id, after_seq, std::int64_t(t.samples_ms.size()), t.summary.median,
                            t.summary.mad});
}

}  // namespace volperf::collect
