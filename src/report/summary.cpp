#include "report/summary.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "build_info.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/util.hpp"
#include "model/model.hpp"
#include "plan/catalog.hpp"
#include "plan/measured.hpp"
#include "store/provenance.hpp"
#include "store/splits.hpp"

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
  for (const auto& run : store::run_summaries(db)) {
    Provenance::Run r{run.uuid,   run.kind,         run.device,       run.host,  run.started_at, run.finished_at,
                      run.status, run.tool_version, run.git_revision, run.image, run.results};
    if (r.kind == "collect") {
      if (p.first.empty() || r.started_at < p.first) p.first = r.started_at;
      const std::string end = r.finished_at.empty() ? r.started_at : r.finished_at;
      if (end > p.last) p.last = end;
    }
    p.runs.push_back(std::move(r));
  }
  for (const auto& d : store::opencl_device_summaries(db))
    p.devices.push_back({d.name, d.type, d.vendor, d.fingerprint, d.measured_bandwidth_gbs.value_or(model::missing),
                         d.measured_fp32_gflops.value_or(model::missing)});
  for (const auto& src : store::external_source_summaries(db))
    p.sources.push_back({src.name, src.description, src.imported_at, src.devices, src.timings});
  return p;
}

const model::Validation* Summary::find(model::Scheme scheme, const std::string& name) const {
  for (const auto& v : scheme == model::Scheme::UnseenGpu ? logo : lovo)
    if (v.summary.model == name) return &v;
  return nullptr;
}

const model::Validation* Summary::best(model::Scheme scheme) const {
  const model::Validation* best = nullptr;
  for (const auto& v : scheme == model::Scheme::UnseenGpu ? logo : lovo) {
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
  std::vector<std::pair<std::string, model::Scheme>> runs;  // one line for all of their folds
  double units = 0;
  for (const auto& name : o.models) {
    const auto m = model::make_model(name);
    for (model::Scheme scheme : {model::Scheme::UnseenGpu, model::Scheme::UnseenVolume})
      if ((scheme == model::Scheme::UnseenGpu ? s.logo_note : s.lovo_note).empty() && m->handles(scheme)) {
        runs.emplace_back(name, scheme);
        units += double(model::fold_count(s.data, scheme));
      }
  }
  progress::Task task("summary", units);
  for (const auto& [name, scheme] : runs) {
    const bool logo = scheme == model::Scheme::UnseenGpu;
    task.stage(std::string(logo ? "leave one GPU out: " : "leave one volume out: ") + name);
    (logo ? s.logo : s.lovo).push_back(model::cross_validate(name, s.data, scheme));
  }
  s.splits = plan::split_checks(store::split_results(db), s.data, s.split_note);
  return s;
}

}  // namespace volperf::report
