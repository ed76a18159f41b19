#include "frame/frame_store.hpp"

#include <cmath>

#include "core/error.hpp"
#include "store/frames.hpp"
#include "store/results.hpp"

namespace volperf::frame {
namespace {

std::int64_t configuration_id(const store::Database& db, const scene::RenderConfig& c) {
  return store::configuration_id(db, scene::config_hash(c), scene::canonical_json(c));
}

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

}  // namespace

void store_frames(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, const StoredSequence& seq,
                  const std::vector<FrameRecord>& frames, const std::vector<FramePrediction>& predictions) {
  store::Transaction tx(db);
  std::vector<store::FrameRow> rows;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    store::FrameRow r;
    r.configuration_id = configuration_id(db, f.config);
    r.role = seq.role;
    r.sequence = to_string(seq.kind);
    r.seed = std::int64_t(seq.seed);
    r.seq = f.seq;
    r.n = std::int64_t(f.kernel_ms.size());
    r.median_ms = f.median_ms;
    r.mad_ms = f.mad_ms;
    r.min_ms = f.min_ms;
    r.samples_json = nlohmann::json(f.kernel_ms).dump();
    r.feature_us = f.feature_us;
    r.tf_us = f.tf_us;
    r.probe_rays = std::int64_t(f.work.rays);
    r.probe_brick_steps = std::int64_t(f.work.brick_steps);
    if (i < predictions.size()) {
      const FramePrediction& p = predictions[i];
      r.model_ms = finite(p.model_ms);
      r.predicted_ms = finite(p.predicted_ms);
      r.corrected = p.correction.applied ? 1 : 0;
      r.predict_us = p.predict_us;
    }
    for (int k = 0; k < feature_count; ++k) r.features.emplace_back(feature_names()[std::size_t(k)], f.features[std::size_t(k)]);
    rows.push_back(std::move(r));
  }
  store::insert_frames(db, run_id, volume_id, rows);
  tx.commit();
}

void store_model(const store::Database& db, std::int64_t run_id, const FramePredictor& m, double test_r2, double test_rel) {
  const auto& fit = m.fit_result();
  nlohmann::json terms = nlohmann::json::array();
  for (std::size_t j = 0; j < m.spec().terms.size(); ++j) {
    const Eigen::Index k = Eigen::Index(j) + 1;  // after the intercept
    terms.push_back({{"term", m.spec().terms[j].name()},
                     {"offset", m.spec().terms[j].offset},
                     {"coefficient", fit.coefficients[k]},
                     {"std_error", std::isfinite(fit.std_errors[k]) ? nlohmann::json(fit.std_errors[k]) : nlohmann::json()}});
  }
  store::insert_frame_model(db, run_id,
                            {m.spec().name, to_string(m.spec().form), fit.coefficients[0], terms.dump(),
                             m.spec().floor ? std::optional<double>(m.floor_ms()) : std::nullopt, finite(m.train_r2()),
                             finite(test_r2), finite(test_rel)});
}

std::vector<FrameRecord> load_frames(const store::Database& db, const std::string& run_uuid, const std::string& role,
                                     MeasureOptions::Statistic statistic) {
  std::vector<FrameRecord> out;
  for (const store::StoredFrame& stored : store::load_frames(db, run_uuid, role)) {
    FrameRecord f;
    f.seq = int(stored.seq);
    f.median_ms = stored.median_ms;
    f.mad_ms = stored.mad_ms;
    f.kernel_ms = nlohmann::json::parse(stored.samples_json).get<std::vector<double>>();
    f.feature_us = stored.feature_us;
    f.tf_us = stored.tf_us;
    f.work = {std::uint64_t(stored.probe_rays), std::uint64_t(stored.probe_brick_steps)};
    f.config = scene::from_json(nlohmann::json::parse(stored.params_json));
    f.min_ms = stored.min_ms;
    f.ms = statistic == MeasureOptions::Statistic::Min ? f.min_ms : f.median_ms;
    for (const auto& [name, value] : stored.features)
      if (const int k = feature_index(name); k >= 0) f.features[std::size_t(k)] = value;
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace volperf::frame
