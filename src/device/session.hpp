#pragma once
// A context and profiling queue on one device, with programs built from embedded kernel sources and
// cached per (sources, options) for the life of the session.
#include <map>
#include <string>
#include <vector>

#include "device/discovery.hpp"

namespace volperf::device {

class Session {
 public:
  explicit Session(const DeviceInfo& info);

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::Device& device() { return device_; }
  cl::CommandQueue& queue() { return queue_; }
  bool profiling() const { return profiling_; }

  // Builds the concatenation of the embedded files (e.g. {"kernels/common.h", "kernels/raycast.cl"})
  // with the given options. A build failure throws Error(Runtime) with the build log.
  cl::Program& program(const std::vector<std::string>& files, const std::string& options = "");

 private:
  DeviceInfo info_;
  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  bool profiling_ = false;
  std::map<std::string, cl::Program> programs_;
};

// Hash of every embedded kernel source: part of each run's provenance.
std::string kernel_source_hash();

// Seconds between the START and END profiling timestamps of a finished event.
double event_seconds(const cl::Event& event);

}  // namespace volperf::device
