// The dataset layer reads our own collected averages and imported timings from a real database.
#include <catch2/catch.hpp>

#include "model/dataset.hpp"
#include "store/database.hpp"
#include "store/external.hpp"
#include "support.hpp"

using namespace volperf;

TEST_CASE("dataset: collected volume averages with measured bandwidth beside imported timings", "[model]") {
  test::TempDir dir;
  auto db = store::Database::open(dir.file("v.sqlite"));
  db.exec(R"(
    INSERT INTO device (device_id, fingerprint, fingerprint_rule, origin, vendor, name, device_type,
                        stream_processors, max_clock_mhz, first_seen)
      VALUES (1, 'khr:abc', 'khr_uuid', 'opencl', 'NVIDIA Corporation', 'Test GPU', 'gpu', 2560, 1733, 'now');
    INSERT INTO run (run_id, uuid, kind, device_id, host, tool_version, started_at, status)
      VALUES (1, 'r1', 'collect', 1, 'h', 'v', 'now', 'complete'),
             (2, 'r2', 'collect', 1, 'h', 'v', 'now', 'complete'),
             (3, 'r3', 'render', 1, 'h', 'v', 'now', 'complete');
    INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, value)
      VALUES (1, 1, 'bandwidth_copy', 16, 'GB/s', 'ok', 240.5), (1, 1, 'bandwidth_read', 16, 'GB/s', 'ok', 250.0),
             (1, 1, 'bandwidth_read', 1, 'GB/s', 'failed', NULL), (1, 1, 'fp32_mad', 16, 'GFLOPS', 'ok', 8000);
    INSERT INTO volume (volume_id, content_hash, name, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
                        fill_fraction, added_at)
      VALUES (1, 'h1', 'bonsai', 'qvis', 256, 256, 256, 8, 'uint8', 16777216, 0.4, 'now');
    INSERT INTO configuration (configuration_id, config_hash, params) VALUES (1, 'c1', '{}'), (2, 'c2', '{}');
    INSERT INTO config_result (run_id, volume_id, configuration_id, seq, status, n, median_ms, finished_at)
      VALUES (1, 1, 1, 0, 'ok', 5, 10.0, 'now'), (1, 1, 2, 1, 'ok', 5, 20.0, 'now'),
             (1, 1, 1, 2, 'failed', 0, NULL, 'now'),
             (2, 1, 1, 0, 'ok', 5, 30.0, 'now'),
             (3, 1, 1, 0, 'ok', 5, 999.0, 'now');
  )");
  store::ExternalData ext;
  ext.source = "paper";
  ext.devices.push_back({"x1", "AMD", "Ext GPU", "gpu", "GCN", 2816, 1000, 320.0, 5632.0, std::nullopt, std::nullopt});
  ext.timings.push_back({"x1", "app/kern/small", 4.0, 4096});
  store::write_external(db, ext, false);

  const auto all = model::load_dataset(db);
  REQUIRE(all.devices.size() == 2);
  REQUIRE(all.workloads.size() == 2);
  REQUIRE(all.rows.size() == 2);
  const int bonsai = all.find_workload("bonsai", "collected");
  REQUIRE(bonsai >= 0);
  const auto& w = all.workloads[std::size_t(bonsai)];
  CHECK(w.bytes == 16777216);
  CHECK(w.voxels == 256.0 * 256 * 256);
  CHECK(w.fill == 0.4);
  CHECK(w.family == "volume");
  for (const auto& o : all.rows)
    if (o.workload == bonsai) CHECK(o.time_ms == Approx((15.0 + 30.0) / 2));  // runs averaged; failed and render runs not
  const auto& ours = all.devices[std::size_t(all.rows[0].workload == bonsai ? all.rows[0].device : all.rows[1].device)];
  CHECK(ours.vendor == "NVIDIA");
  CHECK(ours.measured_bandwidth_gbs == 250.0);  // the best successful bandwidth benchmark
  CHECK(std::isnan(ours.vendor_bandwidth_gbs));
  const int imported = all.find_workload("app/kern/small", "paper");
  REQUIRE(imported >= 0);
  CHECK(all.workloads[std::size_t(imported)].family == "app/kern");
  CHECK(all.workloads[std::size_t(imported)].bytes == 4096);

  CHECK(model::load_dataset(db, {.source = "collected", .device_type = std::nullopt, .image_pixels = std::nullopt}).rows.size() == 1);
  CHECK(model::load_dataset(db, {.source = "paper", .device_type = std::nullopt, .image_pixels = std::nullopt}).rows.size() == 1);
  CHECK(model::load_dataset(db, {.source = std::nullopt, .device_type = "cpu", .image_pixels = std::nullopt}).rows.empty());
}
