// The work-based unseen-volume model fitted per configuration: the sampling density of a frame
// (core/footprint.hpp), the frames the dataset reads from a collection, and a fit that sees through the
// volume means.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "core/footprint.hpp"
#include "model/dataset.hpp"
#include "model/model.hpp"
#include "model/validate.hpp"

using namespace volperf;

TEST_CASE("voxels per pixel: the orbit camera's pixel footprint at the centre, in closed form", "[work]") {
  // 65^3, unit spacing: half-extent 32; a 90 degree field of view at 2 half-extents spans 2 x 64 = 128
  // world units over 64 rows, 2 voxels a pixel.
  CHECK(voxels_per_pixel({65, 65, 65}, {1, 1, 1}, 90, 2, 64) == Approx(2.0).epsilon(1e-12));
  CHECK(voxels_per_pixel({65, 65, 65}, {1, 1, 1}, 90, 2, 256) == Approx(0.5).epsilon(1e-12));
  // Down-sampled by 2: 33 voxels of size 2, the same half-extent, half the voxels a pixel.
  CHECK(voxels_per_pixel({65, 65, 65}, {1, 1, 1}, 90, 2, 64, 2) == Approx(1.0).epsilon(1e-12));
  // Anisotropic spacing: the mean over the axes of the pixel over each axis's voxel size (he = 0.5 x 64 x 2).
  CHECK(voxels_per_pixel({65, 65, 65}, {1, 1, 2}, 90, 2, 64) == Approx((4.0 + 4.0 + 2.0) / 3).epsilon(1e-12));
  CHECK(std::isnan(voxels_per_pixel({65, 65, 0}, {1, 1, 1}, 90, 2, 64)));
  CHECK(std::isnan(voxels_per_pixel({65, 65, 65}, {1, 1, 1}, 90, 2, 0)));
}

namespace {

// One device and six volumes of five frames each whose time is exactly
//   0.2 + 1e-6 rays + 3e-7 samples x voxels_per_pixel:
// a sample costs three times more in a sparse view (vpp 1.5) than in a dense one (vpp 0.5). The volumes
// mix dense and sparse frames in different proportions, so their mean work does not say which.
model::Dataset sparse_sample_data() {
  model::Dataset d;
  model::Device dev;
  dev.key = "dev";
  dev.name = "device";
  d.devices.push_back(dev);
  for (int v = 0; v < 6; ++v) {
    model::Workload w;
    w.name = "v" + std::to_string(v);
    w.family = "volume";
    w.source = "collected";
    model::Observation o{0, v, 0, {}};
    for (int f = 0; f < 5; ++f) {
      model::FrameWork fr;
      fr.rays = 1e5 * (1 + (v + f) % 3);
      fr.samples = 1e6 * (1 + (3 * v + 2 * f) % 7);
      fr.bricks_visited = 1e4 * (1 + (v * f) % 4);
      fr.working_set_bytes = 1e6;
      fr.voxels_per_pixel = ((v + 2 * f) % 5 < v % 3 + 1) ? 1.5 : 0.5;
      fr.pixels = 65536;
      fr.ms = 0.2 + 1e-6 * fr.rays + 3e-7 * fr.samples * fr.voxels_per_pixel;
      o.frames.push_back(fr);
      w.frames.push_back(fr);
      w.frames.back().ms = model::missing;
      w.rays = (std::isnan(w.rays) ? 0 : w.rays) + fr.rays / 5;
      w.samples = (std::isnan(w.samples) ? 0 : w.samples) + fr.samples / 5;
      o.time_ms += fr.ms / 5;
    }
    w.working_set = 1e6;
    d.workloads.push_back(w);
    d.rows.push_back(o);
  }
  return d;
}

}  // namespace

TEST_CASE("work-rates per frame: a sample's cost that depends on the view is predicted exactly", "[work]") {
  const auto data = sparse_sample_data();
  const auto v = model::cross_validate("work-rates", data, model::Scheme::UnseenVolume);
  REQUIRE(v.summary.applicable);
  CHECK(v.summary.predicted == data.rows.size());
  CHECK(v.summary.median_rel_error < 1e-6);
  for (const auto& f : v.folds) CHECK(std::find(f.kept.begin(), f.kept.end(), "samples*vpp") != f.kept.end());

  // The same rows without their frames: the fit on volume means cannot tell dense from sparse samples.
  auto means = data;
  for (auto& o : means.rows) o.frames.clear();
  for (auto& w : means.workloads) w.frames.clear();
  const auto m = model::cross_validate("work-rates", means, model::Scheme::UnseenVolume);
  REQUIRE(m.summary.applicable);
  CHECK(m.summary.median_rel_error > 0.02);
}

TEST_CASE("work-rates per frame: a refit without a volume never sees that volume's frames", "[work]") {
  const auto data = sparse_sample_data();
  for (int held = 0; held < int(data.workloads.size()); ++held) {
    auto changed = data;
    for (auto& f : changed.rows[std::size_t(held)].frames) f.ms *= 300, f.samples *= 1000, f.voxels_per_pixel *= 9;
    changed.rows[std::size_t(held)].time_ms *= 300;
    std::vector<std::size_t> train;
    for (std::size_t r = 0; r < data.rows.size(); ++r)
      if (data.rows[r].workload != held) train.push_back(r);
    auto a = model::make_model("work-rates"), b = model::make_model("work-rates");
    a->fit(data, train, {model::Scheme::UnseenVolume});
    b->fit(changed, train, {model::Scheme::UnseenVolume});
    CHECK(a->kept_features() == b->kept_features());
    for (const auto& w : data.workloads) CHECK(a->predict_ms(data.devices[0], w) == b->predict_ms(data.devices[0], w));
    // A workload without frames gets no per-frame answer (a mean has no sampling density).
    auto bare = data.workloads[std::size_t(held)];
    bare.frames.clear();
    CHECK(std::isnan(a->predict_ms(data.devices[0], bare)));
  }
}
