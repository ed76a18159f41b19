#pragma once
// One collector per device per machine: two would time each other's kernels. The database itself is safe
// with several writers (WAL, busy timeout, short transactions); the device is what needs the lock.
#include <string>

namespace volperf::collect {

class DeviceLock {
 public:
  // Throws Error(Runtime) naming the lock file when another process holds it.
  DeviceLock(const std::string& fingerprint, const std::string& device_name);
  ~DeviceLock();
  DeviceLock(const DeviceLock&) = delete;
  DeviceLock& operator=(const DeviceLock&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace volperf::collect
