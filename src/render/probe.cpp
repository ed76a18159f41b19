#include "render/probe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "scene/work_split.hpp"

namespace volperf::render {

nlohmann::json PathChoice::to_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : candidates) {
    nlohmann::json j = {{"variant", c.packet ? "packet" : "scalar"}, {"volume_path", render::to_string(c.path)}};
    if (c.error.empty()) j["min_ms"] = c.min_ms;
    else j["error"] = c.error;
    list.push_back(j);
  }
  nlohmann::json j = {{"variant", packet ? "packet" : "scalar"}, {"volume_path", render::to_string(path)}, {"how", how}, {"probe", list}};
  if (!probe_volume.empty()) j["probe_volume"] = probe_volume;
  return j;
}

std::vector<PathCandidate> path_candidates(const device::DeviceInfo& info, volume::ValueType storage) {
  std::vector<PathCandidate> out;
  if (info.type == device::DeviceType::Cpu) {
    if (storage == volume::ValueType::UInt8) out.push_back({16, VolumePath::Pairs, 0, {}});
    out.push_back({16, VolumePath::Plain, 0, {}});
  }
  out.push_back({0, VolumePath::Plain, 0, {}});
  if (info.image_support) out.push_back({0, VolumePath::Image, 0, {}});
  return out;
}

PathChoice probe_paths(Renderer& r, const RenderConfig& config, int probe_size, int rounds) {
  const volume::Volume& rendered = r.rendered_volume(config.downsample);
  if (rendered.storage_bytes() > probe_volume_bytes) {
    // Every candidate's layout of a large volume at once (a 1 GiB uint8 volume: 2 GiB of pairs, 1 GiB plain,
    // 1 GiB as an image) would cost more memory and set-up than the frames: the probe renders a central crop
    // of at most probe_crop_edge voxels per axis instead, and its choice is the volume's.
    scene::SplitPart crop;
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t n = rendered.dims[a], edge = std::min(n, probe_crop_edge);
      crop.lo[a] = (n - edge) / 2;
      crop.hi[a] = crop.lo[a] + edge - 1;
    }
    const volume::Volume part = scene::extract_part(rendered, crop);
    Renderer cropped(r.session(), part);
    cropped.packet = r.packet;
    cropped.path = r.path;
    RenderConfig c = config;
    c.downsample = 1;  // the crop is of the rendered level already
    PathChoice choice = probe_paths(cropped, c, probe_size, rounds);
    const auto d = part.dims;
    choice.probe_volume = "central " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) +
                          " crop (the volume exceeds " + std::to_string(probe_volume_bytes >> 20) + " MiB)";
    r.packet = choice.packet;
    r.path = choice.path;
    r.release_other_paths(choice.path);
    return choice;
  }
  const int frames = rounds;
  RenderConfig c = config;
  c.width = std::min(c.width, probe_size);
  c.height = std::min(c.height, probe_size);
  PathChoice choice;
  choice.how = "probe";
  choice.candidates = path_candidates(r.session().info(), r.rendered_volume(c.downsample).storage);
  // Warm-up (kernel build, layout upload) of each candidate, then rounds of one frame per candidate, so a
  // spell of host load touches every candidate alike; each keeps its fastest frame.
  auto use = [&](const PathCandidate& cand) {
    r.packet = cand.packet;
    r.path = cand.path;
  };
  auto attempt = [&](PathCandidate& cand, const RenderConfig& fc) {
    try {
      use(cand);
      return r.render(fc).kernel_ms;
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::Runtime && e.kind() != ErrorKind::Input) throw;
      cand.error = e.what();
    } catch (const cl::Error& e) {
      cand.error = std::string(e.what()) + " (" + device::cl_error_name(e.err()) + ")";
    }
    return 0.0;
  };
  for (auto& cand : choice.candidates) {
    use(cand);
    if (r.volume_path(c) != cand.path || r.packet_width(c) != cand.packet) cand.error = "not available for this configuration";
    else attempt(cand, c);
    cand.min_ms = std::numeric_limits<double>::infinity();
  }
  for (int f = 0; f < frames; ++f)
    for (auto& cand : choice.candidates) {
      if (!cand.error.empty()) continue;
      RenderConfig fc = c;
      fc.rotate_y_deg += f;
      const double ms = attempt(cand, fc);
      if (cand.error.empty()) cand.min_ms = std::min(cand.min_ms, ms);
    }
  // The device type's default (CPU: packet + pairs for uint8, else scalar + plain) is kept unless another
  // candidate is faster by kProbeMargin: on a loaded host a few small frames cannot tell closer timings
  // apart, and a wrong switch to a layout with more gathers costs more than the margin.
  constexpr double kProbeMargin = 0.9;
  r.packet = -1;
  r.path.reset();
  const int default_packet = r.packet_width(c);
  const VolumePath default_path = r.volume_path(c);
  double best = std::numeric_limits<double>::infinity(), default_ms = best;
  for (auto& cand : choice.candidates) {
    if (!cand.error.empty()) {
      cand.min_ms = 0;
      continue;
    }
    if (cand.packet == default_packet && cand.path == default_path) default_ms = cand.min_ms;
    if (cand.min_ms < best) best = cand.min_ms, choice.packet = cand.packet, choice.path = cand.path;
  }
  if (std::isfinite(default_ms) && best > kProbeMargin * default_ms) choice.packet = default_packet, choice.path = default_path;
  if (!std::isfinite(best)) throw Error(ErrorKind::Runtime, "no kernel variant could render the probe frame");
  r.packet = choice.packet;
  r.path = choice.path;
  r.release_other_paths(choice.path);
  return choice;
}

PathChoice current_path(const Renderer& r, const RenderConfig& config) {
  PathChoice choice;
  choice.packet = r.packet_width(config);
  choice.path = r.volume_path(config);
  choice.how = r.packet >= 0 || r.path ? "requested" : "default";
  return choice;
}

}  // namespace volperf::render
