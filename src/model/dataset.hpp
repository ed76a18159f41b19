#pragma once
// One table of (device, workload, time) for every model and report, read from the database: our own
// collected averages (view volume_average of 'collect' runs, joined with device and volume) and
// imported external timings (external_timing). Missing features are NaN; a model that needs one skips
// the rows without it and says so.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"
#include "store/work.hpp"

namespace volperf::model {

inline constexpr double missing = std::numeric_limits<double>::quiet_NaN();

struct Device {
  std::string key;           // the database fingerprint (stable across merges)
  std::string name, vendor;  // vendor normalised: NVIDIA, AMD, Intel, or as reported
  std::string architecture;  // empty when unknown
  std::string device_type;   // gpu, cpu, accelerator, other
  double vendor_bandwidth_gbs = missing;
  double measured_bandwidth_gbs = missing;  // best 'ok' bandwidth micro-benchmark, when measured
  double stream_processors = missing, clock_mhz = missing, fp32_gflops = missing;
  // A collected frame that takes no sample (launch + whole-image pass), at the dataset's image; NaN when
  // no collect run measured it (store::empty_frame_metric). The fixed cost of every split part.
  double empty_frame_ms = missing;
};

// One rendered configuration: its work and, in an Observation, its median time on that device.
using FrameWork = store::FrameWork;

struct Workload {
  std::string name;    // volume name, or the imported workload ("application/kernel/size" for AIWC)
  std::string family;  // workloads expected to scale alike: "volume" for ours, the name up to its last '/'
  std::string source;  // "collected" or the external source name
  double bytes = missing;   // file size of a volume, memory footprint of an external workload
  double voxels = missing;  // resolution x*y*z
  double fill = missing;    // fraction of voxels above the noise threshold
  // The work of rendering it, mean per frame over the collection sequence: counted by the kernel for a
  // collected volume, estimated by the brick-grid pre-pass (scene/work.hpp) for one that was not.
  double rays = missing, samples = missing, working_set = missing;  // working_set in bytes
  // The same work frame by frame (ms unused): counted in one collect run of a collected volume, estimated
  // for a requested one; empty where not known. `frames_scale` takes a prediction made at these frames'
  // image to the pixels the dataset's times are at (1 unless runs of other image sizes were scaled).
  std::vector<FrameWork> frames;
  double frames_scale = 1;
};

struct Observation {
  int device = 0, workload = 0;
  double time_ms = 0;
  std::vector<FrameWork> frames;  // the collected configurations behind time_ms (empty for external rows)
};

struct Dataset {
  std::vector<Device> devices;
  std::vector<Workload> workloads;
  std::vector<Observation> rows;

  // Index of the workload with this name and source (or -1).
  int find_workload(const std::string& name, const std::string& source) const;
};

// Image size collect uses by default; a run whose parameters lack "image" is taken to be this size.
inline constexpr double default_collect_pixels = 512.0 * 512.0;

struct DatasetFilter {
  std::optional<std::string> source;       // "collected", an external source name, or all when unset
  std::optional<std::string> device_type;  // e.g. "gpu"; all types when unset
  // When set, each collected run's average is scaled to this many image pixels (t x pixels / run pixels,
  // ray-casting time taken as proportional to the rays cast) before runs are averaged, so runs at
  // different image sizes are comparable. Unset: averages as recorded.
  std::optional<double> image_pixels;
};

Dataset load_dataset(const store::Database& db, const DatasetFilter& filter = {});

// The image size (pixels) most collect runs used, default_collect_pixels when there are none: reports and
// plans show times at it, so the usual case shows them as measured.
double common_collect_pixels(const store::Database& db);

// "NVIDIA Corporation" -> "NVIDIA", "Advanced Micro Devices, Inc." -> "AMD", "Intel(R) Corporation" -> "Intel".
std::string normalise_vendor(const std::string& vendor);

// A workload's family: the name up to its last '/', or the name itself.
std::string family_of(const std::string& workload_name);

}  // namespace volperf::model
