#pragma once
// The size ladder (`volperf collect --ladder`): the same kinds of volume at every size from 64^3 up, so the
// models are fitted, and validated, across the sizes buyers ask about rather than the few the shipped set
// has. Generated rungs (a dense cloud, a CT-like phantom with empty space) and real rungs (every real
// source volume resampled, volume/resample.hpp) at each edge; files are made once into a folder and reused.
#include <cstdint>
#include <string>
#include <vector>

namespace volperf::collect {

struct LadderOptions {
  std::string dir = "db/ladder";              // where the rungs are written (and found again)
  std::vector<std::uint32_t> edges = {64, 128, 256, 512, 1024};  // voxels along the largest axis
  std::vector<std::string> kinds = {"cloud", "phantom"};         // generated rungs
  std::vector<std::string> sources;  // real volumes (files or folders of headers) resampled to every edge
};

struct LadderRung {
  std::string path;    // the .nhdr
  std::string origin;  // "cloud", "phantom", or the source volume's name
  std::uint32_t edge = 0;
  bool made = false;   // written now (false: found from an earlier ladder)
  double seconds = 0;  // to make it
};

// The largest edge a rung may have: the kernels address at most 2^31 voxels (a cube of 1290).
inline constexpr std::uint32_t max_ladder_edge = 1290;

// Makes the missing rungs (their names say origin and dims: cloud_256x256x256_uint8.nhdr), returns them all
// in order of origin then edge. Throws Error(Usage) for an edge outside 2..max_ladder_edge, Error(Input) for
// a bad source.
std::vector<LadderRung> build_ladder(const LadderOptions& options);

}  // namespace volperf::collect
