#include "scene/config.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include "core/util.hpp"

namespace volperf::scene {

std::string to_string(Mode m) {
  switch (m) {
    case Mode::Dvr: return "dvr";
    case Mode::Mip: return "mip";
    case Mode::Los: return "los";
    default: return "iso";
  }
}

std::string to_string(Sampling s) { return s == Sampling::Nearest ? "nearest" : "trilinear"; }

Mode parse_mode(const std::string& t) {
  for (Mode m : {Mode::Dvr, Mode::Mip, Mode::Los, Mode::Iso})
    if (t == to_string(m)) return m;
  throw std::invalid_argument("unknown mode '" + t + "' (dvr, mip, los, iso)");
}

Sampling parse_sampling(const std::string& t) {
  for (Sampling s : {Sampling::Nearest, Sampling::Trilinear})
    if (t == to_string(s)) return s;
  throw std::invalid_argument("unknown sampling '" + t + "' (nearest, trilinear)");
}

nlohmann::json to_json(const RenderConfig& c) {
  return {{"mode", to_string(c.mode)},
          {"sampling", to_string(c.sampling)},
          {"tf", c.tf.to_json()},
          {"width", c.width},
          {"height", c.height},
          {"step", c.step},
          {"rotate_x_deg", c.rotate_x_deg},
          {"rotate_y_deg", c.rotate_y_deg},
          {"distance", c.distance},
          {"fov_y_deg", c.fov_y_deg},
          {"ert", c.ert},
          {"ert_threshold", c.ert_threshold},
          {"ess", c.ess},
          {"brick_size", c.brick_size},
          {"noise_threshold", c.noise_threshold},
          {"iso_value", c.iso_value},
          {"shading", c.shading},
          {"downsample", c.downsample},
          {"los_scale", c.los_scale}};
}

namespace {

template <class T>
void read(const nlohmann::json& j, const char* key, T& out) {
  if (!j.contains(key)) return;
  const auto& v = j[key];
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw std::invalid_argument(std::string(key) + " must be true or false");
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw std::invalid_argument(std::string(key) + " must be an integer");
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw std::invalid_argument(std::string(key) + " must be a number");
  } else {
    if (!v.is_string()) throw std::invalid_argument(std::string(key) + " must be a string");
  }
  out = v.get<T>();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void validate(const RenderConfig& c) {
  require(c.width >= 1 && c.width <= 16384 && c.height >= 1 && c.height <= 16384, "image size must be 1..16384 pixels");
  require(std::isfinite(c.step) && c.step >= 0.01 && c.step <= 64, "step must be 0.01..64 voxels");
  require(std::isfinite(c.rotate_x_deg) && std::isfinite(c.rotate_y_deg), "rotation must be finite");
  require(std::isfinite(c.distance) && c.distance > 0 && c.distance <= 1000, "distance must be in (0, 1000]");
  require(std::isfinite(c.fov_y_deg) && c.fov_y_deg >= 1 && c.fov_y_deg <= 170, "fov_y_deg must be 1..170");
  require(c.ert_threshold > 0 && c.ert_threshold <= 1, "ert_threshold must be in (0, 1]");
  require(c.brick_size >= 2 && c.brick_size <= 256, "brick_size must be 2..256");
  require(c.noise_threshold >= 0 && c.noise_threshold <= 1, "noise_threshold must be 0..1");
  require(c.iso_value >= 0 && c.iso_value <= 1, "iso_value must be 0..1");
  require(c.downsample == 1 || c.downsample == 2 || c.downsample == 4 || c.downsample == 8, "downsample must be 1, 2, 4 or 8");
  require(std::isfinite(c.los_scale) && c.los_scale > 0, "los_scale must be positive");
}

RenderConfig from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("render configuration must be a JSON object");
  static const std::set<std::string> known = {"mode", "sampling", "tf", "width", "height", "step", "rotate_x_deg",
                                              "rotate_y_deg", "distance", "fov_y_deg", "ert", "ert_threshold", "ess",
                                              "brick_size", "noise_threshold", "iso_value", "shading", "downsample",
                                              "los_scale"};
  for (const auto& [key, value] : j.items())
    if (!known.count(key)) throw std::invalid_argument("unknown render configuration field '" + key + "'");
  RenderConfig c;
  std::string mode = to_string(c.mode), sampling = to_string(c.sampling);
  read(j, "mode", mode);
  read(j, "sampling", sampling);
  c.mode = parse_mode(mode);
  c.sampling = parse_sampling(sampling);
  if (j.contains("tf")) c.tf = TransferFunction::from_json(j["tf"]);
  read(j, "width", c.width);
  read(j, "height", c.height);
  read(j, "step", c.step);
  read(j, "rotate_x_deg", c.rotate_x_deg);
  read(j, "rotate_y_deg", c.rotate_y_deg);
  read(j, "distance", c.distance);
  read(j, "fov_y_deg", c.fov_y_deg);
  read(j, "ert", c.ert);
  read(j, "ert_threshold", c.ert_threshold);
  read(j, "ess", c.ess);
  read(j, "brick_size", c.brick_size);
  read(j, "noise_threshold", c.noise_threshold);
  read(j, "iso_value", c.iso_value);
  read(j, "shading", c.shading);
  read(j, "downsample", c.downsample);
  read(j, "los_scale", c.los_scale);
  validate(c);
  return c;
}

std::string canonical_json(const RenderConfig& c) { return to_json(c).dump(); }

std::string config_hash(const RenderConfig& c) { return util::hex64(util::fnv1a64(canonical_json(c))); }

}  // namespace volperf::scene
