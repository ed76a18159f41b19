#include "collect/records.hpp"

#include <nlohmann/json.hpp>

namespace volperf::collect {

store::DeviceRecord device_record(const device::DeviceInfo& d) {
  store::DeviceRecord r;
  r.fingerprint = d.fingerprint;
  r.fingerprint_rule = d.fingerprint_rule;
  r.vendor = d.vendor;
  r.name = d.name;
  r.device_type = device::to_string(d.type);
  r.compute_units = d.compute_units;
  if (d.cores.stream_processors) r.stream_processors = d.cores.stream_processors;
  r.stream_processor_rule = d.cores.rule;
  r.max_clock_mhz = d.max_clock_mhz;
  r.global_mem_bytes = std::int64_t(d.global_mem_bytes);
  r.local_mem_bytes = std::int64_t(d.local_mem_bytes);
  r.max_alloc_bytes = std::int64_t(d.max_alloc_bytes);
  r.image_support = d.image_support;
  return r;
}

std::int64_t upsert_device(const store::Database& db, const device::DeviceInfo& info) {
  return store::upsert_device(db, device_record(info));
}

store::VolumeRecord volume_record(const volume::Volume& v, const volume::VolumeStats& s, const std::string& hash) {
  store::VolumeRecord r;
  r.content_hash = hash;
  r.name = v.name;
  r.format = v.format;
  if (!v.source_path.empty()) r.path = v.source_path;
  for (int a = 0; a < 3; ++a) r.dims[a] = v.dims[a];
  r.bits = int(volume::bits_of(v.source_type));
  r.value_type = volume::to_string(v.source_type);
  r.file_bytes = std::int64_t(v.file_bytes);
  r.spacing = v.spacing;
  r.value_min = v.value_min;
  r.value_max = v.value_max;
  r.noise_threshold = s.noise_threshold;
  r.fill_fraction = s.fill_fraction;
  r.brick_size = s.brick_size;
  r.brick_occupancy = s.brick_occupancy;
  r.histogram = s.histogram;
  if (!v.generator_kind.empty())
    r.generator = nlohmann::json{{"kind", v.generator_kind}, {"seed", v.generator_seed}}.dump();
  return r;
}

std::int64_t upsert_volume(const store::Database& db, const volume::Volume& v, const volume::VolumeStats& s) {
  return upsert_volume(db, v, s, volume::content_hash(v));
}

std::int64_t upsert_volume(const store::Database& db, const volume::Volume& v, const volume::VolumeStats& s,
                           const std::string& hash) {
  return store::upsert_volume(db, volume_record(v, s, hash));
}

}  // namespace volperf::collect
