#include "store/work.hpp"

#include <limits>

namespace volperf::store {

std::map<std::int64_t, VolumeWork> collected_volume_work(const Database& db, std::optional<double> image_pixels,
                                                         double default_pixels) {
  auto s = db.prepare(R"(
    WITH scaled AS (
      SELECT vw.volume_id, vw.rays, vw.samples, vw.bricks_visited, vw.bricks_skipped, vw.working_set_bytes,
             CASE WHEN ?1 IS NULL THEN 1.0
                  ELSE ?1 / coalesce(json_extract(r.parameters, '$.image[0]') * json_extract(r.parameters, '$.image[1]'),
                                     ?2) END AS f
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

}  // namespace volperf::store
