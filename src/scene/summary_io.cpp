#include "scene/summary_io.hpp"

#include <zlib.h>

#include <cstring>
#include <stdexcept>

#include "volume/io.hpp"

namespace volperf::scene {
namespace {

constexpr char magic[8] = {'v', 'p', 'b', 's', 'u', 'm', '0', '1'};

template <class T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <class T>
void put_array(std::string& out, const std::vector<T>& values) {
  put(out, std::uint64_t(values.size()));
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T value;
    take(&value, sizeof value);
    return value;
  }
  template <class T>
  std::vector<T> get_array(std::uint64_t expected) {
    const auto n = get<std::uint64_t>();
    if (n != expected) throw std::invalid_argument("brick summary: array of " + std::to_string(n) + " values, expected " + std::to_string(expected));
    // Checked before allocating: a damaged count must not allocate what the bytes cannot fill.
    if ((bytes_.size() - at_) / sizeof(T) < n) throw std::invalid_argument("brick summary: truncated");
    std::vector<T> values(n);
    take(values.data(), n * sizeof(T));
    return values;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  void take(void* out, std::size_t n) {
    if (bytes_.size() - at_ < n) throw std::invalid_argument("brick summary: truncated");
    std::memcpy(out, bytes_.data() + at_, n);
    at_ += n;
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::string pack(const BrickSummary& s) {
  std::string raw;
  raw.append(magic, sizeof magic);
  for (auto d : s.dims) put(raw, d);
  for (auto d : s.spacing) put(raw, d);
  put(raw, std::uint32_t(s.storage == volume::ValueType::UInt8 ? 8 : 16));
  put(raw, std::int32_t(s.grid.brick_size));
  for (auto d : s.grid.dims) put(raw, d);
  put_array(raw, s.grid.min);
  put_array(raw, s.grid.max);
  put_array(raw, s.histograms);
  put_array(raw, s.voxels);
  uLongf size = compressBound(uLong(raw.size()));
  std::string out(sizeof(std::uint64_t) + size, '\0');
  const std::uint64_t raw_size = raw.size();
  std::memcpy(out.data(), &raw_size, sizeof raw_size);
  if (compress2(reinterpret_cast<Bytef*>(out.data() + sizeof raw_size), &size,
                reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()), 1) != Z_OK)
    throw std::runtime_error("brick summary: compress failed");
  out.resize(sizeof raw_size + size);
  return out;
}

BrickSummary unpack_brick_summary(const std::string& bytes) {
  std::uint64_t raw_size = 0;
  if (bytes.size() < sizeof raw_size) throw std::invalid_argument("brick summary: truncated");
  std::memcpy(&raw_size, bytes.data(), sizeof raw_size);
  // zlib's deflate packs at most 1032 bytes into one, so a size claimed beyond that of the bytes given is
  // damage (found by tests/fuzz: a few bytes asked for a 2.5 GB buffer).
  const std::uint64_t packed = bytes.size() - sizeof raw_size;
  if (raw_size > (std::uint64_t(1) << 34) || raw_size > packed * 1032 + 64)
    throw std::invalid_argument("brick summary: implausible size");
  std::string raw(raw_size, '\0');
  uLongf size = uLongf(raw_size);
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &size, reinterpret_cast<const Bytef*>(bytes.data() + sizeof raw_size),
                 uLong(bytes.size() - sizeof raw_size)) != Z_OK || size != raw_size)
    throw std::invalid_argument("brick summary: damaged");
  Reader r(raw);
  char m[sizeof magic];
  for (char& c : m) c = r.get<char>();
  if (std::memcmp(m, magic, sizeof magic) != 0) throw std::invalid_argument("brick summary: not a packed summary");
  BrickSummary s;
  for (auto& d : s.dims) d = r.get<std::uint32_t>();
  for (auto d : s.dims)
    if (d == 0 || d > volume::max_dimension) throw std::invalid_argument("brick summary: dimensions");
  for (auto& d : s.spacing) d = r.get<double>();
  const auto bits = r.get<std::uint32_t>();
  if (bits != 8 && bits != 16) throw std::invalid_argument("brick summary: storage of " + std::to_string(bits) + " bits");
  s.storage = bits == 8 ? volume::ValueType::UInt8 : volume::ValueType::UInt16;
  s.grid.brick_size = r.get<std::int32_t>();
  s.grid.volume_dims = s.dims;
  for (auto& d : s.grid.dims) d = r.get<std::uint32_t>();
  if (s.grid.brick_size < 1) throw std::invalid_argument("brick summary: brick size");
  for (int a = 0; a < 3; ++a)
    if (s.grid.dims[a] != (s.dims[a] - 1) / std::uint32_t(s.grid.brick_size) + 1)
      throw std::invalid_argument("brick summary: grid does not match the volume");
  s.grid.min = r.get_array<float>(s.grid.count());
  s.grid.max = r.get_array<float>(s.grid.count());
  s.histograms = r.get_array<std::uint16_t>(s.grid.count() * brick_histogram_bins);
  s.voxels = r.get_array<std::uint32_t>(s.grid.count());
  if (!r.done()) throw std::invalid_argument("brick summary: trailing bytes");
  return s;
}

namespace {

nlohmann::json work_json(const Work& w) {
  return {w.rays, w.samples, w.bricks_visited, w.bricks_skipped, w.working_set_bytes, w.voxels_per_pixel, w.pixels};
}

Work work_of(const nlohmann::json& j) {
  Work w;
  w.rays = j.at(0), w.samples = j.at(1), w.bricks_visited = j.at(2), w.bricks_skipped = j.at(3);
  w.working_set_bytes = j.at(4), w.voxels_per_pixel = j.at(5), w.pixels = j.at(6);
  return w;
}

}  // namespace

nlohmann::json to_json(const WorkEstimate& e) {
  nlohmann::json frames = nlohmann::json::array();
  for (const Work& f : e.per_frame) frames.push_back(work_json(f));
  return {{"work", work_json(e.work)}, {"per_frame", frames}, {"estimate_ms", e.estimate_ms},
          {"estimate_cpu_ms", e.estimate_cpu_ms}, {"frames", e.frames}, {"summary_brick_size", e.summary_brick_size}};
}

WorkEstimate work_estimate_from_json(const nlohmann::json& j) {
  WorkEstimate e;
  e.work = work_of(j.at("work"));
  for (const auto& f : j.at("per_frame")) e.per_frame.push_back(work_of(f));
  e.estimate_ms = j.at("estimate_ms");
  e.estimate_cpu_ms = j.at("estimate_cpu_ms");
  e.frames = j.at("frames");
  e.summary_brick_size = j.at("summary_brick_size");
  return e;
}

}  // namespace volperf::scene
