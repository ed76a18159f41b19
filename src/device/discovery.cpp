#include "device/discovery.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"
#include "core/util.hpp"

// Vendor extension tokens, from cl_ext.h where present; defined here so older headers still build.
#ifndef CL_DEVICE_COMPUTE_CAPABILITY_MAJOR_NV
#define CL_DEVICE_COMPUTE_CAPABILITY_MAJOR_NV 0x4000
#define CL_DEVICE_COMPUTE_CAPABILITY_MINOR_NV 0x4001
#endif
#ifndef CL_DEVICE_PCI_BUS_ID_NV
#define CL_DEVICE_PCI_BUS_ID_NV 0x4008
#define CL_DEVICE_PCI_SLOT_ID_NV 0x4009
#endif
#ifndef CL_DEVICE_BOARD_NAME_AMD
#define CL_DEVICE_BOARD_NAME_AMD 0x4038
#endif
#ifndef CL_DEVICE_TOPOLOGY_AMD
#define CL_DEVICE_TOPOLOGY_AMD 0x4037
#endif
#ifndef CL_DEVICE_SIMD_PER_COMPUTE_UNIT_AMD
#define CL_DEVICE_SIMD_PER_COMPUTE_UNIT_AMD 0x4040
#define CL_DEVICE_SIMD_WIDTH_AMD 0x4041
#define CL_DEVICE_SIMD_INSTRUCTION_WIDTH_AMD 0x4042
#endif
#ifndef CL_DEVICE_UUID_KHR
#define CL_DEVICE_UUID_KHR 0x106A
#endif
#ifndef CL_DEVICE_PCI_BUS_INFO_KHR
#define CL_DEVICE_PCI_BUS_INFO_KHR 0x410F
#endif

namespace volperf::device {

bool DeviceInfo::has_extension(const std::string& ext) const {
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

namespace {

template <class T>
std::optional<T> raw_info(const cl::Device& d, cl_device_info param) {
  T value{};
  if (clGetDeviceInfo(d(), param, sizeof(T), &value, nullptr) != CL_SUCCESS) return std::nullopt;
  return value;
}

std::optional<std::string> raw_string(const cl::Device& d, cl_device_info param) {
  std::size_t size = 0;
  if (clGetDeviceInfo(d(), param, 0, nullptr, &size) != CL_SUCCESS || size == 0) return std::nullopt;
  std::string s(size, '\0');
  if (clGetDeviceInfo(d(), param, size, s.data(), nullptr) != CL_SUCCESS) return std::nullopt;
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return util::trim(s);
}

DeviceType type_of(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return DeviceType::Gpu;
  if (t & CL_DEVICE_TYPE_CPU) return DeviceType::Cpu;
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return DeviceType::Accelerator;
  return DeviceType::Other;
}

std::string hex_bytes(const unsigned char* p, std::size_t n) {
  std::string out;
  char buf[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", p[i]);
    out += buf;
  }
  return out;
}

// Identity that survives driver updates: the device UUID where offered, else the PCI location, else
// the device's fixed attributes; the last two are tied to this machine so equal cards in two hosts
// stay two devices after a merge.
void fingerprint(DeviceInfo& info) {
  const cl::Device& d = info.handle;
  if (info.has_extension("cl_khr_device_uuid")) {
    unsigned char uuid[16];
    if (clGetDeviceInfo(d(), CL_DEVICE_UUID_KHR, sizeof uuid, uuid, nullptr) == CL_SUCCESS) {
      info.fingerprint = "uuid:" + hex_bytes(uuid, sizeof uuid);
      info.fingerprint_rule = "khr_uuid";
      return;
    }
  }
  std::string pci;
  if (info.has_extension("cl_khr_pci_bus_info")) {
    struct { cl_uint domain, bus, device, function; } bus{};
    if (clGetDeviceInfo(d(), CL_DEVICE_PCI_BUS_INFO_KHR, sizeof bus, &bus, nullptr) == CL_SUCCESS)
      pci = std::to_string(bus.domain) + ":" + std::to_string(bus.bus) + ":" + std::to_string(bus.device) + "." +
            std::to_string(bus.function);
  } else if (info.has_extension("cl_nv_device_attribute_query")) {
    auto b = raw_info<cl_uint>(d, CL_DEVICE_PCI_BUS_ID_NV), s = raw_info<cl_uint>(d, CL_DEVICE_PCI_SLOT_ID_NV);
    if (b && s) pci = std::to_string(*b) + ":" + std::to_string(*s);
  } else if (info.has_extension("cl_amd_device_attribute_query")) {
    unsigned char topology[24] = {};
    if (clGetDeviceInfo(d(), CL_DEVICE_TOPOLOGY_AMD, sizeof topology, topology, nullptr) == CL_SUCCESS)
      pci = hex_bytes(topology, sizeof topology);
  }
  std::ostringstream key;
  key << info.vendor << '|' << info.name << '|' << info.compute_units << '|' << info.global_mem_bytes << '|'
      << util::machine_id() << '|' << util::host_name() << '|' << pci;
  info.fingerprint = (pci.empty() ? "attr:" : "pci:") + util::hex64(util::fnv1a64(key.str()));
  info.fingerprint_rule = pci.empty() ? "attributes+host" : "pci+host";
}

DeviceInfo describe(const cl::Platform& platform, const cl::Device& d, int pi, int di) {
  DeviceInfo info;
  info.platform_index = pi;
  info.device_index = di;
  info.handle = d;
  info.platform_name = util::trim(platform.getInfo<CL_PLATFORM_NAME>());
  info.platform_vendor = util::trim(platform.getInfo<CL_PLATFORM_VENDOR>());
  info.platform_version = util::trim(platform.getInfo<CL_PLATFORM_VERSION>());
  info.vendor = raw_string(d, CL_DEVICE_VENDOR).value_or("");
  info.name = raw_string(d, CL_DEVICE_NAME).value_or("");
  info.type = type_of(raw_info<cl_device_type>(d, CL_DEVICE_TYPE).value_or(0));
  info.driver_version = raw_string(d, CL_DRIVER_VERSION).value_or("");
  info.opencl_version = raw_string(d, CL_DEVICE_VERSION).value_or("");
  info.opencl_c_version = raw_string(d, CL_DEVICE_OPENCL_C_VERSION).value_or("");
  info.compute_units = raw_info<cl_uint>(d, CL_DEVICE_MAX_COMPUTE_UNITS).value_or(0);
  info.max_clock_mhz = raw_info<cl_uint>(d, CL_DEVICE_MAX_CLOCK_FREQUENCY).value_or(0);
  info.global_mem_bytes = raw_info<cl_ulong>(d, CL_DEVICE_GLOBAL_MEM_SIZE).value_or(0);
  info.local_mem_bytes = raw_info<cl_ulong>(d, CL_DEVICE_LOCAL_MEM_SIZE).value_or(0);
  info.max_alloc_bytes = raw_info<cl_ulong>(d, CL_DEVICE_MAX_MEM_ALLOC_SIZE).value_or(0);
  info.image_support = raw_info<cl_bool>(d, CL_DEVICE_IMAGE_SUPPORT).value_or(CL_FALSE) == CL_TRUE;
  if (info.image_support) {
    info.image3d_max[0] = raw_info<std::size_t>(d, CL_DEVICE_IMAGE3D_MAX_WIDTH).value_or(0);
    info.image3d_max[1] = raw_info<std::size_t>(d, CL_DEVICE_IMAGE3D_MAX_HEIGHT).value_or(0);
    info.image3d_max[2] = raw_info<std::size_t>(d, CL_DEVICE_IMAGE3D_MAX_DEPTH).value_or(0);
  }
  info.max_work_group_size = raw_info<std::size_t>(d, CL_DEVICE_MAX_WORK_GROUP_SIZE).value_or(0);
  const auto queue_props = raw_info<cl_command_queue_properties>(d, CL_DEVICE_QUEUE_PROPERTIES).value_or(0);
  info.profiling = (queue_props & CL_QUEUE_PROFILING_ENABLE) != 0;
  std::istringstream ext(raw_string(d, CL_DEVICE_EXTENSIONS).value_or(""));
  for (std::string e; ext >> e;) info.extensions.push_back(e);
  info.board_name = info.has_extension("cl_amd_device_attribute_query")
                        ? raw_string(d, CL_DEVICE_BOARD_NAME_AMD).value_or("")
                        : "";

  CoreQuery q;
  q.vendor = info.vendor;
  q.name = info.name;
  q.board_name = info.board_name;
  q.type = info.type;
  q.compute_units = info.compute_units;
  q.native_float_width = raw_info<cl_uint>(d, CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT).value_or(1);
  if (info.has_extension("cl_nv_device_attribute_query")) {
    q.nv_cc_major = raw_info<cl_uint>(d, CL_DEVICE_COMPUTE_CAPABILITY_MAJOR_NV);
    q.nv_cc_minor = raw_info<cl_uint>(d, CL_DEVICE_COMPUTE_CAPABILITY_MINOR_NV);
  }
  if (info.has_extension("cl_amd_device_attribute_query")) {
    q.amd_simd_per_cu = raw_info<cl_uint>(d, CL_DEVICE_SIMD_PER_COMPUTE_UNIT_AMD);
    q.amd_simd_width = raw_info<cl_uint>(d, CL_DEVICE_SIMD_WIDTH_AMD);
    q.amd_simd_instruction_width = raw_info<cl_uint>(d, CL_DEVICE_SIMD_INSTRUCTION_WIDTH_AMD);
  }
  info.cores = derive_stream_processors(q);
  fingerprint(info);
  return info;
}

}  // namespace

std::vector<DeviceInfo> discover() {
  // PoCL's CPU worker threads, left unpinned, at times end up sharing one core: on the 2-vCPU development
  // machine 15-51 % of hydrogen_atom frames then took twice as long, in spells, and collections did not
  // reproduce; pinned, 5-8 %. PoCL reads the option when its platform starts, i.e. at the first platform
  // query below. A value the user set wins; other OpenCL platforms ignore the variable.
  setenv("POCL_AFFINITY", "1", 0);
  std::vector<cl::Platform> platforms;
  cl_int rc = CL_SUCCESS;
  try {
    rc = cl::Platform::get(&platforms);
  } catch (const cl::Error& e) {
    rc = e.err();  // the ICD loader answers CL_PLATFORM_NOT_FOUND_KHR when no driver is registered
  }
  if (rc != CL_SUCCESS || platforms.empty())
    throw Error(ErrorKind::NoDevice,
                "no OpenCL platform found (" + cl_error_name(rc) +
                    "); install a driver: 'apt-get install pocl-opencl-icd' for the CPU, or your GPU vendor's "
                    "OpenCL ICD, and check /etc/OpenCL/vendors");
  std::vector<DeviceInfo> out;
  for (std::size_t pi = 0; pi < platforms.size(); ++pi) {
    std::vector<cl::Device> devices;
    try {
      platforms[pi].getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;  // a platform without devices answers CL_DEVICE_NOT_FOUND
    }
    for (std::size_t di = 0; di < devices.size(); ++di)
      out.push_back(describe(platforms[pi], devices[di], int(pi), int(di)));
  }
  if (out.empty())
    throw Error(ErrorKind::NoDevice, std::to_string(platforms.size()) +
                                         " OpenCL platform(s) but no device; install a device driver "
                                         "('apt-get install pocl-opencl-icd' for the CPU)");
  return out;
}

std::vector<DeviceInfo> select(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (selector.empty()) {
    for (const auto& d : devices)
      if (d.type == DeviceType::Gpu) return {d};
    return {devices.front()};
  }
  if (selector == "all") return devices;
  std::vector<DeviceInfo> out;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const auto& d = devices[i];
    if (selector == d.selector() || selector == std::to_string(i) ||
        d.fingerprint.rfind(selector, 0) == 0 || util::contains_icase(d.name, selector))
      out.push_back(d);
  }
  if (out.empty()) {
    std::string known;
    for (const auto& d : devices) known += (known.empty() ? "" : ", ") + d.selector() + " " + d.name;
    fail_usage("no OpenCL device matches --device '" + selector + "' (devices: " + known + ")");
  }
  return out;
}

nlohmann::json to_json(const DeviceInfo& d) {
  return {
      {"selector", d.selector()},
      {"platform", d.platform_name},
      {"platform_version", d.platform_version},
      {"vendor", d.vendor},
      {"name", d.name},
      {"board_name", d.board_name},
      {"device_type", to_string(d.type)},
      {"driver_version", d.driver_version},
      {"opencl_version", d.opencl_version},
      {"opencl_c_version", d.opencl_c_version},
      {"compute_units", d.compute_units},
      {"max_clock_mhz", d.max_clock_mhz},
      {"global_mem_bytes", d.global_mem_bytes},
      {"local_mem_bytes", d.local_mem_bytes},
      {"max_alloc_bytes", d.max_alloc_bytes},
      {"image_support", d.image_support},
      {"image3d_max", {d.image3d_max[0], d.image3d_max[1], d.image3d_max[2]}},
      {"profiling", d.profiling},
      {"stream_processors", d.cores.stream_processors},
      {"stream_processor_rule", d.cores.rule},
      {"stream_processors_exact", d.cores.exact},
      {"fingerprint", d.fingerprint},
      {"fingerprint_rule", d.fingerprint_rule},
  };
}

}  // namespace volperf::device
