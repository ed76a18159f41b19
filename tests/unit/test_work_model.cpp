// The work-based unseen-volume model (work-rates) and the counted work it is fitted on: stored per
// configuration by schema 9, read per volume by the dataset, missing (NaN) in databases collected before.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/footprint.hpp"
#include "model/dataset.hpp"
#include "model/features.hpp"
#include "model/model.hpp"
#include "model/validate.hpp"
#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;

namespace {

// One device, volumes whose time is exactly launch + per-ray x rays + per-sample x samples.
model::Dataset linear_work_data() {
  model::Dataset d;
  model::Device dev;
  dev.key = "dev";
  dev.name = "device";
  d.devices.push_back(dev);
  const double rays[] = {2e5, 1.5e5, 2.4e5, 0.9e5, 1.2e5, 2.2e5};
  const double samples[] = {1e7, 3e6, 2.5e7, 8e5, 1.4e7, 6e6};
  for (int i = 0; i < 6; ++i) {
    model::Workload w;
    w.name = "v" + std::to_string(i);
    w.family = "volume";
    w.source = "collected";
    w.bytes = 1e6 * (i + 1);
    w.rays = rays[i];
    w.samples = samples[i];
    w.working_set = 2e5 * (i + 1);
    d.workloads.push_back(w);
    d.rows.push_back({0, i, 0.3 + 2e-6 * rays[i] + 1.5e-7 * samples[i]});
  }
  return d;
}

std::vector<std::size_t> rows_without(const model::Dataset& d, int workload) {
  std::vector<std::size_t> out;
  for (std::size_t r = 0; r < d.rows.size(); ++r)
    if (d.rows[r].workload != workload) out.push_back(r);
  return out;
}

}  // namespace

TEST_CASE("work-rates: exact work-linear times are predicted for every held-out volume", "[work]") {
  const auto data = linear_work_data();
  const auto v = model::cross_validate("work-rates", data, model::Scheme::UnseenVolume);
  REQUIRE(v.summary.applicable);
  CHECK(v.summary.predicted == data.rows.size());
  CHECK(v.summary.median_rel_error < 1e-6);
  for (const auto& f : v.folds) CHECK(f.kept.front() == "launch");
  CHECK_FALSE(model::make_model("work-rates")->handles(model::Scheme::UnseenGpu));
}

TEST_CASE("work-rates: a refit without a volume never sees that volume's work", "[work]") {
  const auto data = linear_work_data();
  for (int held = 0; held < int(data.workloads.size()); ++held) {
    auto changed = data;  // the held-out volume's work and time, wildly different
    changed.workloads[std::size_t(held)].samples *= 1000;
    changed.workloads[std::size_t(held)].rays *= 50;
    changed.workloads[std::size_t(held)].working_set *= 1e4;
    changed.rows[std::size_t(held)].time_ms *= 300;
    const auto train = rows_without(data, held);
    auto a = model::make_model("work-rates"), b = model::make_model("work-rates");
    a->fit(data, train, {model::Scheme::UnseenVolume});
    b->fit(changed, train, {model::Scheme::UnseenVolume});
    CHECK(a->kept_features() == b->kept_features());
    for (std::size_t w = 0; w < data.workloads.size(); ++w)
      CHECK(a->predict_ms(data.devices[0], data.workloads[w]) == b->predict_ms(data.devices[0], data.workloads[w]));
  }
}

TEST_CASE("work-rates: rates are non-negative, so no time is negative, and missing work gives no prediction", "[work]") {
  auto data = linear_work_data();
  // Times that fall with the samples: an unconstrained fit would give a negative per-sample cost.
  for (std::size_t r = 0; r < data.rows.size(); ++r) data.rows[r].time_ms = 5.0 - 1e-7 * data.workloads[r].samples;
  auto m = model::make_model("work-rates");
  std::vector<std::size_t> all(data.rows.size());
  for (std::size_t r = 0; r < all.size(); ++r) all[r] = r;
  m->fit(data, all, {model::Scheme::UnseenVolume});
  model::Workload huge = data.workloads[0];
  huge.samples = 1e12;
  huge.rays = 0;
  CHECK(m->predict_ms(data.devices[0], huge) >= 0);
  model::Workload none = data.workloads[0];
  none.samples = model::missing;
  CHECK(std::isnan(m->predict_ms(data.devices[0], none)));
  CHECK(std::isnan(model::numeric_feature("log_samples", data.devices[0], none)));
  CHECK(model::numeric_feature("log_working_set", data.devices[0], data.workloads[0]) == Approx(std::log(2e5)));
}

TEST_CASE("work: counted work is stored per configuration and read per volume, an old database keeps its rows", "[work]") {
  test::TempDir dir;
  const std::string path = dir.file("old.sqlite");
  {
    auto db = store::Database::open(path);
    test::insert_collection(db, {{"pocl-cpu", "AuthenticAMD", "cpu"}}, {{"a"}, {"b", "", 128, 128, 128}},
                            [](std::size_t, std::size_t v) { return v == 0 ? 10.0 : 30.0; });
    // What a database written before schema 9 looks like: no work (or later, schema 12's and 14's path) columns, no
    // view, no split tables (schema 13), no pass cache (schema 15), version 8.
    for (const char* table : {"file_pass", "brick_summary", "work_estimate"}) db.exec(std::string("DROP TABLE ") + table);
    db.exec("DROP TABLE split_part");
    db.exec("DROP TABLE split_result");
    db.exec("DROP VIEW volume_work");
    for (const char* column : {"rays", "bricks_visited", "working_set_bytes", "kernel_variant", "volume_path", "tf_path"})
      db.exec(std::string("ALTER TABLE config_result DROP COLUMN ") + column);
    db.exec("PRAGMA user_version = 8");
  }
  auto db = store::Database::open(path);  // migrates to the latest version
  CHECK(db.schema_version() == store::latest_schema_version());
  CHECK(db.scalar_int("SELECT count(*) FROM config_result") == 4);
  CHECK(db.scalar_int("SELECT count(*) FROM config_result WHERE rays IS NULL AND working_set_bytes IS NULL") == 4);
  CHECK(db.scalar_int("SELECT count(*) FROM config_result WHERE tf_path IS NULL AND volume_path IS NULL") == 4);
  auto old = model::load_dataset(db);
  REQUIRE(old.workloads.size() == 2);
  CHECK(std::isnan(old.workloads[0].samples));
  CHECK(std::isnan(old.workloads[0].rays));
  CHECK(old.rows.size() == 2);

  // Counters as the collector stores them: the volume's work is the mean over its configurations.
  db.exec("UPDATE config_result SET rays = 1000 + seq * 200, samples_taken = 50000 * (seq + 1), "
          "bricks_visited = 10, bricks_skipped = 2, working_set_bytes = 4096 * (seq + 1)");
  const auto counted = model::load_dataset(db);
  for (const auto& w : counted.workloads) {
    CHECK(w.rays == Approx(1100));
    CHECK(w.samples == Approx(75000));
    CHECK(w.working_set == Approx(6144));
  }
  // Scaled to another image size like the times (the working set is not).
  const auto quarter = model::load_dataset(db, {.source = std::nullopt, .device_type = std::nullopt, .image_pixels = 256.0 * 256});
  CHECK(quarter.workloads[0].samples == Approx(75000 / 4.0));
  CHECK(quarter.workloads[0].working_set == Approx(6144));

  // Each row also carries its configurations (what work-rates fits per frame), with the sampling density
  // of the configuration's camera over the volume's grid.
  db.exec("UPDATE configuration SET params = json_object('fov_y_deg', 90, 'distance', 2.0, 'width', 64, 'height', 64)");
  const auto framed = model::load_dataset(db);
  REQUIRE(framed.rows.size() == 2);
  for (const auto& o : framed.rows) {
    REQUIRE(o.frames.size() == 2);
    CHECK(o.frames[0].rays == Approx(1000));
    CHECK(o.frames[1].samples == Approx(100000));
    CHECK(o.frames[1].pixels == Approx(4096));
    CHECK((o.frames[0].ms + o.frames[1].ms) / 2 == Approx(o.time_ms));
    auto dims = db.prepare("SELECT dim_x, dim_y, dim_z FROM volume WHERE name = ?");
    dims.bind(1, framed.workloads[std::size_t(o.workload)].name);
    REQUIRE(dims.step());
    CHECK(o.frames[0].voxels_per_pixel == Approx(voxels_per_pixel({dims.int64(0), dims.int64(1), dims.int64(2)}, {1, 1, 1}, 90, 2, 64)));
  }
  for (const auto& w : framed.workloads) {
    CHECK(w.frames.size() == 2);
    CHECK(std::isnan(w.frames[0].ms));
  }
}
