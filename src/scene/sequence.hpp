#pragma once
// The deterministic sequence of render configurations a collection times on every volume and device.
// It depends only on (seed, count, image size, sequence version), never on the machine, so runs on
// different machines measure the same work. Versioned: changing the rule changes the version.
#include <cstdint>
#include <vector>

#include "scene/config.hpp"

namespace volperf::scene {

inline constexpr int sequence_version = 1;

struct SequenceOptions {
  int count = 20;
  std::uint64_t seed = 1;
  int width = 512, height = 512;
};

// Camera orbits (rotation about x and y anywhere on the sphere), distances from 1.5 to 3 half-extents
// and transfer functions drawn from a fixed list; DVR with early ray termination and empty-space
// skipping on, one sample per voxel, as in the thesis's system tests (§4.2.3).
std::vector<RenderConfig> configuration_sequence(const SequenceOptions& options);

// splitmix64: the same numbers on every compiler and standard library (std:: distributions are not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1)

 private:
  std::uint64_t state_;
};

}  // namespace volperf::scene
