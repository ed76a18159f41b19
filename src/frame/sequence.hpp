#pragma once
// Simulated user interaction (thesis §3.2.3, §4.1.3), deterministic for a seed:
// - random: every configuration drawn afresh (orbit x and y over the full circle, zoom, transfer
//   function), the training sequence and the "random test data" of Table 4.5;
// - realistic: small incremental orbit and zoom steps, with the transfer function switched between four
//   loaded ones (presets soft and bone, two random ones) every 15-35 frames (the "simulated use case" of
//   Table 4.5; 144 frames there).
#include <cstdint>
#include <string>
#include <vector>

#include "scene/config.hpp"

namespace volperf::frame {

enum class SequenceKind { Random, Realistic };
std::string to_string(SequenceKind kind);
SequenceKind parse_sequence_kind(const std::string& text);  // throws std::invalid_argument

struct SequenceOptions {
  SequenceKind kind = SequenceKind::Random;
  int frames = 70;
  std::uint64_t seed = 1;
  double min_distance = 1.6, max_distance = 4.0;  // zoom range, largest half-extents
  // Normalised values the volume holds above its noise (e.g. its 5th and 99.9th percentiles): random
  // transfer functions put their opacity there so most of them show something.
  double value_lo = 0.05, value_hi = 1.0;
};

// Configurations on top of `base` (image size, step, mode, acceleration are kept; camera and transfer
// function vary). Rotations are kept in [0, 360).
std::vector<scene::RenderConfig> make_sequence(const scene::RenderConfig& base, const SequenceOptions& options);

// A random transfer function: a ramp or a band over part of [value_lo, value_hi] with a peak opacity
// between 0.03 and 1, or now and then one of the presets.
scene::TransferFunction random_transfer_function(std::uint64_t seed, double value_lo, double value_hi);

}  // namespace volperf::frame
