#include "store/work.hpp"

#include <cmath>
#include <limits>

#include "core/footprint.hpp"
#include "store/run_pixels.hpp"

namespace volperf::store {

std::map<std::int64_t, VolumeWork> collected_volume_work(const Database& db, std::optional<double> image_pixels,
                                                         double default_pixels) {
  auto s = db.prepare(R"(
    WITH scaled AS (
      SELECT vw.volume_id, vw.rays, vw.samples, vw.bricks_visited, vw.bricks_skipped, vw.working_set_bytes,
             CASE WHEN ?1 IS NULL THEN 1.0 ELSE ?1 / )" + run_image_pixels_sql + R"( END AS f
      FROM volume_work vw JOIN run r USING (run_id)
      WHERE r.kind = 'collect' AND r.status IN ('complete', 'partial'))
    SELECT volume_id, avg(rays * f), avg(samples * f), avg(bricks_visited * f), avg(bricks_skipped * f),
           avg(working_set_bytes)
    FROM scaled GROUP BY volume_id ORDER BY volume_id)");
  s.bind(1, image_pixels);
  s.bind(2, default_pixels);
  std::map<std::int64_t, VolumeWork> out;
  const auto value = [&](int column) {
    const auto v = s.real_or_null(column);
    return v ? *v : std::numeric_limits<double>::quiet_NaN();
  };
  while (s.step()) out[s.int64(0)] = {value(1), value(2), value(3), value(4), value(5)};
  return out;
}

std::vector<CollectedFrames> collected_frame_work(const Database& db) {
  auto s = db.prepare(R"(
    SELECT r.device_id, cr.volume_id, cr.run_id, cr.rays, cr.samples_taken, cr.bricks_visited, cr.working_set_bytes,
           cr.median_ms, v.dim_x, v.dim_y, v.dim_z, v.spacing_x, v.spacing_y, v.spacing_z,
           json_extract(c.params, '$.fov_y_deg'), json_extract(c.params, '$.distance'),
           json_extract(c.params, '$.width'), json_extract(c.params, '$.height'),
           coalesce(json_extract(c.params, '$.downsample'), 1), cr.seq
    FROM config_result cr JOIN run r USING (run_id) JOIN volume v USING (volume_id)
         JOIN configuration c USING (configuration_id)
    WHERE r.kind = 'collect' AND r.status IN ('complete', 'partial') AND r.device_id IS NOT NULL
      AND cr.status = 'ok' AND cr.rays IS NOT NULL AND cr.samples_taken IS NOT NULL
    ORDER BY cr.volume_id, r.device_id, cr.run_id, cr.seq)");
  std::vector<CollectedFrames> out;
  const auto value = [&](int column) {
    const auto v = s.real_or_null(column);
    return v ? *v : std::numeric_limits<double>::quiet_NaN();
  };
  while (s.step()) {
    const std::int64_t device = s.int64(0), volume = s.int64(1), run = s.int64(2);
    if (out.empty() || out.back().run_id != run || out.back().volume_id != volume) out.push_back({device, volume, run, {}});
    const double height = value(17);
    const double vpp = voxels_per_pixel({s.int64(8), s.int64(9), s.int64(10)}, {value(11), value(12), value(13)},
                                        value(14), value(15), std::isfinite(height) ? int(height) : 0, int(value(18)));
    out.back().frames.push_back({value(3), value(4), value(5), value(6), vpp, value(16) * height, value(7),
                                  int(s.int64(19))});
  }
  return out;
}

std::map<std::string, std::map<std::string, int>> collected_layouts(const Database& db) {
  Statement s = db.prepare(R"(
    SELECT d.name, cr.kernel_variant || '/' || cr.volume_path || coalesce('/' || cr.tf_path, ''), count(DISTINCT cr.volume_id)
    FROM config_result cr JOIN run r USING (run_id) JOIN device d ON d.device_id = r.device_id
    WHERE r.kind = 'collect' AND cr.status = 'ok' AND cr.kernel_variant IS NOT NULL AND cr.volume_path IS NOT NULL
    GROUP BY d.device_id, 2 ORDER BY d.name, 2)");
  std::map<std::string, std::map<std::string, int>> out;
  while (s.step()) out[s.text(0)][s.text(1)] = int(s.int64(2));
  return out;
}

}  // namespace volperf::store
