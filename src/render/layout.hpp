#pragma once
// How the ray-casting kernels read a volume: its device layout ("volume path"). Each path is a trade of
// device memory against work per sample, so the one a run used is recorded with it (render --json,
// the collector's config_result.volume_path) and timings of different paths are told apart.
//   plain  the voxels as stored: 1 (uint8) or 2 (uint16) bytes per voxel; the packet kernel gathers a
//          voxel and its +x neighbour per 32-bit word, 4 gathers per trilinear sample.
//   pairs  uint8 only, packet kernel only: 2 bytes per voxel, each 16-bit word a voxel and its +y
//          neighbour, so one unaligned 32-bit word is a slice's 2x2 footprint: 2 gathers per sample.
//   image  scalar kernel only, on devices with image support: a 3D image (R, unorm8/unorm16) read
//          through the texture units with the sampler's filtering; 1 or 2 bytes per voxel.
#include <cstdint>
#include <string>
#include <vector>

#include "device/session.hpp"
#include "scene/transfer_function.hpp"
#include "volume/volume.hpp"

namespace volperf::render {

enum class VolumePath { Plain, Pairs, Image };

std::string to_string(VolumePath path);               // plain, pairs, image
VolumePath parse_volume_path(const std::string& text);  // throws std::invalid_argument
// Device bytes per voxel of a path for a voxel type (buffers add 8 bytes of padding in all).
int bytes_per_voxel(VolumePath path, volume::ValueType storage);

// The voxels as stored plus 8 zero bytes, so a 32-bit word read at the last voxel stays in the buffer.
cl::Buffer upload_plain(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);
// uint8 y-pairs: word i = voxel i | voxel (x, min(y + 1, ny - 1), z) << 8, plus padding.
cl::Buffer upload_pairs(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);
// The transfer-function table a kernel reads: float RGBA (4 per entry), or packed as one 64-bit word per
// entry (unorm16, R in the low bits) with `floor`, the value below which every entry read is transparent
// (entry(s) = round(s * (n - 1)) < first opaque entry  <=>  s < (first - 0.5) / (n - 1); -1 if none is).
struct TfTable {
  std::vector<float> rgba;
  std::vector<cl_ulong> packed;
  float floor = -1;
  const void* data() const { return packed.empty() ? static_cast<const void*>(rgba.data()) : packed.data(); }
  std::size_t bytes() const { return packed.empty() ? rgba.size() * sizeof(float) : packed.size() * sizeof(cl_ulong); }
};
TfTable kernel_tf_table(std::vector<float> rgba, bool packed);

// How the packet kernel reads the transfer function in DVR (recorded as the configuration result's
// tf_path): `table`, the entries above; `segments`, no table but the piecewise-linear function itself,
// evaluated per sample from its segments and steps (a few vector operations per segment instead of the
// table's gather). The function is the same; the image differs from the table's by the table's own
// rounding (nearest of 4096 entries, unorm16).
enum class TfPath { Table, Segments };
std::string to_string(TfPath path);             // table, segments
TfPath parse_tf_path(const std::string& text);  // throws std::invalid_argument

// The transfer function as the kernel evaluates it on the segments path: per channel (r, g, b, a) its value
// at the first control point plus terms d * max(s' - k, 0) (where the channel's slope changes by d at knot
// k; s' is the value clamped to the control points' range, so the function is constant beyond them) and
// d * (s >= k) (a step of d at k). Which terms each channel has is compiled into the kernel
// (build_options: a few distinct shapes in any sequence); their numbers are two by-value float16 kernel
// arguments (the renderer also uploads them as the transfer-function buffer, which the kernel then does
// not read; memory() counts it): values = r, g, b, a at the first point, the first and last point's
// value, the knots, the coefficients.
// `floor`: the value below which the opacity is zero (-1 if it never is, 2 if it always is), as TfTable's.
// Colour is premultiplied by the kernel, as in the table.
struct TfSegments {
  std::vector<float> values;
  int knots = 0;  // distinct knots above the first value (hinges the kernel computes)
  int terms = 0;  // terms over all four channels
  std::string options;  // -D TF_SEGMENTS -D TF_HINGES=H(1,6)... -D TF_R=T(0,9)... (no spaces in a value)
  float floor = -1;
};
TfSegments kernel_tf_segments(const scene::TransferFunction& tf);
// What the segments path takes: the numbers (6 + knots + terms) as two float16 arguments, and at most 6
// knots, as far as it was measured: even there (6 knots, 20 terms) the segments were faster than the table
// on the PoCL CPU device, so any function within both limits takes them (docs/ray-caster-performance.md).
// A longer function reads the table.
inline constexpr int max_kernel_tf_knots = 6;
inline constexpr std::size_t kernel_tf_values = 32;
cl::Image3D upload_image(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);

}  // namespace volperf::render
