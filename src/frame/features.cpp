#include "frame/features.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace volperf::frame {

const std::array<std::string, feature_count>& feature_names() {
  static const std::array<std::string, feature_count> names = {
      "rot_x",     "rot_y",    "depth",      "footprint",   "alpha",           "thickness",
      "visible_fraction", "distance", "megapixels", "est_samples", "est_samples_ert", "est_brick_steps",
      "est_composited", "est_sample_spread", "est_samples_x", "est_samples_y", "est_samples_z",
      "est_samples_busiest"};
  return names;
}

int feature_index(const std::string& name) {
  const auto& n = feature_names();
  const auto it = std::find(n.begin(), n.end(), name);
  return it == n.end() ? -1 : int(it - n.begin());
}

ProbeResult FeatureProbe::compute(const scene::RenderConfig& c, const std::vector<std::uint8_t>& visible) {
  probe_.prepare(c);  // timed on its own (last_tf_us): it runs only on transfer-function changes
  const auto start = std::chrono::steady_clock::now();
  const scene::ProbeTotals t = probe_.trace(c, visible, nullptr, &ray_samples_);
  ProbeResult result;
  result.work = {t.rays, t.brick_steps};
  // Each probe ray stands for (width x height) / rays pixels of the frame.
  const double rays = double(t.rays), pixels = double(c.width) * c.height, per_ray = pixels / rays;
  const double hits = double(t.hits);
  std::size_t shown = 0;
  for (auto v : visible) shown += v;
  FeatureVector& f = result.features;
  f[RotX] = c.rotate_x_deg;
  f[RotY] = c.rotate_y_deg;
  f[Depth] = hits ? t.entry_exit / t.far / hits : 0;
  f[Footprint] = hits / rays;
  f[Alpha] = c.tf.average_alpha();
  f[Thickness] = hits ? t.thickness / t.far / hits : 0;
  f[VisibleFraction] = visible.empty() ? 0 : double(shown) / double(visible.size());
  f[Distance] = c.distance;
  f[Megapixels] = pixels / 1e6;
  f[EstSamples] = (t.visible_length / t.dt + t.entry_samples) * per_ray / 1e6;
  f[EstSamplesErt] = t.samples * per_ray / 1e6;
  f[EstBrickSteps] = t.bricks_visited * per_ray / 1e6;
  f[EstComposited] = t.composited * per_ray / 1e6;
  // One pixel of the frame spans t x 2 tan(fov / 2) / height world units at distance t.
  const double voxel = std::min({volume_.spacing[0], volume_.spacing[1], volume_.spacing[2]});
  f[EstSampleSpread] = t.sample_depth * (2 * t.tan_half_fov_y / c.height) / voxel * per_ray / 1e6;
  for (int a = 0; a < 3; ++a) f[EstSamplesX + a] = t.samples_along[std::size_t(a)] * per_ray / 1e6;
  const auto [pw, ph] = probe_.probe_size(c.width, c.height);
  f[EstSamplesBusiest] =
      scene::busiest_unit_cost(scene::group_costs(ray_samples_, pw, ph, c.width, c.height, schedule_), schedule_) * per_ray / 1e6;
  result.us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace volperf::frame
