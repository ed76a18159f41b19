#include "store/frames.hpp"

namespace volperf::store {

void insert_frames(const Database& db, std::int64_t run_id, std::int64_t volume_id, const std::vector<FrameRow>& frames) {
  Statement insert = db.prepare(R"(
    INSERT INTO frame (run_id, volume_id, configuration_id, role, sequence, seed, seq, n, median_ms, mad_ms, min_ms, samples,
                       feature_us, tf_us, probe_rays, probe_brick_steps, model_ms, predicted_ms, corrected, predict_us)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
  Statement feature = db.prepare("INSERT INTO frame_feature (frame_id, name, value) VALUES (?, ?, ?)");
  for (const FrameRow& f : frames) {
    insert.reset();
    insert.bind_all(run_id, volume_id, f.configuration_id, f.role, f.sequence, f.seed, f.seq, f.n, f.median_ms, f.mad_ms,
                    f.min_ms, f.samples_json, f.feature_us, f.tf_us, f.probe_rays, f.probe_brick_steps, f.model_ms,
                    f.predicted_ms, f.corrected, f.predict_us);
    insert.run();
    const std::int64_t frame_id = db.last_insert_id();
    for (const auto& [name, value] : f.features) {
      feature.reset();
      feature.bind_all(frame_id, name, value).run();
    }
  }
}

void insert_frame_model(const Database& db, std::int64_t run_id, const FrameModelRow& m) {
  db.prepare(R"(INSERT INTO frame_model (run_id, name, form, intercept, terms, floor_ms, train_r2, test_r2, test_median_rel_error)
                VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?))")
      .bind_all(run_id, m.name, m.form, m.intercept, m.terms_json, m.floor_ms, m.train_r2, m.test_r2, m.test_median_rel_error)
      .run();
}

std::vector<StoredFrame> load_frames(const Database& db, const std::string& run_uuid, const std::string& role) {
  Statement s = db.prepare(R"(
    SELECT f.frame_id, f.seq, f.median_ms, f.mad_ms, f.samples, f.feature_us, f.tf_us, f.probe_rays, f.probe_brick_steps,
           c.params, f.min_ms
    FROM frame f JOIN run r USING (run_id) JOIN configuration c USING (configuration_id)
    WHERE r.uuid = ? AND f.role = ? ORDER BY f.seq)");
  s.bind_all(run_uuid, role);
  Statement feature = db.prepare("SELECT name, value FROM frame_feature WHERE frame_id = ?");
  std::vector<StoredFrame> out;
  while (s.step()) {
    StoredFrame f;
    f.seq = s.int64(1);
    f.median_ms = s.real(2);
    f.mad_ms = s.real(3);
    f.samples_json = s.text(4);
    f.feature_us = s.real(5);
    f.tf_us = s.real(6);
    f.probe_rays = s.int64(7);
    f.probe_brick_steps = s.int64(8);
    f.params_json = s.text(9);
    f.min_ms = s.real(10);
    feature.reset();
    feature.bind_all(s.int64(0));
    while (feature.step()) f.features.emplace_back(feature.text(0), feature.real(1));
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace volperf::store
