#pragma once
// What a collection run will do (not the GPU planner of plan/), as stored in run.parameters so that --resume can rebuild it exactly:
// the device, the volumes (paths and content hashes), the configuration sequence and the timing rules.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "collect/collector.hpp"
#include "scene/sequence.hpp"
#include "collect/timing.hpp"
#include "device/discovery.hpp"
#include "store/database.hpp"
#include "volume/volume.hpp"

namespace volperf::collect {

struct CollectionVolume {
  std::string path, name, content_hash;
  std::int64_t volume_id = 0;
};

struct CollectionRun {
  device::DeviceInfo device;
  std::optional<std::int64_t> run_id;
  std::string run_uuid;
  std::vector<CollectionVolume> volumes;
  scene::SequenceOptions sequence_options;
  std::vector<scene::RenderConfig> sequence;
  TimingOptions timing;
  bool bench = true, bench_quick = false;
  int split = 0;  // CollectOptions::split
  double noise_threshold = 0.1;

  nlohmann::json parameters() const;
};

// One collection run per selected device. Every volume is read, checked and hashed first, and all of them
// are stored in one transaction, so a bad file stops the collection before anything is written.
std::vector<CollectionRun> new_runs(const store::Database& db, const CollectOptions& options,
                                    const std::vector<device::DeviceInfo>& devices);
// The run to resume ("latest": this host's most recent partial, running or failed run).
// `settings_given`: options the user gave along with --resume; any is a usage error naming the run's settings.
CollectionRun resume_run(const store::Database& db, const std::string& run_ref,
                         const std::vector<device::DeviceInfo>& devices, const std::vector<std::string>& settings_given = {});

void start_run(const store::Database& db, CollectionRun& run, std::int64_t device_id);
// Reads the volume again and checks it is still the data the run started with.
volume::Volume load_run_volume(const CollectionVolume& volume);

}  // namespace volperf::collect
