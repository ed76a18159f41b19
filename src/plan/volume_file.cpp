#include "plan/volume_file.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "build_info.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "plan/memory.hpp"
#include "scene/file_pass.hpp"
#include "scene/summary_io.hpp"
#include "store/volume_pass.hpp"
#include "volume/io.hpp"

namespace volperf::plan {
namespace {

using nlohmann::json;

// Bump when the stored statistics or the estimate's JSON change meaning.
constexpr int work_format = 1;

// device:inode:size:mtime:ctime of a file (ns), as the file system states them now.
std::string stat_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail_input(path, "cannot stat: " + std::string(std::strerror(errno)));
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino) + ":" + std::to_string(st.st_size) + ":" +
         std::to_string(std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec) + ":" +
         std::to_string(std::int64_t(st.st_ctim.tv_sec) * 1000000000 + st.st_ctim.tv_nsec);
}

json stats_json(const volume::Volume& v, const volume::VolumeStats& s) {
  return {{"value_min", v.value_min}, {"value_max", v.value_max}, {"disk_bytes", v.disk_bytes},
          {"histogram", s.histogram}, {"noise_threshold", s.noise_threshold}, {"fill_fraction", s.fill_fraction},
          {"brick_size", s.brick_size}, {"brick_occupancy", s.brick_occupancy}, {"bricks", s.bricks},
          {"voxels_above", s.voxels_above}, {"bricks_occupied", s.bricks_occupied}, {"bricks_total", s.bricks_total},
          {"mean", s.mean}};
}

void read_stats(const json& j, volume::Volume& v, volume::VolumeStats& s) {
  v.value_min = j.at("value_min");
  v.value_max = j.at("value_max");
  v.disk_bytes = j.at("disk_bytes");
  s.histogram = j.at("histogram").get<std::vector<std::uint64_t>>();
  s.noise_threshold = j.at("noise_threshold");
  s.fill_fraction = j.at("fill_fraction");
  s.brick_size = j.at("brick_size");
  s.brick_occupancy = j.at("brick_occupancy");
  s.bricks = j.at("bricks");
  s.voxels_above = j.at("voxels_above");
  s.bricks_occupied = j.at("bricks_occupied");
  s.bricks_total = j.at("bricks_total");
  s.mean = j.at("mean");
}

// A cache read that fails (a table missing in an older database opened read-only, a damaged entry) is a miss.
template <class F>
auto cached(F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const std::exception& e) {
    log::verbose(std::string("pass cache: ") + e.what() + "; computing instead");
    return std::nullopt;
  }
}

}  // namespace

std::string work_key(const std::vector<scene::RenderConfig>& frames, int resolution) {
  std::string s = std::to_string(work_format) + " " + std::to_string(scene::brick_summary_format) + " " +
                  build::version + " " + build::git_revision + " " + std::to_string(resolution) + "\n";
  for (const auto& c : frames) s += scene::canonical_json(c) + "\n";
  return util::hex64(util::fnv1a64(s));
}

VolumeFile read_volume_file(const store::Database& db, bool writable, const std::string& path,
                            const std::vector<scene::RenderConfig>& frames) {
  const auto start = std::chrono::steady_clock::now();
  const volume::Header header = volume::read_header(path);
  VolumeFile out;
  out.volume = volume::descriptor(header);
  const std::string key_path = std::filesystem::absolute(path).lexically_normal().string();
  const std::string identity = stat_identity(header.header_path) +
                               (header.data_path == header.header_path ? "" : "|" + stat_identity(header.data_path));
  const int brick_size = frames.empty() ? 16 : frames.front().brick_size;
  const int summary_brick = scene::summary_brick_size(header.dims, brick_size);
  const std::string key = work_key(frames, scene::work_probe_resolution);

  std::optional<scene::BrickSummary> bricks;
  if (const auto row = cached([&] { return store::find_file_pass(db, key_path); }); row && row->identity == identity) {
    try {
      read_stats(json::parse(row->stats_json), out.volume, out.stats);
      out.content_hash = row->content_hash;
      out.pass_seconds = row->pass_seconds;
      out.pass_cached = true;
    } catch (const std::exception&) {
      out = VolumeFile();  // a damaged row: read the file
      out.volume = volume::descriptor(header);
    }
  }
  if (out.pass_cached && !frames.empty()) {
    if (const auto e = cached([&] { return store::find_work_estimate(db, out.content_hash, key); })) {
      try {
        out.work = scene::work_estimate_from_json(json::parse(*e));
        out.work_cached = true;
      } catch (const std::exception&) {
      }
    }
    if (!out.work_cached)
      if (const auto packed = cached([&] {
            return store::find_brick_summary(db, out.content_hash, summary_brick, scene::brick_summary_format);
          })) {
        try {
          bricks = scene::unpack_brick_summary(*packed);
          out.summary_cached = true;
        } catch (const std::exception&) {
        }
      }
  }
  const bool need_pass = !out.pass_cached || (!frames.empty() && !out.work_cached && !bricks);
  if (need_pass) {
    log::progress("reading " + path + " (" + format_size(double(header.voxel_bytes())) + ")");
    scene::FilePassOptions options;
    options.work_brick_size = brick_size;
    options.bricks = !frames.empty();
    scene::FilePass pass = scene::pass_file(header, options);
    log::progress_done();
    out.volume = pass.volume;
    out.stats = pass.stats;
    out.content_hash = pass.content_hash;
    out.pass_seconds = pass.seconds;
    out.pass_cached = false;
    if (options.bricks) bricks = std::move(pass.bricks);
  }
  if (!frames.empty() && !out.work_cached) out.work = scene::estimate_work(*bricks, frames);

  const bool computed = need_pass || (!frames.empty() && !out.work_cached);
  if (computed && writable) {
    store::Transaction tx(db);
    if (need_pass)
      store::put_file_pass(db, key_path, {identity, out.content_hash, stats_json(out.volume, out.stats).dump(),
                                          out.pass_seconds, std::int64_t(header.voxel_bytes())});
    if (bricks && !out.summary_cached)
      store::put_brick_summary(db, out.content_hash, summary_brick, scene::brick_summary_format, scene::pack(*bricks));
    if (!frames.empty()) store::put_work_estimate(db, out.content_hash, key, scene::to_json(out.work).dump());
    tx.commit();
  } else if (computed) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.2f s", out.pass_seconds);
    out.note = "the database is not writable here: what the pass over " + path + " found (" + seconds +
               ") was not stored, and the next plan reads it again";
  }
  out.lookup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace volperf::plan
