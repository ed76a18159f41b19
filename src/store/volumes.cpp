#include "store/volumes.hpp"

#include <nlohmann/json.hpp>

#include "core/util.hpp"

namespace volperf::store {

std::int64_t upsert_volume(const Database& db, const VolumeRecord& v) {
  // added_at keeps the first time the data was seen; everything else describes the latest add.
  Statement q = db.prepare(R"(
    INSERT INTO volume (content_hash, name, path, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
                        spacing_x, spacing_y, spacing_z, value_min, value_max, noise_threshold, fill_fraction,
                        brick_size, brick_occupancy, histogram, generator, added_at)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)
    ON CONFLICT (content_hash) DO UPDATE SET
      name = excluded.name, path = excluded.path, format = excluded.format, spacing_x = excluded.spacing_x,
      spacing_y = excluded.spacing_y, spacing_z = excluded.spacing_z, value_min = excluded.value_min,
      value_max = excluded.value_max, noise_threshold = excluded.noise_threshold,
      fill_fraction = excluded.fill_fraction, brick_size = excluded.brick_size,
      brick_occupancy = excluded.brick_occupancy, histogram = excluded.histogram,
      generator = coalesce(excluded.generator, volume.generator)
    RETURNING volume_id)");
  q.bind_all(v.content_hash, v.name, v.path, v.format, v.dims[0], v.dims[1], v.dims[2], v.bits, v.value_type,
             v.file_bytes, v.spacing[0], v.spacing[1], v.spacing[2], v.value_min, v.value_max, v.noise_threshold,
             v.fill_fraction, v.brick_size, v.brick_occupancy, nlohmann::json(v.histogram).dump(), v.generator,
             util::utc_now_iso8601());
  q.step();
  return q.int64(0);
}

std::optional<std::int64_t> find_volume(const Database& db, const std::string& hash) {
  Statement q = db.prepare("SELECT volume_id FROM volume WHERE content_hash = ?");
  q.bind_all(hash);
  if (!q.step()) return std::nullopt;
  return q.int64(0);
}

std::optional<std::pair<std::int64_t, std::string>> find_volume_name(const Database& db, const std::string& hash) {
  Statement q = db.prepare("SELECT volume_id, name FROM volume WHERE content_hash = ?");
  q.bind_all(hash);
  if (!q.step()) return std::nullopt;
  return std::pair(q.int64(0), q.text(1));
}

std::vector<VolumeRow> list_volumes(const Database& db) {
  Statement q = db.prepare(R"(
    SELECT volume_id, content_hash, name, format, path, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
           fill_fraction, brick_occupancy, noise_threshold
    FROM volume ORDER BY volume_id)");
  std::vector<VolumeRow> rows;
  while (q.step()) {
    VolumeRow r;
    r.volume_id = q.int64(0);
    r.content_hash = q.text(1);
    r.name = q.text(2);
    r.format = q.text(3);
    r.path = q.text_or_null(4);
    r.dims = {q.int64(5), q.int64(6), q.int64(7)};
    r.bits = int(q.int64(8));
    r.value_type = q.text(9);
    r.file_bytes = q.int64(10);
    r.fill_fraction = q.real_or_null(11);
    r.brick_occupancy = q.real_or_null(12);
    r.noise_threshold = q.real_or_null(13);
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace volperf::store
