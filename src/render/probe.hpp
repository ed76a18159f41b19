#pragma once
// The start-up probe that picks a device's kernel variant and volume path by measurement: every candidate
// (packet or scalar kernel x plain, pairs or image, as the device and voxel type allow) renders the same
// small frame, and the fastest by its minimum kernel time is kept (the device type's default unless
// another candidate is at least 10 % faster). The choice and the timings go into the
// run's provenance, so timings of different paths are never mixed unknowingly.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/renderer.hpp"

namespace volperf::render {

struct PathCandidate {
  int packet = 0;  // Renderer::packet
  VolumePath path = VolumePath::Plain;
  double min_ms = 0;  // fastest probe frame; 0 with an error
  std::string error;  // why the candidate could not render (e.g. no 3D image of this size)
};

// A volume beyond this many stored bytes is probed on a central crop of at most probe_crop_edge voxels per
// axis (16 MiB at uint8), whose choice it takes. On a 1024^3 cloud the crop chose what full frames confirm
// (plain: 23.6 ms against 28.1 ms for pairs at 512x512), where probing the whole volume had chosen pairs.
inline constexpr std::uint64_t probe_volume_bytes = std::uint64_t(256) << 20;
inline constexpr std::uint32_t probe_crop_edge = 256;

struct PathChoice {
  int packet = 0;
  VolumePath path = VolumePath::Plain;
  std::string how;  // "probe", "requested" or "default"
  std::string probe_volume;  // what the probe rendered when not the volume itself ("central 256x256x256 crop ...")
  std::vector<PathCandidate> candidates;
  nlohmann::json to_json() const;
};

// The candidates for this device and volume, in a fixed order.
std::vector<PathCandidate> path_candidates(const device::DeviceInfo& info, volume::ValueType storage);

// Times each candidate on `config` (a large volume: on its crop, above) at (at most) probe_size x probe_size pixels: one warm-up frame each, then
// `rounds` rounds of one frame per candidate (alternating, so host load touches all alike), the fastest
// frame per candidate. Sets the renderer's packet and path to the choice and drops the other layouts.
PathChoice probe_paths(Renderer& renderer, const RenderConfig& config, int probe_size = 128, int rounds = 5);

// What the renderer uses for `config` without a probe (how = "requested" when packet or path were set).
PathChoice current_path(const Renderer& renderer, const RenderConfig& config);

}  // namespace volperf::render
