#pragma once
// Which volumes a collection times together. Within a group every round visits each configuration of every
// volume (render/rounds.hpp), so the load a shared host puts on the device for seconds or minutes (another
// process's compile or benchmark) reaches all of them alike. Timed one after another, whole volumes landed
// in slow or fast spells: the same volume's mean differed 2-3x between collections minutes apart on the
// 2-vCPU development machine (docs/measurements.md), which no cross-volume model can see through. A group
// holds consecutive volumes while their voxels together stay within a limit, so large sets still fit the
// device and host memory: one volume above the limit is a group of its own, timed as before.
#include <cstdint>
#include <vector>

namespace volperf::collect {

// Consecutive groups of the indices 0 .. bytes.size() - 1, each summing to at most `limit` bytes (a single
// larger volume alone). Every index appears once, in order.
std::vector<std::vector<std::size_t>> interleave_groups(const std::vector<std::uint64_t>& bytes, std::uint64_t limit);

// The limit for a device: a quarter of its global memory (the layouts, bricks and images of every member
// stay resident at once), at most 1 GiB of voxels (host memory holds them too).
std::uint64_t interleave_limit_bytes(std::uint64_t global_mem_bytes);

}  // namespace volperf::collect
