// Interaction sequences, and frames with their features in a real SQLite database (migration 0008),
// measured with real kernels and refitted from what was stored.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "collect/records.hpp"
#include "frame/frame_store.hpp"
#include "frame/study.hpp"
#include "render_support.hpp"
#include "store/records.hpp"
#include "store/volumes.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/stats.hpp"

using namespace volperf;
using namespace volperf::frame;

TEST_CASE("frame sequences: deterministic per seed, random jumps, realistic small steps with switches", "[frame]") {
  scene::RenderConfig base;
  base.width = base.height = 64;
  const auto a = make_sequence(base, {.kind = SequenceKind::Random, .frames = 70, .seed = 3});
  const auto b = make_sequence(base, {.kind = SequenceKind::Random, .frames = 70, .seed = 3});
  const auto other = make_sequence(base, {.kind = SequenceKind::Random, .frames = 70, .seed = 4});
  REQUIRE(a.size() == 70);
  CHECK(a == b);
  CHECK_FALSE(a == other);
  std::set<std::string> tfs;
  for (const auto& c : a) {
    CHECK(c.width == 64);
    CHECK(c.rotate_x_deg >= 0);
    CHECK(c.rotate_x_deg < 360);
    CHECK(c.rotate_y_deg < 360);
    CHECK(c.distance >= 1.6);
    CHECK(c.distance <= 4.0);
    CHECK_NOTHROW(scene::validate(c));
    tfs.insert(c.tf.to_json().dump());
  }
  CHECK(tfs.size() > 40);  // a new transfer function nearly every frame

  const auto r = make_sequence(base, {.kind = SequenceKind::Realistic, .frames = 144, .seed = 3});
  REQUIRE(r.size() == 144);
  int switches = 0;
  std::set<std::string> loaded;
  for (std::size_t i = 1; i < r.size(); ++i) {
    double dy = std::abs(r[i].rotate_y_deg - r[i - 1].rotate_y_deg);
    dy = std::min(dy, 360 - dy);
    CHECK(dy <= 4.0 + 1e-9);
    CHECK(std::abs(r[i].distance - r[i - 1].distance) <= 0.02 + 1e-12);
    switches += !(r[i].tf == r[i - 1].tf);
    loaded.insert(r[i].tf.to_json().dump());
  }
  CHECK(switches >= 4);  // every 15-35 frames
  CHECK(switches <= 10);
  CHECK(loaded.size() <= 4);
}

TEST_CASE("frame store: measured frames and features are stored, loaded back and refit to the same model", "[frame]") {
  test::TempDir dir;
  auto& session = test::render_session();
  const auto vol = volume::generate("phantom", {48, 48, 48}, 7);
  render::Renderer renderer(session, vol);
  StudyOptions o;
  o.base.width = o.base.height = 32;
  o.train_frames = 12;
  o.test_frames = 6;
  o.test_kind = SequenceKind::Realistic;
  o.measure = {.warmup = 0, .repeats = 2};
  o.terms = {parse_term("log(est_samples_ert)"), parse_term("footprint")};
  o.forms = {Form::Log};
  const StudyResult r = run_study(renderer, o);
  REQUIRE(r.train.size() == 12);
  REQUIRE(r.test.size() == 6);
  for (const auto& f : r.train) {
    CHECK(f.median_ms > 0);
    CHECK(f.ms == f.median_ms);
    CHECK(f.min_ms <= f.median_ms);
    CHECK(f.kernel_ms.size() == 2);
    CHECK(f.work.rays == std::uint64_t(default_probe_resolution) * default_probe_resolution);
  }

  const std::string path = dir.file("frames.sqlite");
  std::string uuid;
  {
    auto db = store::Database::open(path);
    store::RunStart start;
    start.kind = "frame";
    start.device_id = collect::upsert_device(db, session.info());
    const auto run = store::begin_run(db, start);
    uuid = run.uuid;
    const auto volume_id = collect::upsert_volume(db, vol, volume::compute_stats(vol));
    store_frames(db, run.run_id, volume_id, {"train", SequenceKind::Random, 1}, r.train, r.train_predictions);
    store_frames(db, run.run_id, volume_id, {"test", SequenceKind::Realistic, 2}, r.test, r.test_predictions);
    store_model(db, run.run_id, r.model, r.test_scores.r2, r.test_scores.median_rel_error);
    ModelSpec nn{"nonnegative", Form::NonNegative, {parse_term("est_samples_ert"), parse_term("footprint")}, true};
    store_model(db, run.run_id, FramePredictor::fit(nn, r.train), NAN, NAN);
    ModelSpec linear{"linear", Form::Linear, {parse_term("footprint")}, false};
    store_model(db, run.run_id, FramePredictor::fit(linear, r.train), NAN, NAN);
    store::finish_run(db, run.run_id, "complete");
    CHECK(db.scalar_int("SELECT count(*) FROM frame") == 18);
    CHECK(db.scalar_int("SELECT count(*) FROM frame_feature") == 18 * feature_count);
    CHECK(db.scalar_int("SELECT count(*) FROM frame WHERE role = 'test' AND predicted_ms > 0") == 6);
    CHECK(db.scalar_int("SELECT count(*) FROM frame_model") == 3);
    CHECK(db.scalar_int("SELECT count(*) FROM frame_model WHERE form = 'nonnegative' AND floor_ms > 0") == 1);
    CHECK(db.scalar_int("SELECT count(*) FROM frame_model WHERE form = 'linear' AND floor_ms IS NULL") == 1);
    CHECK(db.scalar_int("SELECT count(*) FROM run WHERE kind = 'frame' AND status = 'complete'") == 1);
    CHECK(store::check(db).problems.empty());
  }
  auto db = store::Database::open(path, {.create = false, .read_only = true});
  const auto train = load_frames(db, uuid, "train");
  const auto test = load_frames(db, uuid, "test");
  REQUIRE(train.size() == 12);
  REQUIRE(test.size() == 6);
  for (std::size_t i = 0; i < train.size(); ++i) {
    CHECK(train[i].features == r.train[i].features);
    CHECK(train[i].median_ms == r.train[i].median_ms);
    CHECK(train[i].min_ms == r.train[i].min_ms);
    CHECK(train[i].ms == r.train[i].ms);
    CHECK(train[i].kernel_ms == r.train[i].kernel_ms);
    CHECK(train[i].config == r.train[i].config);
  }
  const FramePredictor refit = FramePredictor::fit(r.model.spec(), train);
  CHECK(refit.fit_result().coefficients.isApprox(r.model.fit_result().coefficients, 1e-12));
  CHECK(refit.floor_ms() == r.model.floor_ms());
}
