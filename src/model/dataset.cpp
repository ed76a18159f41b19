#include "model/dataset.hpp"

#include <cmath>
#include <map>

#include "core/util.hpp"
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

double real_or_missing(const store::Statement& s, int column) {
  const auto v = s.real_or_null(column);
  return v ? *v : missing;
}

// Devices are added on first use, so the dataset holds only devices with timings.
struct DeviceIndex {
  const store::Database& db;
  const DatasetFilter& filter;
  Dataset& data;
  std::map<std::int64_t, int> index;
  std::map<std::int64_t, double> measured_bandwidth;

  DeviceIndex(const store::Database& d, const DatasetFilter& f, Dataset& out) : db(d), filter(f), data(out) {
    auto s = db.prepare(
        "SELECT device_id, max(value) FROM device_measurement WHERE status = 'ok' AND unit = 'GB/s' "
        "AND metric LIKE 'bandwidth%' GROUP BY device_id");
    while (s.step()) measured_bandwidth[s.int64(0)] = s.real(1);
  }

  // -1 when the device is filtered out.
  int get(std::int64_t device_id) {
    if (auto it = index.find(device_id); it != index.end()) return it->second;
    auto s = db.prepare(
        "SELECT fingerprint, name, vendor, device_type, architecture, stream_processors, max_clock_mhz, "
        "vendor_bandwidth_gbs, vendor_fp32_gflops FROM device WHERE device_id = ?");
    s.bind_all(device_id);
    int result = -1;
    if (s.step() && (!filter.device_type || s.text(3) == *filter.device_type)) {
      Device d;
      d.key = s.text(0);
      d.name = s.text(1);
      d.vendor = normalise_vendor(s.text(2));
      d.device_type = s.text(3);
      d.architecture = s.text_or_null(4).value_or("");
      d.stream_processors = real_or_missing(s, 5);
      d.clock_mhz = real_or_missing(s, 6);
      if (d.clock_mhz == 0) d.clock_mhz = missing;
      d.vendor_bandwidth_gbs = real_or_missing(s, 7);
      d.fp32_gflops = real_or_missing(s, 8);
      if (auto m = measured_bandwidth.find(device_id); m != measured_bandwidth.end()) d.measured_bandwidth_gbs = m->second;
      result = int(data.devices.size());
      data.devices.push_back(std::move(d));
    }
    index[device_id] = result;
    return result;
  }
};

void load_collected(const store::Database& db, const DatasetFilter& filter, DeviceIndex& devices, Dataset& data) {
  // Several collect runs of one device and volume are averaged into one observation.
  auto s = db.prepare(R"(
    SELECT va.device_id, v.volume_id, v.name, v.file_bytes, v.dim_x * v.dim_y * v.dim_z, v.fill_fraction,
           avg(CASE WHEN ?1 IS NULL THEN va.mean_ms
                    ELSE va.mean_ms * ?1 / coalesce(json_extract(r.parameters, '$.image[0]') *
                                                    json_extract(r.parameters, '$.image[1]'), ?2) END)
    FROM volume_average va JOIN run r USING (run_id) JOIN volume v USING (volume_id)
    WHERE r.kind = 'collect' AND r.status IN ('complete', 'partial') AND va.device_id IS NOT NULL
    GROUP BY va.device_id, v.volume_id
    ORDER BY v.name, v.volume_id, va.device_id)");
  s.bind(1, filter.image_pixels);
  s.bind(2, default_collect_pixels);
  std::map<std::int64_t, int> workload_of_volume;
  std::map<std::string, int> name_uses;
  const auto work = store::collected_volume_work(db, filter.image_pixels, default_collect_pixels);
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<FrameWork>> frames;  // (device id, volume id)
  std::map<std::int64_t, std::pair<std::vector<FrameWork>, double>> workload_frames;  // one run's, and its scale
  for (const auto& run : store::collected_frame_work(db)) {
    auto& points = frames[{run.device_id, run.volume_id}];
    std::vector<FrameWork> work_only;
    for (const auto& f : run.frames) {
      points.push_back({f.rays, f.samples, f.bricks_visited, f.working_set_bytes, f.voxels_per_pixel, f.pixels, f.ms});
      work_only.push_back(points.back());
      work_only.back().ms = missing;
    }
    if (!workload_frames.count(run.volume_id) && !run.frames.empty()) {
      const double scale = filter.image_pixels ? *filter.image_pixels / run.frames.front().pixels : 1.0;
      workload_frames.emplace(run.volume_id, std::pair(std::move(work_only), std::isfinite(scale) ? scale : 1.0));
    }
  }
  while (s.step()) {
    const int device = devices.get(s.int64(0));
    if (device < 0) continue;
    const std::int64_t volume_id = s.int64(1);
    auto it = workload_of_volume.find(volume_id);
    if (it == workload_of_volume.end()) {
      Workload w;
      w.name = s.text(2);
      if (name_uses[w.name]++) w.name += "#" + std::to_string(volume_id);  // two different volumes, one name
      w.family = "volume";
      w.source = "collected";
      w.bytes = s.real(3);
      w.voxels = s.real(4);
      w.fill = real_or_missing(s, 5);
      if (const auto it = work.find(volume_id); it != work.end()) {
        w.rays = it->second.rays;
        w.samples = it->second.samples;
        w.working_set = it->second.working_set_bytes;
      }
      if (auto f = workload_frames.find(volume_id); f != workload_frames.end()) {
        w.frames = f->second.first;
        w.frames_scale = f->second.second;
      }
      it = workload_of_volume.emplace(volume_id, int(data.workloads.size())).first;
      data.workloads.push_back(std::move(w));
    }
    Observation o{device, it->second, s.real(6), {}};
    if (auto f = frames.find({s.int64(0), volume_id}); f != frames.end()) o.frames = f->second;
    data.rows.push_back(std::move(o));
  }
}

void load_external(const store::Database& db, const DatasetFilter& filter, DeviceIndex& devices, Dataset& data) {
  auto s = db.prepare(R"(
    SELECT src.name, t.device_id, t.workload, t.workload_bytes, t.time_ms
    FROM external_timing t JOIN external_source src USING (source_id)
    WHERE ?1 IS NULL OR src.name = ?1
    ORDER BY src.name, t.workload, t.device_id)");
  s.bind(1, filter.source);
  std::map<std::pair<std::string, std::string>, int> workload_index;
  while (s.step()) {
    const int device = devices.get(s.int64(1));
    if (device < 0) continue;
    const std::string source = s.text(0), name = s.text(2);
    auto it = workload_index.find({source, name});
    if (it == workload_index.end()) {
      Workload w;
      w.name = name;
      w.family = family_of(name);
      w.source = source;
      w.bytes = real_or_missing(s, 3);
      it = workload_index.emplace(std::pair(source, name), int(data.workloads.size())).first;
      data.workloads.push_back(std::move(w));
    }
    data.rows.push_back({device, it->second, s.real(4), {}});
  }
}

}  // namespace

double common_collect_pixels(const store::Database& db) {
  auto s = db.prepare(R"(
    SELECT json_extract(parameters, '$.image[0]') * json_extract(parameters, '$.image[1]') AS px, count(*) AS n
    FROM run WHERE kind = 'collect' AND parameters IS NOT NULL AND json_valid(parameters)
    GROUP BY px HAVING px IS NOT NULL ORDER BY n DESC, px DESC LIMIT 1)");
  return s.step() ? s.real(0) : default_collect_pixels;
}

Dataset load_dataset(const store::Database& db, const DatasetFilter& filter) {
  Dataset data;
  DeviceIndex devices(db, filter, data);
  if (!filter.source || *filter.source == "collected") load_collected(db, filter, devices, data);
  if (!filter.source || *filter.source != "collected") load_external(db, filter, devices, data);
  return data;
}

}  // namespace volperf::model
