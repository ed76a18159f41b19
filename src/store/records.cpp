#include "store/records.hpp"

#include "build_info.hpp"
#include "core/util.hpp"

namespace volperf::store {

std::int64_t upsert_device(const Database& db, const DeviceRecord& d) {
  Statement s = db.prepare(R"(
    INSERT INTO device (fingerprint, fingerprint_rule, origin, vendor, name, device_type, compute_units,
                        stream_processors, stream_processor_rule, max_clock_mhz, global_mem_bytes,
                        local_mem_bytes, max_alloc_bytes, image_support, first_seen)
    VALUES (?, ?, 'opencl', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)
    ON CONFLICT (fingerprint) DO UPDATE SET
      name = excluded.name, compute_units = excluded.compute_units,
      stream_processors = excluded.stream_processors, stream_processor_rule = excluded.stream_processor_rule,
      max_clock_mhz = excluded.max_clock_mhz, global_mem_bytes = excluded.global_mem_bytes,
      local_mem_bytes = excluded.local_mem_bytes, max_alloc_bytes = excluded.max_alloc_bytes,
      image_support = excluded.image_support
    RETURNING device_id)");
  s.bind_all(d.fingerprint, d.fingerprint_rule, d.vendor, d.name, d.device_type, d.compute_units,
             d.stream_processors, d.stream_processor_rule, d.max_clock_mhz, d.global_mem_bytes, d.local_mem_bytes,
             d.max_alloc_bytes, std::int64_t(d.image_support ? 1 : 0), util::utc_now_iso8601());
  s.step();
  return s.int64(0);
}

RunRow begin_run(const Database& db, const RunStart& r) {
  RunRow row{0, util::new_uuid()};
  Statement s = db.prepare(R"(
    INSERT INTO run (uuid, kind, device_id, host, os, tool_version, git_revision, kernel_hash, build_options,
                     platform, driver_version, seed, parameters, started_at, status)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'running'))");
  s.bind_all(row.uuid, r.kind, r.device_id, util::host_name(), util::os_description(), build::version,
             build::git_revision, r.kernel_hash, r.build_options, r.platform, r.driver_version,
             r.seed, r.parameters.dump(), util::utc_now_iso8601());
  s.run();
  row.run_id = db.last_insert_id();
  return row;
}

void finish_run(const Database& db, std::int64_t run_id, const std::string& status,
                const std::optional<std::string>& reason) {
  db.prepare("UPDATE run SET status = ?, status_reason = ?, finished_at = ? WHERE run_id = ?")
      .bind_all(status, reason, util::utc_now_iso8601(), run_id)
      .run();
}

}  // namespace volperf::store
