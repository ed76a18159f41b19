#include "frame/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace volperf::frame {

std::string to_string(SequenceKind kind) { return kind == SequenceKind::Random ? "random" : "realistic"; }

SequenceKind parse_sequence_kind(const std::string& text) {
  if (text == "random") return SequenceKind::Random;
  if (text == "realistic") return SequenceKind::Realistic;
  throw std::invalid_argument("unknown sequence '" + text + "'; expected random or realistic");
}

namespace {

// std::uniform_real_distribution is implementation-defined; this is the same on every platform, so a
// seed names the same sequence on every machine whose databases are merged.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(engine_() >> 11) * 0x1.0p-53; }
  int below(int n) { return int(uniform(0, n)) % n; }

 private:
  std::mt19937_64 engine_;
};

double wrap_degrees(double d) {
  d = std::fmod(d, 360.0);
  return d < 0 ? d + 360.0 : d;
}

}  // namespace

scene::TransferFunction random_transfer_function(std::uint64_t seed, double value_lo, double value_hi) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 17);
  if (rng.uniform(0, 1) < 0.2) {
    const auto names = scene::preset_names();
    return scene::preset(names[std::size_t(rng.below(int(names.size())))]);
  }
  value_lo = std::clamp(value_lo, 0.0, 0.95);
  value_hi = std::clamp(value_hi, value_lo + 0.05, 1.0);
  const double span = value_hi - value_lo;
  const double lo = value_lo + span * rng.uniform(0, 0.85);
  const double hi = std::min(1.0, lo + span * rng.uniform(0.1, 0.6));
  const double peak = std::pow(10.0, rng.uniform(-1.5, 0));
  const double r = rng.uniform(0.3, 1), g = rng.uniform(0.2, 1), b = rng.uniform(0.1, 1);
  std::vector<scene::ControlPoint> points = {{0, r, g, b, 0}, {lo, r, g, b, 0}};
  std::string name;
  if (rng.uniform(0, 1) < 0.5) {
    name = "random-ramp";
    points.push_back({hi, r, g, b, peak});
    if (hi < 1) points.push_back({1, r, g, b, peak});
  } else {
    name = "random-band";
    points.push_back({0.5 * (lo + hi), r, g, b, peak});
    points.push_back({hi, r, g, b, 0});
    if (hi < 1) points.push_back({1, r, g, b, 0});
  }
  return scene::TransferFunction(name, points);
}

std::vector<scene::RenderConfig> make_sequence(const scene::RenderConfig& base, const SequenceOptions& o) {
  Rng rng(o.seed);
  std::vector<scene::RenderConfig> out;
  out.reserve(std::size_t(std::max(0, o.frames)));
  if (o.kind == SequenceKind::Random) {
    for (int i = 0; i < o.frames; ++i) {
      scene::RenderConfig c = base;
      c.rotate_x_deg = rng.uniform(0, 360);
      c.rotate_y_deg = rng.uniform(0, 360);
      c.distance = rng.uniform(o.min_distance, o.max_distance);
      c.tf = random_transfer_function(o.seed * 1000003 + std::uint64_t(i), o.value_lo, o.value_hi);
      out.push_back(c);
    }
    return out;
  }
  // Realistic: a user who has loaded a few transfer functions orbits slowly and zooms a little, switching
  // function now and then; each segment keeps its direction of motion.
  // Loaded functions: two saved presets (soft: long transparent rays; bone: dense, early termination) and
  // two drawn for this volume's value range, in an order that depends on the seed. Switching between them
  // makes the leaps of the thesis's Fig. 4.5.
  std::vector<scene::TransferFunction> loaded = {
      scene::preset("soft"), scene::preset("bone"),
      random_transfer_function(o.seed * 7919 + 101, o.value_lo, o.value_hi),
      random_transfer_function(o.seed * 7919 + 102, o.value_lo, o.value_hi)};
  for (std::size_t k = loaded.size() - 1; k > 0; --k) std::swap(loaded[k], loaded[std::size_t(rng.below(int(k) + 1))]);
  double rx = rng.uniform(-30, 30), ry = rng.uniform(0, 360);
  double distance = 0.5 * (o.min_distance + o.max_distance);
  int tf = 0, left = 0;
  double drx = 0, dry = 0, dd = 0;
  for (int i = 0; i < o.frames; ++i) {
    if (left == 0) {
      if (i > 0) tf = (tf + 1 + rng.below(int(loaded.size()) - 1)) % int(loaded.size());
      left = 15 + rng.below(21);
      dry = rng.uniform(1, 4) * (rng.uniform(0, 1) < 0.5 ? -1 : 1);
      drx = rng.uniform(-1.5, 1.5);
      dd = rng.uniform(-0.02, 0.02);
    }
    --left;
    rx += drx;
    ry += dry;
    distance = std::clamp(distance + dd, o.min_distance, o.max_distance);
    scene::RenderConfig c = base;
    c.rotate_x_deg = wrap_degrees(rx);
    c.rotate_y_deg = wrap_degrees(ry);
    c.distance = distance;
    c.tf = loaded[std::size_t(tf)];
    out.push_back(c);
  }
  return out;
}

}  // namespace volperf::frame
