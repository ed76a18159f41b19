// A torso-like phantom: a body ellipsoid with a skin layer and textured soft tissue, two air-filled
// lungs, organs, a segmented spine and two dense bones, all in air with noise below the default noise
// threshold. About 80 % of the voxels are air, much of it in whole empty bricks, like a clinical CT.
#include "volume/phantom.hpp"

#include <cmath>

#include "volume/noise.hpp"

namespace volperf::volume::detail {

namespace {
constexpr double air_noise = 0.03;  // below default_noise_threshold (0.1), as scanner noise should be
constexpr double skin = 0.38, tissue = 0.22, spine_bone = 0.9, disc = 0.5;
}  // namespace

Phantom::Phantom(std::uint64_t seed) : seed_(seed) {
  noise::Stream r(seed);
  body_ = {{0, 0, 0}, {0.8, 0.62, 0.9}, skin};
  for (double side : {-1.0, 1.0})
    lungs_.push_back({{side * r.uniform(0.3, 0.4), r.uniform(0.0, 0.1), r.uniform(0.2, 0.3)},
                      {r.uniform(0.22, 0.28), r.uniform(0.26, 0.32), r.uniform(0.35, 0.42)},
                      0.0});
  for (int i = 0; i < 4; ++i)
    organs_.push_back({{r.uniform(-0.4, 0.4), r.uniform(-0.2, 0.3), r.uniform(-0.6, -0.05)},
                       {r.uniform(0.1, 0.22), r.uniform(0.1, 0.2), r.uniform(0.1, 0.2)},
                       r.uniform(0.45, 0.6)});
  for (double side : {-1.0, 1.0})
    bones_.push_back({{side * r.uniform(0.4, 0.5), r.uniform(-0.15, -0.05), r.uniform(-0.78, -0.68)},
                      {r.uniform(0.12, 0.17), r.uniform(0.15, 0.2), r.uniform(0.08, 0.12)},
                      r.uniform(0.92, 1.0)});
}

double Phantom::air(double x, const Row& row) const {
  return air_noise * noise::lattice_x(noise::round_half_away(x * 4096), row.air_yz, seed_);
}

Phantom::Row Phantom::row(double y, double z) const {
  Row r;
  r.y = y, r.z = z;
  r.air_yz = noise::lattice_yz(noise::round_half_away(y * 4096), noise::round_half_away(z * 4096));
  // q(x, y, z) >= q(centre x, y, z): the x term is >= 0, and rounding is monotonic.
  auto may_hold = [&](const Ellipsoid& e) { return e.q(e.centre[0], y, z) < 1; };
  r.body = may_hold(body_);
  if (!r.body) return r;
  for (const auto& l : lungs_)
    if (may_hold(l)) r.lungs.push_back(&l);
  for (const auto& b : bones_)
    if (may_hold(b)) r.bones.push_back(&b);
  for (const auto& o : organs_)
    if (may_hold(o)) r.organs.push_back(&o);
  const double sy = y + 0.42;
  r.spine = sy * sy < 0.09 * 0.09;
  return r;
}

double Phantom::value(double x, const Row& row, double fractal) const {
  const double y = row.y, z = row.z;
  if (!row.body) return air(x, row);
  const double qb = body_.q(x, y, z);
  if (qb >= 1) return air(x, row);
  if (qb >= 0.9) return skin;  // the outer ~5 % of the radius
  for (const Ellipsoid* l : row.lungs)
    if (l->q(x, y, z) < 1) return air(x, row);
  for (const Ellipsoid* b : row.bones)
    if (b->q(x, y, z) < 1) return b->value;
  const double sx = x, sy = y + 0.42;
  if (row.spine && sx * sx + sy * sy < 0.09 * 0.09)  // spine along z: vertebrae with discs between
    return std::fmod(z * 8 + 16, 1.0) < 0.8 ? spine_bone : disc;
  const double texture = fractal - 0.5;
  for (const Ellipsoid* o : row.organs)
    if (o->q(x, y, z) < 1) return o->value + 0.05 * texture;
  return tissue + 0.1 * texture;
}

}  // namespace volperf::volume::detail
