#include "device/session.hpp"

#include "core/error.hpp"
#include "core/util.hpp"
#include "resources/resources.hpp"

namespace volperf::device {

Session::Session(const DeviceInfo& info) : info_(info), device_(info.handle) {
  try {
    context_ = cl::Context(device_);
    profiling_ = info.profiling;
    queue_ = cl::CommandQueue(context_, device_, profiling_ ? CL_QUEUE_PROFILING_ENABLE : 0);
  } catch (const cl::Error& e) {
    throw Error(ErrorKind::NoDevice, "cannot open OpenCL device " + info.selector() + " '" + info.name +
                                         "': " + e.what() + " " + cl_error_name(e.err()));
  }
}

cl::Program& Session::program(const std::vector<std::string>& files, const std::string& options) {
  std::string key = options;
  for (const auto& f : files) key += "|" + f;
  if (auto it = programs_.find(key); it != programs_.end()) return it->second;

  std::string source;
  for (const auto& f : files) {
    source += "#line 1 \"" + f + "\"\n";
    source += resources::get(f);
    source += "\n";
  }
  cl::Program program(context_, source);
  try {
    program.build({device_}, options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
    } catch (const cl::Error&) {
    }
    std::string first = files.empty() ? std::string("program") : files.back();
    throw Error(ErrorKind::Runtime, first + ": OpenCL build failed on '" + info_.name + "' (" +
                                        cl_error_name(e.err()) + ") with options '" + options + "':\n" + log);
  }
  return programs_.emplace(key, std::move(program)).first->second;
}

std::string kernel_source_hash() {
  std::uint64_t h = util::fnv1a64("");
  for (const auto& path : resources::list("kernels/")) {
    h = util::fnv1a64(path, h);
    h = util::fnv1a64(resources::get(path), h);
  }
  return util::hex64(h);
}

double event_seconds(const cl::Event& event) {
  const cl_ulong start = event.getProfilingInfo<CL_PROFILING_COMMAND_START>();
  const cl_ulong end = event.getProfilingInfo<CL_PROFILING_COMMAND_END>();
  return double(end - start) * 1e-9;
}

std::string cl_error_name(cl_int code) {
  switch (code) {
#define CASE(x) \
  case x: return #x " (" + std::to_string(x) + ")";
    CASE(CL_SUCCESS)
    CASE(CL_DEVICE_NOT_FOUND)
    CASE(CL_DEVICE_NOT_AVAILABLE)
    CASE(CL_COMPILER_NOT_AVAILABLE)
    CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    CASE(CL_OUT_OF_RESOURCES)
    CASE(CL_OUT_OF_HOST_MEMORY)
    CASE(CL_PROFILING_INFO_NOT_AVAILABLE)
    CASE(CL_BUILD_PROGRAM_FAILURE)
    CASE(CL_INVALID_VALUE)
    CASE(CL_INVALID_DEVICE)
    CASE(CL_INVALID_CONTEXT)
    CASE(CL_INVALID_COMMAND_QUEUE)
    CASE(CL_INVALID_MEM_OBJECT)
    CASE(CL_INVALID_IMAGE_SIZE)
    CASE(CL_INVALID_BUILD_OPTIONS)
    CASE(CL_INVALID_PROGRAM)
    CASE(CL_INVALID_KERNEL_NAME)
    CASE(CL_INVALID_KERNEL_ARGS)
    CASE(CL_INVALID_ARG_INDEX)
    CASE(CL_INVALID_ARG_VALUE)
    CASE(CL_INVALID_ARG_SIZE)
    CASE(CL_INVALID_WORK_DIMENSION)
    CASE(CL_INVALID_WORK_GROUP_SIZE)
    CASE(CL_INVALID_WORK_ITEM_SIZE)
    CASE(CL_INVALID_GLOBAL_WORK_SIZE)
    CASE(CL_INVALID_EVENT)
    CASE(CL_INVALID_OPERATION)
    CASE(CL_INVALID_BUFFER_SIZE)
    CASE(CL_INVALID_PLATFORM)
#undef CASE
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR (-1001)";
    default: return "OpenCL error " + std::to_string(code);
  }
}

}  // namespace volperf::device
