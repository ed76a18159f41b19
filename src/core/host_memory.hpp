#pragma once
// How much memory this machine can give a process now, for refusing an allocation that cannot succeed
// before it is tried (a bad_alloc names nothing).
namespace volperf::host {

// MemAvailable from /proc/meminfo, else physical memory; 0 when neither is known.
double available_memory_bytes();

}  // namespace volperf::host
