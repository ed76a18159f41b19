#pragma once
// One render configuration as a plain value. Its canonical JSON (sorted keys, every field present) is what
// the collector stores in the `configuration` table, and its hash is the FNV-1a of that JSON.
// The defaults are the comparison settings of the ray-caster issue (512x512, one sample per voxel,
// 90 degree vertical field of view, eye at twice the largest half-extent, ramp transfer function).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/transfer_function.hpp"

namespace volperf::scene {

enum class Mode { Dvr, Mip, Los, Iso };
enum class Sampling { Nearest, Trilinear };

std::string to_string(Mode mode);          // dvr, mip, los, iso
std::string to_string(Sampling sampling);  // nearest, trilinear
Mode parse_mode(const std::string& text);  // throws std::invalid_argument
Sampling parse_sampling(const std::string& text);

struct RenderConfig {
  Mode mode = Mode::Dvr;
  Sampling sampling = Sampling::Trilinear;
  TransferFunction tf = preset("ramp");
  int width = 512, height = 512;
  double step = 1.0;            // sample distance in voxels of the rendered (down-sampled) volume
  double rotate_x_deg = 0;      // orbit about the volume's x axis, applied first
  double rotate_y_deg = 0;      // then about the y axis
  double distance = 2.0;        // eye to volume centre, in units of the largest half-extent
  double fov_y_deg = 90;        // vertical field of view of the perspective camera
  bool ert = true;              // early ray termination
  double ert_threshold = 0.99;  // accumulated opacity that ends a DVR ray
  bool ess = true;              // empty-space skipping over the brick grid
  int brick_size = 16;          // voxels per brick edge
  double noise_threshold = 0;   // normalised values below it are treated as empty in every mode
  double iso_value = 0.5;       // normalised iso value (iso mode)
  bool shading = false;         // Blinn-Phong shading of DVR samples from the gradient
  int downsample = 1;           // render a volume averaged over downsample^3 blocks
  double los_scale = 1.0;       // line of sight: image = los_scale * sum(value * step) / largest dimension

  bool operator==(const RenderConfig&) const = default;
};

nlohmann::json to_json(const RenderConfig& config);
// Missing fields take their defaults; unknown fields and invalid values throw std::invalid_argument.
RenderConfig from_json(const nlohmann::json& j);
std::string canonical_json(const RenderConfig& config);  // compact, sorted keys
std::string config_hash(const RenderConfig& config);     // 16 hex digits
// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const RenderConfig& config);

}  // namespace volperf::scene
