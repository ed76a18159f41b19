#include "report/summary.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "build_info.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "model/model.hpp"
#include "plan/catalog.hpp"
#include "plan/measured.hpp"

namespace volperf::report {
namespace {

std::size_t distinct_devices(const model::Dataset& d) {
  std::set<int> s;
  for (const auto& o : d.rows) s.insert(o.device);
  return s.size();
}

std::size_t distinct_workloads(const model::Dataset& d) {
  std::set<int> s;
  for (const auto& o : d.rows) s.insert(o.workload);
  return s.size();
}

}  // namespace

Provenance load_provenance(const store::Database& db) {
  Provenance p;
  auto runs = db.prepare(R"(
    SELECT r.uuid, r.kind, coalesce(d.name, '-'), r.host, r.started_at, coalesce(r.finished_at, ''), r.status,
           r.tool_version, coalesce(r.git_revision, ''),
           coalesce(json_extract(r.parameters, '$.image[0]') || 'x' || json_extract(r.parameters, '$.image[1]'), ''),
           (SELECT count(*) FROM config_result cr WHERE cr.run_id = r.run_id)
    FROM run r LEFT JOIN device d USING (device_id)
    ORDER BY r.started_at, r.run_id)");
  while (runs.step()) {
    Provenance::Run r{runs.text(0), runs.text(1), runs.text(2), runs.text(3), runs.text(4), runs.text(5),
                      runs.text(6), runs.text(7), runs.text(8), runs.text(9), runs.int64(10)};
    if (r.kind == "collect") {
      if (p.first.empty() || r.started_at < p.first) p.first = r.started_at;
      const std::string end = r.finished_at.empty() ? r.started_at : r.finished_at;
      if (end > p.last) p.last = end;
    }
    p.runs.push_back(std::move(r));
  }
  auto devices = db.prepare(R"(
    SELECT d.name, d.device_type, d.vendor, d.fingerprint,
           (SELECT max(value) FROM device_measurement m WHERE m.device_id = d.device_id AND m.status = 'ok'
              AND m.unit = 'GB/s' AND m.metric LIKE 'bandwidth%'),
           (SELECT max(value) FROM device_measurement m WHERE m.device_id = d.device_id AND m.status = 'ok'
              AND m.metric LIKE 'fp32%')
    FROM device d WHERE d.origin = 'opencl' ORDER BY d.name)");
  while (devices.step())
    p.devices.push_back({devices.text(0), devices.text(1), devices.text(2), devices.text(3),
                         devices.real_or_null(4).value_or(model::missing),
                         devices.real_or_null(5).value_or(model::missing)});
  auto sources = db.prepare(R"(
    SELECT s.name, coalesce(s.description, ''), s.imported_at, count(DISTINCT t.device_id), count(t.timing_id)
    FROM external_source s LEFT JOIN external_timing t USING (source_id) GROUP BY s.source_id ORDER BY s.name)");
  while (sources.step())
    p.sources.push_back({sources.text(0), sources.text(1), sources.text(2), sources.int64(3), sources.int64(4)});
  return p;
}

const model::Validation* Summary::find(model::Scheme scheme, const std::string& name) const {
  for (const auto& v : scheme == model::Scheme::Logo ? logo : lovo)
    if (v.summary.model == name) return &v;
  return nullptr;
}

const model::Validation* Summary::best(model::Scheme scheme) const {
  const model::Validation* best = nullptr;
  for (const auto& v : scheme == model::Scheme::Logo ? logo : lovo) {
    if (v.summary.model == "naive-ratio" || v.summary.predicted < 0.9 * double(v.summary.rows)) continue;
    if (!best || v.summary.median_rel_error < best->summary.median_rel_error) best = &v;
  }
  return best;
}

std::vector<int> Summary::volumes_by_resolution() const {
  std::vector<int> order(data.workloads.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const auto &x = data.workloads[std::size_t(a)], &y = data.workloads[std::size_t(b)];
    return x.voxels != y.voxels ? x.voxels < y.voxels : x.name < y.name;
  });
  return order;
}

std::string Summary::device_label(int device) const {
  const auto& d = data.devices[std::size_t(device)];
  if (d.device_type == "gpu") return d.name;
  std::string type = d.device_type;
  for (auto& c : type) c = char(std::toupper(static_cast<unsigned char>(c)));
  return d.name + " (" + type + ")";
}

Summary build_summary(const store::Database& db, const SummaryOptions& o) {
  Summary s;
  s.database = db.path();
  s.generated_at = util::utc_now_iso8601();
  s.tool_version = std::string(build::version) + " (" + build::git_revision + ")";
  s.image_pixels = model::common_collect_pixels(db);
  s.data = model::load_dataset(db, {.source = "collected", .device_type = o.device_type, .image_pixels = s.image_pixels});
  // OpenCL reports no vendor bandwidth or FP32: the catalog supplies them for GPUs it knows, as in plan.
  s.unmatched = plan::enrich_from_catalog(s.data, plan::load_catalog(std::nullopt));
  if (o.device_type) s.filter = "device type " + *o.device_type;
  if (s.data.rows.empty())
    throw Error(ErrorKind::Input, db.path() + ": no collected ray-caster timings to report on" +
                                      (o.device_type ? " for device type " + *o.device_type : "") +
                                      " (run 'volperf collect' first)");
  s.provenance = load_provenance(db);

  const std::size_t devices = distinct_devices(s.data), workloads = distinct_workloads(s.data);
  if (devices < 2)
    s.logo_note = "Leaving one GPU out needs at least two measured devices; this collection has " +
                  std::to_string(devices) + ", so no cross-GPU prediction can be checked yet.";
  if (workloads < 2)
    s.lovo_note = "Leaving one volume out needs at least two collected volumes; this collection has " +
                  std::to_string(workloads) + ".";
  for (const auto& name : o.models) {
    const auto m = model::make_model(name);
    if (s.logo_note.empty() && m->handles(model::Scheme::Logo)) {
      log::progress("leave one GPU out: " + name);
      s.logo.push_back(model::cross_validate(name, s.data, model::Scheme::Logo));
    }
    if (s.lovo_note.empty() && m->handles(model::Scheme::Lovo)) {
      log::progress("leave one volume out: " + name);
      s.lovo.push_back(model::cross_validate(name, s.data, model::Scheme::Lovo));
    }
  }
  log::progress_done();
  return s;
}

}  // namespace volperf::report
