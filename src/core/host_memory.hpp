#pragma once
// How much memory this machine can give a process now, for refusing an allocation that cannot succeed
// before it is tried (a bad_alloc names nothing).
#include <cstddef>

namespace volperf::host {

// MemAvailable from /proc/meminfo, else physical memory, and at most the address-space limit (RLIMIT_AS);
// 0 when none is known.
double available_memory_bytes();

// The process's peak resident memory so far: VmHWM of /proc/self/status (0 where unknown). Not getrusage's
// ru_maxrss, which read a gigabyte more than VmHWM ever showed for a render that probed its paths, nor
// `time -f %M`, which also counts children (the OpenCL runtime forks a linker while the volume is resident).
double peak_resident_bytes();

// Asks the kernel to back [data, data + bytes) with transparent huge pages (madvise MADV_HUGEPAGE, on the
// 2 MiB-aligned part), before the memory is first touched. The first touch of fresh memory is what a
// gigabyte-sized buffer costs most: on this project's VM 2.2 s per GiB with 4 KiB pages, 1.2 s with huge
// pages. Does nothing where the kernel has no huge pages.
void advise_huge_pages(void* data, std::size_t bytes);

// `bytes` of memory aligned to 2 MiB and advised as above, not touched yet; freed with free_huge. Throws
// std::bad_alloc when there is none.
void* allocate_huge(std::size_t bytes);
void free_huge(void* data);

}  // namespace volperf::host
