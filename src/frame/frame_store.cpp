#include "frame/frame_store.hpp"

#include <cmath>

#include "core/error.hpp"

namespace volperf::frame {
namespace {

std::int64_t configuration_id(const store::Database& db, const scene::RenderConfig& c) {
  db.prepare("INSERT INTO configuration (config_hash, params) VALUES (?, ?) ON CONFLICT (config_hash) DO NOTHING")
      .bind_all(scene::config_hash(c), scene::canonical_json(c))
      .run();
  store::Statement s = db.prepare("SELECT configuration_id FROM configuration WHERE config_hash = ?");
  s.bind_all(scene::config_hash(c));
  s.step();
  return s.int64(0);
}

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

}  // namespace

void store_frames(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, const StoredSequence& seq,
                  const std::vector<FrameRecord>& frames, const std::vector<FramePrediction>& predictions) {
  store::Transaction tx(db);
  store::Statement insert = db.prepare(R"(
    INSERT INTO frame (run_id, volume_id, configuration_id, role, sequence, seed, seq, n, median_ms, mad_ms, min_ms, samples,
                       feature_us, tf_us, probe_rays, probe_brick_steps, model_ms, predicted_ms, corrected, predict_us)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
  store::Statement feature = db.prepare("INSERT INTO frame_feature (frame_id, name, value) VALUES (?, ?, ?)");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    insert.reset();
    insert.bind_all(run_id, volume_id, configuration_id(db, f.config), seq.role, to_string(seq.kind), std::int64_t(seq.seed),
                    std::int64_t(f.seq), std::int64_t(f.kernel_ms.size()), f.median_ms, f.mad_ms, f.min_ms,
                    nlohmann::json(f.kernel_ms).dump(), f.feature_us, f.tf_us, std::int64_t(f.work.rays),
                    std::int64_t(f.work.brick_steps));
    if (i < predictions.size()) {
      const FramePrediction& p = predictions[i];
      insert.bind(17, finite(p.model_ms)).bind(18, finite(p.predicted_ms));
      insert.bind(19, std::int64_t(p.correction.applied ? 1 : 0)).bind(20, p.predict_us);
    } else {
      for (int k = 17; k <= 20; ++k) insert.bind(k, std::nullopt);
    }
    insert.run();
    const std::int64_t frame_id = db.last_insert_id();
    for (int k = 0; k < feature_count; ++k) {
      feature.reset();
      feature.bind_all(frame_id, feature_names()[std::size_t(k)], f.features[std::size_t(k)]).run();
    }
  }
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
  db.prepare(R"(INSERT INTO frame_model (run_id, name, form, intercept, terms, floor_ms, train_r2, test_r2, test_median_rel_error)
                VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?))")
      .bind_all(run_id, m.spec().name, to_string(m.spec().form), fit.coefficients[0], terms.dump(),
                m.spec().floor ? std::optional<double>(m.floor_ms()) : std::nullopt, finite(m.train_r2()), finite(test_r2),
                finite(test_rel))
      .run();
}

std::vector<FrameRecord> load_frames(const store::Database& db, const std::string& run_uuid, const std::string& role,
                                     MeasureOptions::Statistic statistic) {
  store::Statement s = db.prepare(R"(
    SELECT f.frame_id, f.seq, f.median_ms, f.mad_ms, f.samples, f.feature_us, f.tf_us, f.probe_rays, f.probe_brick_steps,
           c.params, f.min_ms
    FROM frame f JOIN run r USING (run_id) JOIN configuration c USING (configuration_id)
    WHERE r.uuid = ? AND f.role = ? ORDER BY f.seq)");
  s.bind_all(run_uuid, role);
  store::Statement feature = db.prepare("SELECT name, value FROM frame_feature WHERE frame_id = ?");
  std::vector<FrameRecord> out;
  while (s.step()) {
    FrameRecord f;
    f.seq = int(s.int64(1));
    f.median_ms = s.real(2);
    f.mad_ms = s.real(3);
    f.kernel_ms = nlohmann::json::parse(s.text(4)).get<std::vector<double>>();
    f.feature_us = s.real(5);
    f.tf_us = s.real(6);
    f.work = {std::uint64_t(s.int64(7)), std::uint64_t(s.int64(8))};
    f.config = scene::from_json(nlohmann::json::parse(s.text(9)));
    f.min_ms = s.real(10);
    f.ms = statistic == MeasureOptions::Statistic::Min ? f.min_ms : f.median_ms;
    feature.reset();
    feature.bind_all(s.int64(0));
    while (feature.step())
      if (const int k = feature_index(feature.text(0)); k >= 0) f.features[std::size_t(k)] = feature.real(1);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace volperf::frame
