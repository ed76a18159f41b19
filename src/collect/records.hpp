#pragma once
// The device and volume rows store/ writes, made from what device/ discovers and volume/ reads. Here, where
// the three meet, so that store/ takes plain data and never knows OpenCL or volume files.
#include <cstdint>
#include <string>

#include "device/discovery.hpp"
#include "store/records.hpp"
#include "store/volumes.hpp"
#include "volume/stats.hpp"
#include "volume/volume.hpp"

namespace volperf::collect {

store::DeviceRecord device_record(const device::DeviceInfo& info);
// Inserts the device or refreshes its mutable attributes; returns its device_id.
std::int64_t upsert_device(const store::Database& db, const device::DeviceInfo& info);

store::VolumeRecord volume_record(const volume::Volume& volume, const volume::VolumeStats& stats,
                                  const std::string& content_hash);
// Inserts or refreshes the volume and its statistics; returns its volume_id. Idempotent.
std::int64_t upsert_volume(const store::Database& db, const volume::Volume& volume, const volume::VolumeStats& stats);
// The same with a hash computed earlier, so the voxels may already have been released.
std::int64_t upsert_volume(const store::Database& db, const volume::Volume& volume, const volume::VolumeStats& stats,
                           const std::string& content_hash);

}  // namespace volperf::collect
