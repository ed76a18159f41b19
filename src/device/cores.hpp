#pragma once
// Stream-processor ("core") counts from what OpenCL reports. CL_DEVICE_MAX_COMPUTE_UNITS counts SMs on
// NVIDIA, CUs on AMD GCN (work-group processors, i.e. dual CUs, on RDNA), EUs on Intel and cores on CPUs,
// so the lanes per unit come from vendor extensions or known architecture rules.
#include <optional>
#include <string>

namespace volperf::device {

enum class DeviceType { Gpu, Cpu, Accelerator, Other };
std::string to_string(DeviceType type);

struct CoreQuery {
  std::string vendor;        // CL_DEVICE_VENDOR
  std::string name;          // CL_DEVICE_NAME (AMD: gfx target such as gfx1030)
  std::string board_name;    // CL_DEVICE_BOARD_NAME_AMD when offered
  DeviceType type = DeviceType::Gpu;
  unsigned compute_units = 0;
  std::optional<int> nv_cc_major, nv_cc_minor;             // cl_nv_device_attribute_query
  std::optional<unsigned> amd_simd_per_cu, amd_simd_width,  // cl_amd_device_attribute_query
      amd_simd_instruction_width;
  unsigned native_float_width = 1;                          // CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT
};

struct CoreCount {
  unsigned stream_processors = 0;
  std::string rule;    // human-readable derivation, e.g. "NVIDIA CC 6.1: 20 SMs x 128"
  bool exact = false;  // false when a fallback guess was used
};

// 0 when the compute capability is unknown to this table.
unsigned nvidia_cores_per_sm(int major, int minor);
CoreCount derive_stream_processors(const CoreQuery& query);

}  // namespace volperf::device
