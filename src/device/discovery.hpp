#pragma once
// Enumerates OpenCL platforms and devices with the attributes capacity planning needs.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "device/cores.hpp"
#include "device/opencl.hpp"

namespace volperf::device {

struct DeviceInfo {
  int platform_index = 0, device_index = 0;  // position in the enumeration, "P:D" on the command line
  std::string platform_name, platform_vendor, platform_version;
  std::string vendor, name, board_name;
  DeviceType type = DeviceType::Other;
  std::string driver_version, opencl_version, opencl_c_version;
  unsigned compute_units = 0, max_clock_mhz = 0;
  std::uint64_t global_mem_bytes = 0, local_mem_bytes = 0, max_alloc_bytes = 0;
  bool image_support = false;
  std::size_t image3d_max[3] = {0, 0, 0};
  std::size_t max_work_group_size = 0;
  bool profiling = false;
  std::vector<std::string> extensions;
  CoreCount cores;
  std::string fingerprint, fingerprint_rule;
  cl::Device handle;

  std::string selector() const { return std::to_string(platform_index) + ":" + std::to_string(device_index); }
  bool has_extension(const std::string& ext) const;
};

// Every device of every platform. Throws Error(NoDevice) when no platform or no device exists.
std::vector<DeviceInfo> discover();

// Devices matching SEL: "" (first GPU, else first device), "all", "P:D", a flat index, a fingerprint
// prefix or a case-insensitive substring of the name. Throws Error(Usage) when nothing matches.
std::vector<DeviceInfo> select(const std::vector<DeviceInfo>& devices, const std::string& selector);

nlohmann::json to_json(const DeviceInfo& info);

}  // namespace volperf::device
