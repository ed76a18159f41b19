// Streamed passes over volume files (volume/slabs.hpp, scene/file_pass.hpp) against the same volume loaded
// whole: statistics, content hash, value range, brick summary and work estimate must be equal, exactly, for
// every slab size, on the shipped volumes and on the encodings and types the readers take.
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "scene/brick_summary.hpp"
#include "scene/file_pass.hpp"
#include "scene/sequence.hpp"
#include "scene/summary_io.hpp"
#include "scene/work.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/slabs.hpp"
#include "volume/stats.hpp"

using namespace volperf;

namespace {

void check_same_stats(const volume::VolumeStats& a, const volume::VolumeStats& b) {
  CHECK(a.histogram == b.histogram);
  CHECK(a.voxels_above == b.voxels_above);
  CHECK(a.fill_fraction == b.fill_fraction);
  CHECK(a.bricks == b.bricks);
  CHECK(a.bricks_occupied == b.bricks_occupied);
  CHECK(a.bricks_total == b.bricks_total);
  CHECK(a.brick_occupancy == b.brick_occupancy);
  CHECK(a.mean == b.mean);
}

void check_same_summary(const scene::BrickSummary& a, const scene::BrickSummary& b) {
  CHECK(a.dims == b.dims);
  CHECK(a.grid.dims == b.grid.dims);
  CHECK(a.grid.min == b.grid.min);
  CHECK(a.grid.max == b.grid.max);
  CHECK(a.histograms == b.histograms);
  CHECK(a.voxels == b.voxels);
}

void check_same_work(const scene::WorkEstimate& a, const scene::WorkEstimate& b) {
  REQUIRE(a.per_frame.size() == b.per_frame.size());
  for (std::size_t i = 0; i < a.per_frame.size(); ++i) {
    INFO("frame " << i);
    CHECK(a.per_frame[i].rays == b.per_frame[i].rays);
    CHECK(a.per_frame[i].samples == b.per_frame[i].samples);
    CHECK(a.per_frame[i].bricks_visited == b.per_frame[i].bricks_visited);
    CHECK(a.per_frame[i].bricks_skipped == b.per_frame[i].bricks_skipped);
    CHECK(a.per_frame[i].working_set_bytes == b.per_frame[i].working_set_bytes);
    CHECK(a.per_frame[i].voxels_per_pixel == b.per_frame[i].voxels_per_pixel);
  }
  CHECK(a.work.samples == b.work.samples);
}

// Every pass over `path` in slabs of a few sizes (one row, a prime number of rows, more than the volume)
// equals the volume loaded whole.
void check_streamed(const std::string& path) {
  INFO(path);
  const volume::Volume whole = volume::load(path);
  const auto stats = volume::compute_stats(whole);
  const std::string hash = volume::content_hash(whole);
  const auto frames = scene::configuration_sequence({.count = 6, .seed = 3, .width = 48, .height = 40});
  const scene::WorkEstimate in_memory = scene::estimate_work(whole, frames);
  const scene::BrickSummary summary = scene::summarize_bricks(whole, 16);
  const std::uint64_t row_bytes = std::uint64_t(whole.dims[0]) * volume::bytes_of(whole.source_type);
  for (std::uint64_t slab_bytes : {row_bytes, 7 * row_bytes, row_bytes * whole.dims[1] + 3, std::uint64_t(1) << 30}) {
    INFO("slab of " << slab_bytes << " bytes");
    const volume::Header header = volume::read_header(path);
    scene::FilePassOptions options;
    options.slab_bytes = slab_bytes;
    const scene::FilePass pass = scene::pass_file(header, options);
    CHECK(pass.content_hash == hash);
    CHECK(pass.volume.value_min == whole.value_min);
    CHECK(pass.volume.value_max == whole.value_max);
    CHECK(pass.volume.disk_bytes == whole.disk_bytes);
    CHECK(pass.volume.file_bytes == whole.file_bytes);
    check_same_stats(pass.stats, stats);
    check_same_summary(pass.bricks, summary);
    check_same_work(scene::estimate_work(pass.bricks, frames), in_memory);
    // And what the pass cache stores reads back as the same summary.
    check_same_summary(scene::unpack_brick_summary(scene::pack(pass.bricks)), summary);
  }
}

}  // namespace

TEST_CASE("streamed statistics, hash, brick summary and work equal the in-memory ones on the shipped volumes", "[volume][stream]") {
  int checked = 0;
  for (const auto& path : volume::find_volumes(std::string(VOLPERF_SOURCE_DIR) + "/db/volumes")) {
    check_streamed(path);
    ++checked;
  }
  CHECK(checked == 3);  // fuel, hydrogen_atom, neghip (gzip)
}

TEST_CASE("streamed passes equal in-memory ones for uint16, big-endian, float and odd extents", "[volume][stream]") {
  test::TempDir dir;
  // uint16 with extents that leave partial bricks on every axis, raw.
  const auto u16 = volume::write_volume_set(volume::generate("phantom", {37, 23, 19}, 5, volume::ValueType::UInt16),
                                            dir.path().string(), "u16");
  check_streamed(u16.nhdr);
  // uint8 of one slice and one row per slice.
  check_streamed(volume::write_volume_set(volume::generate("cloud", {70, 1, 1}, 2), dir.path().string(), "row").nhdr);
  check_streamed(volume::write_volume_set(volume::generate("cloud", {33, 17, 1}, 2), dir.path().string(), "slice").nhdr);
  // Big-endian uint16 and float32, described by NRRD headers written here.
  const std::uint32_t nx = 19, ny = 11, nz = 9;
  std::string be, fl;
  for (std::uint32_t i = 0; i < nx * ny * nz; ++i) {
    const std::uint16_t v = std::uint16_t((i * 2654435761u) >> 16);
    be.push_back(char(v >> 8));
    be.push_back(char(v & 0xff));
    const float f = float(i % 97) * 0.37f - 5.0f;
    fl.append(reinterpret_cast<const char*>(&f), 4);
  }
  test::write_file(dir.file("be.raw"), be);
  test::write_file(dir.file("fl.raw"), fl);
  test::write_file(dir.file("be.nhdr"), "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 19 11 9\nendian: big\nencoding: raw\ndata file: be.raw\n");
  test::write_file(dir.file("fl.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 19 11 9\nendian: little\nencoding: raw\ndata file: fl.raw\n");
  check_streamed(dir.file("be.nhdr"));
  check_streamed(dir.file("fl.nhdr"));
}

TEST_CASE("a volume of more than 2^21 bricks is summarised on coarser bricks, and the estimate says so", "[volume][stream]") {
  CHECK(scene::summary_brick_size({2048, 2048, 2048}, 16) == 16);  // 128^3 bricks = 2^21
  CHECK(scene::summary_brick_size({2049, 2048, 2048}, 16) == 32);
  CHECK(scene::summary_brick_size({3250, 3250, 3250}, 16) == 32);
  CHECK(scene::summary_brick_size({64, 64, 64}, 8) == 8);
  // A summary on bricks of 32 estimates frames with bricks of 16: samples from its own walk, brick steps
  // scaled by the edge ratio, and the estimate records the coarser bricks.
  const volume::Volume v = volume::generate("phantom", {64, 64, 64}, 1);
  const auto frames = scene::configuration_sequence({.count = 4, .seed = 1, .width = 32, .height = 32});
  const auto fine = scene::estimate_work(scene::summarize_bricks(v, 16), frames);
  const auto coarse = scene::estimate_work(scene::summarize_bricks(v, 32), frames);
  CHECK(fine.summary_brick_size == 0);
  CHECK(coarse.summary_brick_size == 32);
  CHECK(coarse.work.rays == fine.work.rays);
  // Coarser bricks skip less empty space: at least as many samples, never fewer.
  CHECK(coarse.work.samples >= fine.work.samples * (1 - 1e-12));
  CHECK_THROWS_AS(scene::estimate_work(scene::summarize_bricks(v, 24), frames), std::invalid_argument);
}

TEST_CASE("a damaged packed summary is refused, not read", "[volume][stream]") {
  const scene::BrickSummary s = scene::summarize_bricks(volume::generate("sphere", {20, 20, 20}, 1), 16);
  std::string bytes = scene::pack(s);
  CHECK_NOTHROW(scene::unpack_brick_summary(bytes));
  CHECK_THROWS_AS(scene::unpack_brick_summary(bytes.substr(0, bytes.size() / 2)), std::invalid_argument);
  bytes[bytes.size() / 2] ^= 0x5a;
  CHECK_THROWS_AS(scene::unpack_brick_summary(bytes), std::invalid_argument);
  CHECK_THROWS_AS(scene::unpack_brick_summary(""), std::invalid_argument);
}

// Found by tests/fuzz (fuzz_brick_summary): a damaged entry's claimed size allocated 2.5 GB before zlib could
// say the bytes were damaged. Claimed sizes beyond deflate's 1032:1 are now rejected before any allocation.
TEST_CASE("a packed brick summary whose claimed size its bytes cannot hold is rejected before allocating", "[volume][stream][fuzz]") {
  std::ifstream in(std::string(VOLPERF_SOURCE_DIR) + "/tests/fuzz/regressions/brick_summary/oom-claimed-size",
                   std::ios::binary);
  const std::string found((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(found.size() > 8);
  std::uint64_t claimed = 0;
  std::memcpy(&claimed, found.data(), sizeof claimed);
  CHECK(claimed > (std::uint64_t(1) << 31));
  CHECK_THROWS_WITH(scene::unpack_brick_summary(found), Catch::Contains("implausible size"));
  // A genuine summary's claimed size is within the bound: the check cannot reject what pack writes.
  // (mostly empty bricks, whose histograms compress the most).
  const std::string packed = scene::pack(scene::summarize_bricks(volume::generate("sphere", {96, 96, 96}, 1), 8));
  CHECK_NOTHROW(scene::unpack_brick_summary(packed));
}

TEST_CASE("a brick's histogram counts every counted voxel, on bricks of up to 256 voxels a side", "[volume][stream]") {
  // Bins are 16-bit: a brick of 64^3 voxels (262144) all of one value must not wrap its bin. Rows and slices
  // are sampled far enough apart that each brick's counted voxels fit, and the histogram still sums to them.
  for (const int brick : {16, 40, 41, 64, 256}) {
    INFO("brick size " << brick);
    const volume::Volume v = volume::generate("sphere", {128, 128, 128}, 1);
    const scene::BrickSummary s = scene::summarize_bricks(v, brick);
    for (std::size_t b = 0; b < s.grid.count(); ++b) {
      std::uint64_t sum = 0;
      for (int k = 0; k < scene::brick_histogram_bins; ++k) sum += s.histograms[b * scene::brick_histogram_bins + k];
      REQUIRE(s.voxels[b] > 0);
      REQUIRE(s.voxels[b] <= 65535);
      REQUIRE(sum == s.voxels[b]);
    }
  }
  // Bricks of at most 40 voxels a side keep every row and slice below 2^22 voxels (4^3 bricks of 32 here).
  const scene::BrickSummary s32 = scene::summarize_bricks(volume::generate("sphere", {128, 128, 128}, 1), 32);
  CHECK(s32.voxels[0] == 32u * 32 * 32);
}
