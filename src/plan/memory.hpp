#pragma once
// Does a volume fit a GPU? The buffers volperf's ray caster (raycast.cl, the GPU path) keeps on the
// device for one volume and image, plus a fixed share of the card for everything else.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace volperf::plan {

// Share of a card's memory counted as usable: the rest is left to the driver, the OpenCL context, the
// display and other programs.
inline constexpr double usable_vram_share = 0.9;
inline constexpr int brick_size = 16;                    // the renderer's empty-space skipping grid
inline constexpr double transfer_function_bytes = 65536;  // upper bound of the 1D TF table (4096 x float4)

struct VolumeShape {
  double file_bytes = 0;
  std::optional<std::array<std::uint32_t, 3>> dims;
  std::optional<unsigned> bits;  // 8, 16 or 32 (float is mapped to uint16 on the device)
};

struct MemoryNeed {
  double volume = 0;   // voxels as the device stores them: uint8 1 byte, uint16 and float 2 bytes
  double bricks = 0;   // one visibility byte per 16^3 brick
  double image = 0;    // float4 per pixel (16 bytes)
  double transfer_function = transfer_function_bytes;
  double total() const { return volume + bricks + image + transfer_function; }
};

MemoryNeed memory_need(const VolumeShape& shape, int width, int height);

struct MemoryCheck {
  double needed_bytes = 0, usable_bytes = 0;
  bool fits = false;          // total need within usable_vram_share of the card
  bool single_alloc = true;   // the volume fits one allocation (known limit, else OpenCL's guaranteed quarter)
};

// `max_alloc_bytes`: the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE when measured; otherwise the OpenCL
// minimum, max(VRAM / 4, 128 MiB), which NVIDIA's drivers actually enforce.
MemoryCheck check_memory(const MemoryNeed& need, double vram_bytes, std::optional<double> max_alloc_bytes);

// SI sizes as the catalog uses them (GB = 1e9 bytes): "134.2 MB".
std::string format_size(double bytes);

}  // namespace volperf::plan
