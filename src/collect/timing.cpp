#include "collect/timing.hpp"

#include <chrono>

#include "core/error.hpp"
#include "core/util.hpp"
#include "device/opencl.hpp"

namespace volperf::collect {

namespace {

ConfigTiming failed(std::string reason) {
  ConfigTiming t;
  t.ok = false;
  t.reason = std::move(reason);
  return t;
}

// Runs `step`; an OpenCL or runtime error fails the configuration instead of the collection.
template <class Step>
void guarded(ConfigTiming& t, Step step) {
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

}  // namespace

void warm_up(render::Renderer& renderer, const scene::RenderConfig& config, int frames, ConfigTiming& t) {
  guarded(t, [&] {
    for (int i = 0; i < frames && t.ok; ++i) {
      const auto frame = renderer.render(config);
      if (!frame.valid) t = failed("invalid frame in warm-up: " + frame.invalid_reason);
    }
  });
}

void time_slice(render::Renderer& renderer, const scene::RenderConfig& config, double budget_ms, int min_reps,
                int max_reps, ConfigTiming& t) {
  guarded(t, [&] {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    for (int n = 1;; ++n) {
      const auto frame = renderer.render(config);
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
                         const scene::RenderConfig& config, const ConfigTiming& t) {
  store::Transaction tx(db);
  db.prepare("INSERT INTO configuration (config_hash, params) VALUES (?, ?) ON CONFLICT (config_hash) DO NOTHING")
      .bind_all(scene::config_hash(config), scene::canonical_json(config))
      .run();
  auto id_query = db.prepare("SELECT configuration_id FROM configuration WHERE config_hash = ?");
  id_query.bind(1, scene::config_hash(config));
  id_query.step();
  const std::int64_t config_id = id_query.int64(0);

  std::int64_t outlier_count = 0;
  for (bool f : t.outliers) outlier_count += f;
  auto insert = db.prepare(R"(
    INSERT INTO config_result (run_id, volume_id, configuration_id, seq, status, reason, n, median_ms, min_ms,
                               mad_ms, mean_ms, outliers, samples_taken, rays_terminated, bricks_skipped,
                               finished_at, rays, bricks_visited, working_set_bytes, kernel_variant, volume_path)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
  insert.bind_all(run_id, volume_id, config_id, seq, std::string(t.ok ? "ok" : "failed"));
  insert.bind(6, t.ok ? std::optional<std::string>() : std::optional<std::string>(t.reason));
  insert.bind(7, std::int64_t(t.ok ? t.samples_ms.size() : 0));
  if (t.ok) {
    insert.bind(8, t.summary.median).bind(9, t.summary.min).bind(10, t.summary.mad).bind(11, t.summary.mean);
  } else {
    for (int i = 8; i <= 11; ++i) insert.bind(i, std::nullopt);
  }
  insert.bind(12, outlier_count);
  if (t.counters) {
    insert.bind(13, std::int64_t(t.counters->samples)).bind(14, std::int64_t(t.counters->rays_terminated_early));
    insert.bind(15, std::int64_t(t.counters->bricks_skipped));
  } else {
    for (int i = 13; i <= 15; ++i) insert.bind(i, std::nullopt);
  }
  insert.bind(16, util::utc_now_iso8601());
  if (t.counters) {
    insert.bind(17, std::int64_t(t.counters->rays)).bind(18, std::int64_t(t.counters->bricks_visited));
    insert.bind(19, t.counters->working_set_bytes ? std::optional<std::int64_t>(std::int64_t(*t.counters->working_set_bytes))
                                                  : std::optional<std::int64_t>());
  } else {
    for (int i = 17; i <= 19; ++i) insert.bind(i, std::nullopt);
  }
  auto text_or_null = [](const std::string& x) { return x.empty() ? std::optional<std::string>() : std::optional<std::string>(x); };
  insert.bind(20, text_or_null(t.kernel_variant)).bind(21, text_or_null(t.volume_path));
  insert.run();
  const std::int64_t result_id = db.last_insert_id();
  auto sample = db.prepare("INSERT INTO sample (result_id, idx, ms, outlier) VALUES (?, ?, ?, ?)");
  for (std::size_t i = 0; i < t.samples_ms.size(); ++i) {
    sample.reset();
    sample.bind_all(result_id, std::int64_t(i), t.samples_ms[i], std::int64_t(t.outliers[i] ? 1 : 0)).run();
  }
  tx.commit();
}

void store_anchor(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, int after_seq,
                  const ConfigTiming& t) {
  db.prepare(R"(INSERT INTO anchor_result (run_id, volume_id, after_seq, n, median_ms, mad_ms, finished_at)
                VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT DO NOTHING)")
      .bind_all(run_id, volume_id, after_seq, std::int64_t(t.samples_ms.size()), t.summary.median, t.summary.mad,
                util::utc_now_iso8601())
      .run();
}

}  // namespace volperf::collect
