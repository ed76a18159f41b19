#pragma once
// The one place that includes the OpenCL C++ bindings, so every file sees the same configuration
// (targets and exceptions are set by CMake).
#include <CL/opencl.hpp>
#include <string>

namespace volperf::device {
// "CL_INVALID_VALUE (-30)" for an OpenCL error code.
std::string cl_error_name(cl_int code);
}  // namespace volperf::device
