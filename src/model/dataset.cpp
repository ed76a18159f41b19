#include "model/dataset.hpp"

#include <cmath>
#include <map>

#include "core/util.hpp"
#include "store/observations.hpp"
#include "store/work.hpp"

namespace volperf::model {

std::string normalise_vendor(const std::string& vendor) {
  const std::string v = util::to_lower(vendor);
  if (v.find("nvidia") != std::string::npos) return "NVIDIA";
  if (v.find("advanced micro") != std::string::npos || v == "amd" || v.rfind("amd ", 0) == 0) return "AMD";
  if (v.find("intel") != std::string::npos) return "Intel";
  return vendor;
}

std::string family_of(const std::string& name) {
  const auto slash = name.rfind('/');
  return slash == std::string::npos ? name : name.substr(0, slash);
}

int Dataset::find_workload(const std::string& name, const std::string& source) const {
  for (std::size_t i = 0; i < workloads.size(); ++i)
    if (workloads[i].name == name && workloads[i].source == source) return int(i);
  return -1;
}

namespace {

double or_missing(const std::optional<double>& v) { return v ? *v : missing; }

// Devices are added on first use, so the dataset holds only devices with timings.
struct DeviceIndex {
  const store::Database& db;
  const DatasetFilter& filter;
  Dataset& data;
  std::map<std::int64_t, int> index;
  std::map<std::int64_t, double> measured_bandwidth, empty_frame;

  DeviceIndex(const store::Database& d, const DatasetFilter& f, Dataset& out)
      : db(d),
        filter(f),
        data(out),
        measured_bandwidth(store::measured_bandwidths(d)),
        empty_frame(store::empty_frame_times(d, f.image_pixels, default_collect_pixels)) {}

  // -1 when the device is filtered out.
  int get(std::int64_t device_id) {
    if (auto it = index.find(device_id); it != index.end()) return it->second;
    int result = -1;
    const auto facts = store::device_facts(db, device_id);
    if (facts && (!filter.device_type || facts->device_type == *filter.device_type)) {
      Device d;
      d.key = facts->fingerprint;
      d.name = facts->name;
      d.vendor = normalise_vendor(facts->vendor);
      d.device_type = facts->device_type;
      d.architecture = facts->architecture.value_or("");
      d.stream_processors = or_missing(facts->stream_processors);
      d.clock_mhz = or_missing(facts->max_clock_mhz);
      if (d.clock_mhz == 0) d.clock_mhz = missing;
      d.vendor_bandwidth_gbs = or_missing(facts->vendor_bandwidth_gbs);
      d.fp32_gflops = or_missing(facts->vendor_fp32_gflops);
      if (auto m = measured_bandwidth.find(device_id); m != measured_bandwidth.end()) d.measured_bandwidth_gbs = m->second;
      if (auto e = empty_frame.find(device_id); e != empty_frame.end()) d.empty_frame_ms = e->second;
      result = int(data.devices.size());
      data.devices.push_back(std::move(d));
    }
    index[device_id] = result;
    return result;
  }
};

void load_collected(const store::Database& db, const DatasetFilter& filter, DeviceIndex& devices, Dataset& data) {
  std::map<std::int64_t, int> workload_of_volume;
  std::map<std::string, int> name_uses;
  const auto work = store::collected_volume_work(db, filter.image_pixels, default_collect_pixels);
  const auto runs = store::collected_frame_work(db);
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<FrameWork>> frames;  // (device id, volume id)
  std::map<std::int64_t, const store::CollectedFrames*> first_run;                 // by volume id
  for (const auto& run : runs) {
    auto& points = frames[{run.device_id, run.volume_id}];
    points.insert(points.end(), run.frames.begin(), run.frames.end());
    if (!run.frames.empty()) first_run.emplace(run.volume_id, &run);
  }
  for (const auto& a : store::collected_averages(db, filter.image_pixels, default_collect_pixels)) {
    const int device = devices.get(a.device_id);
    if (device < 0) continue;
    const std::int64_t volume_id = a.volume_id;
    auto it = workload_of_volume.find(volume_id);
    if (it == workload_of_volume.end()) {
      Workload w;
      w.name = a.volume;
      if (name_uses[w.name]++) w.name += "#" + std::to_string(volume_id);  // two different volumes, one name
      w.family = "volume";
      w.source = "collected";
      w.bytes = a.file_bytes;
      w.voxels = a.voxels;
      w.fill = or_missing(a.fill_fraction);
      if (const auto it = work.find(volume_id); it != work.end()) {
        w.rays = it->second.rays;
        w.samples = it->second.samples;
        w.working_set = it->second.working_set_bytes;
      }
      if (auto r = first_run.find(volume_id); r != first_run.end()) {
        w.frames = r->second->frames;  // the work of one run; the times are the rows'
        for (auto& f : w.frames) f.ms = missing;
        const double scale = filter.image_pixels ? *filter.image_pixels / w.frames.front().pixels : 1.0;
        w.frames_scale = std::isfinite(scale) ? scale : 1.0;
      }
      it = workload_of_volume.emplace(volume_id, int(data.workloads.size())).first;
      data.workloads.push_back(std::move(w));
    }
    Observation o{device, it->second, a.mean_ms, {}};
    if (auto f = frames.find({a.device_id, volume_id}); f != frames.end()) o.frames = f->second;
    data.rows.push_back(std::move(o));
  }
}

void load_external(const store::Database& db, const DatasetFilter& filter, DeviceIndex& devices, Dataset& data) {
  std::map<std::pair<std::string, std::string>, int> workload_index;
  for (const auto& t : store::external_timings(db, filter.source)) {
    const int device = devices.get(t.device_id);
    if (device < 0) continue;
    auto it = workload_index.find({t.source, t.workload});
    if (it == workload_index.end()) {
      Workload w;
      w.name = t.workload;
      w.family = family_of(t.workload);
      w.source = t.source;
      w.bytes = or_missing(t.workload_bytes);
      it = workload_index.emplace(std::pair(t.source, t.workload), int(data.workloads.size())).first;
      data.workloads.push_back(std::move(w));
    }
    data.rows.push_back({device, it->second, t.time_ms, {}});
  }
}

}  // namespace

double common_collect_pixels(const store::Database& db) {
  return store::most_common_collect_pixels(db).value_or(default_collect_pixels);
}

Dataset load_dataset(const store::Database& db, const DatasetFilter& filter) {
  Dataset data;
  DeviceIndex devices(db, filter, data);
  if (!filter.source || *filter.source == "collected") load_collected(db, filter, devices, data);
  if (!filter.source || *filter.source != "collected") load_external(db, filter, devices, data);
  return data;
}

}  // namespace volperf::model
