#pragma once
// 1D RGBA transfer function over the volume's normalised value range 0..1: piecewise linear between
// control points, constant outside them. Alpha is opacity per voxel length; the renderer corrects it
// for the step size.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace volperf::scene {

struct ControlPoint {
  double value = 0;  // 0..1 of the value range (uint8 / 255, uint16 / 65535)
  double r = 0, g = 0, b = 0, a = 0;
  bool operator==(const ControlPoint&) const = default;
};

struct Rgba {
  double r = 0, g = 0, b = 0, a = 0;
};

class TransferFunction {
 public:
  TransferFunction() = default;
  // Points sorted by non-decreasing value (two points at one value make a step). Throws
  // std::invalid_argument with the reason when the points are not a valid transfer function.
  TransferFunction(std::string name, std::vector<ControlPoint> points);

  const std::string& name() const { return name_; }
  const std::vector<ControlPoint>& points() const { return points_; }

  Rgba evaluate(double value) const;
  double average_alpha() const;  // mean alpha over the value range 0..1 (exact for piecewise linear)
  bool operator==(const TransferFunction& o) const { return points_ == o.points_; }

  // The table the kernels read at the nearest entry: `size` entries at value i / (size - 1), colour
  // premultiplied by alpha, alpha corrected for a step of `step_voxels` (1 - (1 - a)^step).
  std::vector<float> kernel_table(int size, double step_voxels) const;

  nlohmann::json to_json() const;  // {"name": ..., "points": [[value, r, g, b, a], ...]}
  static TransferFunction from_json(const nlohmann::json& j);  // throws std::invalid_argument

 private:
  std::string name_;
  std::vector<ControlPoint> points_;
};

// Table size the kernels use: a nearest-entry lookup is then within half of 1/4095 of the sample value,
// which keeps the table within 5e-4 of the exact piecewise-linear function for the presets (slopes < 2).
inline constexpr int kernel_table_size = 4096;

std::vector<std::string> preset_names();  // ramp, bone, soft, highlight, opaque
bool is_preset(const std::string& name);
TransferFunction preset(const std::string& name);  // throws std::invalid_argument for unknown names

// Reads a transfer-function file through the CSV reader (format in docs/ray-caster.md: rows "value,r,g,b,a",
// '#' comments, an optional header line). Throws Error(Input) naming the file and line on any problem.
TransferFunction load_transfer_function(const std::string& path);
// A preset name or a file path.
TransferFunction resolve_transfer_function(const std::string& preset_or_file);

}  // namespace volperf::scene
