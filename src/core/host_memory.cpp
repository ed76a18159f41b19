#include "core/host_memory.hpp"

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#include <fstream>
#include <sstream>
#include <string>

namespace volperf::host {

namespace {

// The bytes of a "Key:  N kB" line of a /proc file, or 0.
double kib_field(const char* path, const std::string& key) {
  std::ifstream file(path);
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream fields(line);
    std::string name;
    double kib = 0;
    if (fields >> name >> kib && name == key) return kib * 1024;
  }
  return 0;
}

}  // namespace

double available_memory_bytes() {
  double available = kib_field("/proc/meminfo", "MemAvailable:");
  if (!(available > 0)) {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    available = pages > 0 && page > 0 ? double(pages) * double(page) : 0;
  }
  // An address-space limit (ulimit -v, prlimit --as) bounds what this process can allocate, whatever is free.
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      (available <= 0 || double(limit.rlim_cur) < available))
    available = double(limit.rlim_cur);
  return available;
}

double peak_resident_bytes() { return kib_field("/proc/self/status", "VmHWM:"); }

void advise_huge_pages(void* data, std::size_t bytes) {
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + huge - 1) & ~(huge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(huge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: failure is harmless
}

void* allocate_huge(std::size_t bytes) {
  void* p = nullptr;
  if (posix_memalign(&p, std::size_t(2) << 20, bytes ? bytes : 1) != 0) throw std::bad_alloc();
  advise_huge_pages(p, bytes);
  return p;
}

void free_huge(void* data) { std::free(data); }

}  // namespace volperf::host
