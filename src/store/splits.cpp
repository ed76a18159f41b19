#include "store/splits.hpp"

#include "core/error.hpp"

namespace volperf::store {

void insert_split_result(const Database& db, const SplitResult& s) {
  auto find = db.prepare("SELECT result_id FROM config_result WHERE run_id = ? AND volume_id = ? AND seq = ?");
  find.bind(1, s.run_id);
  find.bind(2, s.volume_id);
  find.bind(3, std::int64_t(s.seq));
  if (!find.step())
    throw Error(ErrorKind::Runtime, "split of configuration " + std::to_string(s.seq) + " has no stored result");
  const std::int64_t result_id = find.int64(0);
  auto ins = db.prepare(R"(INSERT INTO split_result (result_id, parts, ghost_margin, n, composite_ms, slowest_part,
                                                     slowest_ms, mean_part_ms, frame_ms, image_rmse)
                           VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
  ins.bind(1, result_id);
  ins.bind(2, std::int64_t(s.parts));
  ins.bind(3, std::int64_t(s.ghost_margin));
  ins.bind(4, s.n);
  ins.bind(5, s.composite_ms);
  ins.bind(6, std::int64_t(s.slowest_part));
  ins.bind(7, s.slowest_ms);
  ins.bind(8, s.mean_part_ms);
  ins.bind(9, s.frame_ms);
  ins.bind(10, s.image_rmse);
  ins.run();
  const std::int64_t split_id = db.last_insert_id();
  for (const SplitPartRow& p : s.part) {
    auto row = db.prepare(R"(INSERT INTO split_part (split_id, part, lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, voxels, bytes,
                                                     kernel_ms, rays, samples, bricks_visited, working_set_bytes)
                             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
    int at = 1;
    row.bind(at++, split_id);
    row.bind(at++, std::int64_t(p.part));
    for (auto v : p.lo) row.bind(at++, v);
    for (auto v : p.hi) row.bind(at++, v);
    row.bind(at++, p.voxels);
    row.bind(at++, p.bytes);
    row.bind(at++, p.kernel_ms);
    row.bind(at++, p.rays);
    row.bind(at++, p.samples);
    row.bind(at++, p.bricks_visited);
    row.bind(at++, p.working_set_bytes);
    row.run();
  }
}

std::vector<SplitResult> split_results(const Database& db) {
  auto s = db.prepare(R"(
    SELECT sr.split_id, cr.run_id, cr.volume_id, cr.seq, r.uuid, v.content_hash, c.config_hash, sr.parts,
           sr.ghost_margin, sr.n, sr.composite_ms, sr.slowest_part, sr.slowest_ms, sr.mean_part_ms, sr.frame_ms,
           sr.image_rmse, cr.median_ms, coalesce(d.fingerprint, ''), v.name
    FROM split_result sr JOIN config_result cr USING (result_id) JOIN run r ON r.run_id = cr.run_id
         LEFT JOIN device d ON d.device_id = r.device_id
         JOIN volume v ON v.volume_id = cr.volume_id JOIN configuration c ON c.configuration_id = cr.configuration_id
    ORDER BY cr.run_id, cr.volume_id, cr.seq, sr.parts)");
  std::vector<SplitResult> out;
  std::vector<std::int64_t> ids;
  while (s.step()) {
    SplitResult r;
    ids.push_back(s.int64(0));
    r.run_id = s.int64(1);
    r.volume_id = s.int64(2);
    r.seq = int(s.int64(3));
    r.run_uuid = s.text(4);
    r.volume_hash = s.text(5);
    r.config_hash = s.text(6);
    r.parts = int(s.int64(7));
    r.ghost_margin = int(s.int64(8));
    r.n = s.int64(9);
    r.composite_ms = s.real(10);
    r.slowest_part = int(s.int64(11));
    r.slowest_ms = s.real(12);
    r.mean_part_ms = s.real(13);
    r.frame_ms = s.real(14);
    r.image_rmse = s.real_or_null(15);
    r.unsplit_ms = s.real_or_null(16);
    r.device_fingerprint = s.text(17);
    r.volume_name = s.text(18);
    out.push_back(std::move(r));
  }
  auto p = db.prepare(R"(SELECT part, lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, voxels, bytes, kernel_ms, rays, samples,
                                bricks_visited, working_set_bytes FROM split_part WHERE split_id = ? ORDER BY part)");
  for (std::size_t i = 0; i < out.size(); ++i) {
    p.reset();
    p.bind(1, ids[i]);
    while (p.step()) {
      SplitPartRow row;
      row.part = int(p.int64(0));
      for (int a = 0; a < 3; ++a) row.lo[std::size_t(a)] = p.int64(1 + a), row.hi[std::size_t(a)] = p.int64(4 + a);
      row.voxels = p.int64(7);
      row.bytes = p.int64(8);
      row.kernel_ms = p.real(9);
      row.rays = p.real_or_null(10);
      row.samples = p.real_or_null(11);
      row.bricks_visited = p.real_or_null(12);
      row.working_set_bytes = p.real_or_null(13);
      out[i].part.push_back(row);
    }
  }
  return out;
}

}  // namespace volperf::store
