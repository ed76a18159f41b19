#include "scene/sequence.hpp"

#include <array>
#include <cmath>

namespace volperf::scene {

std::uint64_t Random::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double Random::uniform() { return double(next() >> 11) * 0x1.0p-53; }

std::vector<RenderConfig> configuration_sequence(const SequenceOptions& o) {
  // Listed here rather than taken from preset_names(), so a new preset cannot change old sequences.
  static const std::array<const char*, 5> transfer_functions = {"ramp", "bone", "soft", "highlight", "opaque"};
  Random random(o.seed);
  std::vector<RenderConfig> out;
  out.reserve(std::size_t(o.count));
  for (int i = 0; i < o.count; ++i) {
    RenderConfig c;
    c.width = o.width;
    c.height = o.height;
    // Rounded to 0.01 degree / 0.001 half-extent so the stored JSON is short and exact.
    c.rotate_x_deg = std::round(random.uniform() * 36000.0) / 100.0;
    c.rotate_y_deg = std::round(random.uniform() * 36000.0) / 100.0;
    c.distance = std::round((1.5 + 1.5 * random.uniform()) * 1000.0) / 1000.0;
    c.tf = preset(transfer_functions[random.next() % transfer_functions.size()]);
    out.push_back(c);
  }
  return out;
}

}  // namespace volperf::scene
