#pragma once
// Helpers for the [plan] tests: databases holding plausible collected ray-caster results, written with the
// same tables and columns 'volperf collect' fills (run with its image parameters, device_measurement,
// volume, configuration, config_result), so the planner reads them through its real queries.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "store/database.hpp"
#include "support.hpp"

namespace volperf::test {

struct FakeDevice {
  std::string name, vendor = "NVIDIA Corporation", type = "gpu";
  double measured_bandwidth_gbs = 0;  // 0: no bandwidth benchmark stored
  int stream_processors = 0, clock_mhz = 0;
  double global_mem_bytes = 8e9;
};

struct FakeVolume {
  std::string name, content_hash;
  int x = 64, y = 64, z = 64, bits = 8;
  double fill = 0.1;
  double file_bytes() const { return double(x) * y * z * bits / 8; }
};

// One complete collect run per device at width x height; each (device, volume) gets two configurations
// whose medians are 0.9 and 1.1 times ms(device, volume), so the view's mean is exactly ms(...).
inline void insert_collection(const store::Database& db, const std::vector<FakeDevice>& devices,
                              const std::vector<FakeVolume>& volumes,
                              const std::function<double(std::size_t device, std::size_t volume)>& ms, int width = 512,
                              int height = 512) {
  db.exec("INSERT OR IGNORE INTO configuration (configuration_id, config_hash, params) VALUES (1, 'c1', '{}'), (2, 'c2', '{}')");
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    const auto& vol = volumes[v];
    db.prepare("INSERT INTO volume (content_hash, name, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes, "
               "fill_fraction, added_at) VALUES (?, ?, 'nrrd', ?, ?, ?, ?, ?, ?, ?, 'now')")
        .bind_all(vol.content_hash.empty() ? "hash-" + vol.name : vol.content_hash, vol.name, vol.x, vol.y, vol.z, vol.bits,
                  vol.bits == 8 ? "uint8" : vol.bits == 16 ? "uint16" : "float", std::int64_t(vol.file_bytes()), vol.fill)
        .run();
  }
  for (std::size_t d = 0; d < devices.size(); ++d) {
    const auto& dev = devices[d];
    db.prepare("INSERT INTO device (fingerprint, fingerprint_rule, origin, vendor, name, device_type, stream_processors, "
               "max_clock_mhz, global_mem_bytes, max_alloc_bytes, first_seen) "
               "VALUES (?, 'attributes', 'opencl', ?, ?, ?, ?, ?, ?, ?, '2026-12-01T00:00:00Z')")
        .bind_all("fp-" + dev.name, dev.vendor, dev.name, dev.type, dev.stream_processors ? std::optional<int>(dev.stream_processors) : std::nullopt,
                  dev.clock_mhz ? std::optional<int>(dev.clock_mhz) : std::nullopt, std::int64_t(dev.global_mem_bytes),
                  std::int64_t(dev.global_mem_bytes / 4))
        .run();
    const std::int64_t device_id = db.last_insert_id();
    const std::string params = "{\"image\":[" + std::to_string(width) + "," + std::to_string(height) + "]}";
    db.prepare("INSERT INTO run (uuid, kind, device_id, host, tool_version, git_revision, parameters, started_at, "
               "finished_at, status) VALUES (?, 'collect', ?, 'testhost', '0.1.0', 'test', ?, ?, ?, 'complete')")
        .bind_all("run-" + dev.name, device_id, params, "2026-12-0" + std::to_string(1 + d % 9) + "T10:00:00Z",
                  "2026-12-0" + std::to_string(1 + d % 9) + "T11:00:00Z")
        .run();
    const std::int64_t run_id = db.last_insert_id();
    if (dev.measured_bandwidth_gbs > 0)
      db.prepare("INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, value) "
                 "VALUES (?, ?, 'bandwidth_triad', 16, 'GB/s', 'ok', ?)")
          .bind_all(run_id, device_id, dev.measured_bandwidth_gbs)
          .run();
    for (std::size_t v = 0; v < volumes.size(); ++v) {
      const double t = ms(d, v);
      if (!(t > 0)) continue;
      const std::int64_t volume_id = db.scalar_int(
          "SELECT volume_id FROM volume WHERE name = '" + volumes[v].name + "'");
      for (int seq : {0, 1})
        db.prepare("INSERT INTO config_result (run_id, volume_id, configuration_id, seq, status, n, median_ms, finished_at) "
                   "VALUES (?, ?, ?, ?, 'ok', 5, ?, 'now')")
            .bind_all(run_id, volume_id, seq + 1, seq, t * (seq == 0 ? 0.9 : 1.1))
            .run();
    }
  }
}

// A catalog CSV with the embedded catalog's columns; each entry: vendor, name, bandwidth, VRAM, price (0: none).
struct CatalogEntry {
  std::string vendor, name;
  double bandwidth_gbs, vram_gb, price_usd;
  int stream_processors = 4096, clock_mhz = 2000;
};

inline std::string catalog_csv(const std::vector<CatalogEntry>& entries) {
  std::string s = "vendor,name,architecture,segment,stream_processors,boost_clock_mhz,bandwidth_gbs,fp32_gflops,vram_gb,"
                  "price_usd,release_date,spec_source,price_source,flags,notes\n";
  for (const auto& e : entries) {
    const double flops = 2.0 * e.stream_processors * e.clock_mhz / 1000;
    s += e.vendor + "," + e.name + ",Test Arch,desktop," + std::to_string(e.stream_processors) + "," +
         std::to_string(e.clock_mhz) + "," + std::to_string(e.bandwidth_gbs) + "," + std::to_string(flops) + "," +
         std::to_string(e.vram_gb) + "," + (e.price_usd > 0 ? std::to_string(e.price_usd) : "") +
         ",2024-01-01,test," + (e.price_usd > 0 ? "test" : "") + ",,\n";
  }
  return s;
}

// The fixture most [plan] CLI tests share: a CPU (PoCL, device 0) and a GPU collected at 256x256 over
// `volumes` with times ms(device, volume), and a catalog of two GPUs (Test A: 300 GB/s, 8 GB, USD 300;
// Test B: 600 GB/s, 16 GB, USD 500).
struct CpuGpuCollection {
  TempDir dir;
  std::string db, catalog = dir.file("catalog.csv");
  CpuGpuCollection(const std::vector<FakeVolume>& volumes,
                   const std::function<double(std::size_t device, std::size_t volume)>& ms,
                   const std::string& db_name = "v.sqlite")
      : db(dir.file(db_name)) {
    auto d = store::Database::open(db);
    insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}, {"gpu-a", "NVIDIA Corporation", "gpu", 300.0}},
                      volumes, ms, 256, 256);
    write_file(catalog, catalog_csv({{"NVIDIA", "Test A", 300, 8, 300}, {"AMD", "Test B", 600, 16, 500}}));
  }
};

// Four GPUs and a CPU on three volumes (time = work x device factor): the report and workload tests' collection
// (with one_device, the CPU alone).
inline std::string four_gpu_collection(const TempDir& dir, bool one_device = false) {
  const std::string path = dir.file("v.sqlite");
  auto db = store::Database::open(path);
  std::vector<FakeDevice> devices = {{"pocl-cpu", "AuthenticAMD", "cpu", 30, 32, 3000, 24e9}};
  if (!one_device)
    for (const auto& [name, bw] : std::vector<std::pair<std::string, double>>{
             {"NVIDIA GeForce RTX 2080", 380}, {"NVIDIA GeForce RTX 3070", 390}, {"NVIDIA GeForce RTX 3080", 640},
             {"NVIDIA GeForce RTX 4090", 860}})
      devices.push_back({name, "NVIDIA Corporation", "gpu", bw, 4096, 1800});
  const std::vector<FakeVolume> volumes = {{"fuel", "", 64, 64, 64}, {"hydrogen_atom", "", 128, 128, 128},
                                                 {"engine", "", 256, 256, 128}};
  const double work[] = {1.0, 2.2, 4.1};
  insert_collection(db, devices, volumes, [&](std::size_t d, std::size_t v) {
    return work[v] * (d == 0 ? 40.0 : 2000.0 / devices[d].measured_bandwidth_gbs);
  });
  return path;
}

// The published AIWC timings (db/external/aiwc) imported into `db`, as scripts/setup imports them.
inline void import_aiwc(const std::string& db) {
  const std::string src = std::string(VOLPERF_SOURCE_DIR) + "/db/external/aiwc/";
  REQUIRE(run_volperf("--db " + db + " import --format aiwc --devices " + src + "aiwc-devices.csv --timings " + src +
                      "aiwc-kernel-times.csv")
              .exit_code == 0);
}

}  // namespace volperf::test
