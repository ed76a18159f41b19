#include "device/cores.hpp"

#include <cctype>

#include "core/util.hpp"

namespace volperf::device {

std::string to_string(DeviceType t) {
  switch (t) {
    case DeviceType::Gpu: return "gpu";
    case DeviceType::Cpu: return "cpu";
    case DeviceType::Accelerator: return "accelerator";
    default: return "other";
  }
}

// Cores per SM by compute capability, as in NVIDIA's CUDA programming guide (and cuda-samples'
// _ConvertSMVer2Cores).
unsigned nvidia_cores_per_sm(int major, int minor) {
  switch (major) {
    case 1: return 8;
    case 2: return minor == 1 ? 48 : 32;
    case 3: return 192;
    case 5: return 128;
    case 6: return minor == 0 ? 64 : 128;
    case 7: return 64;
    case 8: return minor == 0 ? 64 : 128;
    case 9: return 128;
    case 10:
    case 11:
    case 12: return 128;
    default: return 0;
  }
}

static std::string units(unsigned n, const char* what) { return std::to_string(n) + " " + what; }

// AMD's OpenCL reports gfx targets as device names; gfx10/11/12 are RDNA, whose compute-unit count is
// the number of work-group processors (two CUs of 64 lanes each).
// The target is "gfx" + major + two hex digits (minor, stepping): gfx906, gfx90a, gfx1030, gfx1100.
static std::optional<int> amd_gfx_major(const CoreQuery& q) {
  const std::string name = util::to_lower(q.name);
  const std::size_t at = name.find("gfx");
  if (at == std::string::npos) return std::nullopt;
  std::size_t end = at + 3;
  while (end < name.size() && std::isxdigit(static_cast<unsigned char>(name[end]))) ++end;
  const std::string digits = name.substr(at + 3, end - at - 3);
  if (digits.size() < 3 || !std::isdigit(static_cast<unsigned char>(digits[0]))) return std::nullopt;
  const std::string major = digits.substr(0, digits.size() - 2);
  for (char c : major)
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
  return std::stoi(major);
}

static bool intel_16_lane(const CoreQuery& q) {
  const std::string n = util::to_lower(q.name);
  return n.find("data center gpu max") != std::string::npos ||                     // Xe-HPC
         n.find("arc(tm) b") != std::string::npos || n.find("arc b") != std::string::npos ||  // Xe2 desktop
         n.find("140v") != std::string::npos || n.find("130v") != std::string::npos ||        // Xe2 Lunar Lake
         n.find("battlemage") != std::string::npos || n.find("lunar lake") != std::string::npos;
}

CoreCount derive_stream_processors(const CoreQuery& q) {
  const unsigned cu = q.compute_units;
  CoreCount out;
  if (cu == 0) return {0, "no compute units reported", false};

  if (q.type == DeviceType::Cpu) {
    const unsigned lanes = q.native_float_width ? q.native_float_width : 1;
    return {cu * lanes, "CPU: " + units(cu, "cores") + " x " + std::to_string(lanes) + " float SIMD lanes", true};
  }

  const std::string vendor = util::to_lower(q.vendor);
  if (vendor.find("nvidia") != std::string::npos) {
    if (q.nv_cc_major) {
      const int major = *q.nv_cc_major, minor = q.nv_cc_minor.value_or(0);
      const std::string cc = std::to_string(major) + "." + std::to_string(minor);
      if (unsigned per_sm = nvidia_cores_per_sm(major, minor))
        return {cu * per_sm, "NVIDIA CC " + cc + ": " + units(cu, "SMs") + " x " + std::to_string(per_sm), true};
      return {cu * 128, "NVIDIA CC " + cc + " not in table: " + units(cu, "SMs") + " x 128 (assumed)", false};
    }
    return {cu * 128, "NVIDIA without cl_nv_device_attribute_query: " + units(cu, "SMs") + " x 128 (assumed)", false};
  }

  if (vendor.find("advanced micro devices") != std::string::npos || vendor == "amd") {
    const auto gfx = amd_gfx_major(q);
    if (gfx && *gfx >= 10)
      return {cu * 128, "AMD RDNA (gfx" + std::to_string(*gfx) + "): " + units(cu, "reported units") +
                            " are dual CUs, x 2 CUs x 64 lanes",
              true};
    if (q.amd_simd_per_cu && q.amd_simd_width) {
      const unsigned instr = q.amd_simd_instruction_width.value_or(1);
      const unsigned per_cu = *q.amd_simd_per_cu * *q.amd_simd_width * instr;
      return {cu * per_cu,
              "AMD: " + units(cu, "CUs") + " x " + std::to_string(*q.amd_simd_per_cu) + " SIMDs x " +
                  std::to_string(*q.amd_simd_width) + " wide x " + std::to_string(instr),
              true};
    }
    return {cu * 64, "AMD GCN without cl_amd_device_attribute_query: " + units(cu, "CUs") + " x 64 (assumed)",
            false};
  }

  if (vendor.find("intel") != std::string::npos) {
    const unsigned lanes = intel_16_lane(q) ? 16 : 8;
    return {cu * lanes, "Intel: " + units(cu, "EUs") + " x " + std::to_string(lanes) + " lanes", true};
  }

  return {cu, "unknown vendor: compute units counted as cores", false};
}

}  // namespace volperf::device
