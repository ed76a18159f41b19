#include "collect/device_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "core/util.hpp"

namespace volperf::collect {

DeviceLock::DeviceLock(const std::string& fingerprint, const std::string& device_name) {
  const char* dir = std::getenv("VOLPERF_LOCK_DIR");
  const std::filesystem::path base = dir && *dir ? dir : std::filesystem::temp_directory_path();
  path_ = (base / ("volperf-device-" + util::hex64(util::fnv1a64(fingerprint)) + ".lock")).string();
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0)
    throw Error(ErrorKind::Runtime, path_ + ": cannot create the device lock: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw Error(ErrorKind::Runtime, path_ + ": another volperf collection is measuring '" + device_name +
                                        "' now; a second one would disturb its timings (wait for it, or stop it)");
  }
}

DeviceLock::~DeviceLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock; the file stays for the next run
}

}  // namespace volperf::collect
