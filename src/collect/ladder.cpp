#include "collect/ladder.hpp"

#include <algorithm>
#include <filesystem>

#include "core/error.hpp"
#include "core/log.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/resample.hpp"

namespace volperf::collect {
namespace {

namespace fs = std::filesystem;

std::string dims_text(const std::array<std::uint32_t, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

// A rung already written: its header and raw file, the raw of the size the dims imply.
bool present(const std::string& dir, const std::string& stem, std::uint64_t bytes) {
  std::error_code ec;
  const fs::path base = fs::path(dir) / stem;
  return fs::exists(base.string() + ".nhdr", ec) && fs::file_size(base.string() + ".raw", ec) == bytes && !ec;
}

// A real source's dims scaled so its largest axis has `edge` voxels (at least 2 on every axis).
std::array<std::uint32_t, 3> scaled(const std::array<std::uint32_t, 3>& d, std::uint32_t edge) {
  const double largest = double(*std::max_element(d.begin(), d.end()));
  std::array<std::uint32_t, 3> out{};
  for (int a = 0; a < 3; ++a) out[a] = std::max<std::uint32_t>(2, std::uint32_t(std::lround(d[a] * edge / largest)));
  return out;
}

}  // namespace

std::vector<LadderRung> build_ladder(const LadderOptions& o) {
  for (std::uint32_t e : o.edges)
    if (e < 2 || e > max_ladder_edge)
      fail_usage("--ladder-edges: each edge must be 2.." + std::to_string(max_ladder_edge) +
                 " voxels (the kernels address at most 2^31 voxels), not " + std::to_string(e));
  std::vector<std::string> sources;
  for (const auto& s : o.sources) {
    if (fs::is_directory(s)) {
      const auto found = volume::find_volumes(s);
      sources.insert(sources.end(), found.begin(), found.end());
    } else {
      sources.push_back(s);
    }
  }
  std::vector<LadderRung> rungs;
  auto make = [&](const std::string& origin, std::uint32_t edge, const std::string& stem, std::uint64_t bytes,
                  auto&& write) {
    LadderRung r;
    r.path = (fs::path(o.dir) / (stem + ".nhdr")).string();
    r.origin = origin;
    r.edge = edge;
    if (!present(o.dir, stem, bytes)) {
      log::progress("ladder: writing " + stem);
      r.seconds = write().seconds;
      r.made = true;
    }
    rungs.push_back(r);
  };
  for (const auto& kind : o.kinds)
    for (std::uint32_t e : o.edges) {
      const std::array<std::uint32_t, 3> d{e, e, e};
      const std::string stem = kind + "_" + dims_text(d) + "_uint8";
      make(kind, e, stem, std::uint64_t(e) * e * e,
           [&] { return volume::write_generated(kind, d, 1, volume::ValueType::UInt8, o.dir, stem); });
    }
  for (const auto& path : sources) {
    const volume::Header h = volume::read_header(path);
    const std::string name = volume::descriptor(h).name;
    for (std::uint32_t e : o.edges) {
      const auto d = scaled(h.dims, e);
      const std::string stem = name + "_to_" + dims_text(d);
      const std::uint64_t bytes = std::uint64_t(d[0]) * d[1] * d[2] * (h.type == volume::ValueType::UInt8 ? 1 : 2);
      make(name, e, stem, bytes, [&] { return volume::resample(h, d, o.dir, stem); });
    }
  }
  log::progress_done();
  return rungs;
}

}  // namespace volperf::collect
