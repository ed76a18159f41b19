#pragma once
// Whether a volume fits a device, checked before anything is uploaded. Here rather than in volume/, which
// reads files and never knows a device.
#include "device/discovery.hpp"
#include "volume/volume.hpp"

namespace volperf::render {

// Throws Error(Input) unless the compact volume fits the device: one allocation of storage_bytes(), and
// with check_image the device's 3D image extents.
void check_fits_device(const volume::Volume& volume, const device::DeviceInfo& device, bool check_image = true);

}  // namespace volperf::render
