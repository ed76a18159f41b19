// Dispatch on the file name, and the checks every format shares (file present, data file present).
#include "volume/io.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "core/host_memory.hpp"
#include "core/util.hpp"
#include "volume/header_parsing.hpp"
#include "volume/slabs.hpp"

namespace volperf::volume {

namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// ".nhdr", ".raw.gz", ... in lower case; "" when the name has no extension.
std::string extension_of(const std::string& path) {
  const std::string name = util::to_lower(fs::path(path).filename().string());
  if (ends_with(name, ".raw.gz")) return ".raw.gz";
  return fs::path(name).extension().string();
}

std::string stem_of(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  if (ends_with(util::to_lower(name), ".gz")) name.resize(name.size() - 3);
  return fs::path(name).stem().string();
}

Header raw_header(const std::string& path, const RawSpec& spec) {
  Header h;
  h.format = "raw";
  h.header_path = h.data_path = path;
  h.encoding = ends_with(util::to_lower(path), ".gz") ? "gzip" : "raw";
  h.type = spec.type;
  h.big_endian = spec.big_endian;
  h.spacing = spec.spacing;
  detail::check_dims(path, 0, "--dims", {spec.dims[0], spec.dims[1], spec.dims[2]});
  h.dims = spec.dims;
  return h;
}

}  // namespace

Header read_header(const std::string& path, const std::optional<RawSpec>& raw) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail_input(path, "does not exist");
  if (fs::is_directory(path, ec)) fail_input(path, "is a directory, not a volume file");
  const std::string ext = extension_of(path);
  const bool has_header = ext == ".dat" || ext == ".nhdr" || ext == ".nrrd";
  Header h;
  if (has_header && raw)
    fail_usage(path + ": --dims, --type and --endian are only for bare raw files; this file has its own header");
  if (ext == ".dat") {
    h = detail::parse_qvis(path);
  } else if (ext == ".nhdr" || ext == ".nrrd") {
    h = detail::parse_nrrd(path);
  } else if (raw) {
    h = raw_header(path, *raw);
  } else if (ext == ".raw" || ext == ".raw.gz") {
    fail_usage(path + ": a bare raw file needs --dims X Y Z and --type uint8|uint16|float");
  } else {
    fail_input(path, "unknown volume format '" + ext +
                         "'; expected .dat, .nhdr, .nrrd, or a raw file with --dims and --type");
  }
  if (!fs::exists(h.data_path, ec)) fail_input(path, "missing raw file " + h.data_path);
  if (fs::is_directory(h.data_path, ec)) fail_input(path, "raw file " + h.data_path + " is a directory");
  return h;
}

Volume descriptor(const Header& h) {
  Volume v;
  v.name = stem_of(h.header_path);
  v.source_path = h.header_path;
  v.format = h.format;
  v.dims = h.dims;
  v.spacing = h.spacing;
  v.source_type = h.type;
  v.storage = h.type == ValueType::UInt8 ? ValueType::UInt8 : ValueType::UInt16;
  v.file_bytes = h.voxel_bytes();
  v.data_path = h.data_path;
  v.encoding = h.encoding;
  v.generator_kind = h.generator_kind;
  v.generator_seed = h.generator_seed;
  return v;
}

Volume load(const std::string& path, const std::optional<RawSpec>& raw) {
  const Header h = read_header(path, raw);
  SlabReader reader(h);
  Volume v = descriptor(h);
  Slab slab;
  if (h.encoding == "raw") {
    // The file's size matches the header (the reader checked): the voxels go straight into the volume.
    const std::uint64_t slab_values = std::uint64_t(reader.rows_per_slab()) * h.dims[0];
    // Reserved and advised before the first touch (core/host_memory.hpp: huge pages halve its cost).
    if (v.storage == ValueType::UInt8) {
      v.data8.reserve(h.voxel_count());
      host::advise_huge_pages(v.data8.data(), h.voxel_count());
      v.data8.resize(h.voxel_count());
    } else {
      v.data16.reserve(h.voxel_count());
      host::advise_huge_pages(v.data16.data(), h.voxel_count() * 2);
      v.data16.resize(h.voxel_count());
    }
    for (std::uint64_t at = 0; at < h.voxel_count(); at += slab_values) {
      void* into = v.storage == ValueType::UInt8 ? static_cast<void*>(v.data8.data() + at) : v.data16.data() + at;
      reader.next(slab, into);
    }
  } else {
    // Compressed data grows with what it holds, so a header promising more than a small file holds fails on
    // the data, not on allocating what the header claims.
    auto append = [&](auto& data, const auto* values) {
      if (data.size() + slab.values() > data.capacity())
        data.reserve(std::min<std::uint64_t>(h.voxel_count(), std::max<std::uint64_t>(2 * data.capacity(), 64u << 20)));
      data.insert(data.end(), values, values + slab.values());
    };
    while (reader.next(slab)) {
      if (v.storage == ValueType::UInt8) append(v.data8, slab.data8);
      else append(v.data16, slab.data16);
    }
  }
  reader.next(slab);  // past the last row: false, and nothing read
  v.value_min = reader.value_min();
  v.value_max = reader.value_max();
  v.disk_bytes = reader.disk_bytes();
  return v;
}

std::vector<std::string> find_volumes(const std::string& dir) {
  std::set<std::string> nrrd_stems;
  std::vector<std::string> dats, found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string(), ext = extension_of(path);
    if (ext == ".nhdr" || ext == ".nrrd") {
      found.push_back(path);
      nrrd_stems.insert(stem_of(path));
    } else if (ext == ".dat") {
      dats.push_back(path);
    }
  }
  if (ec) fail_input(dir, "cannot list: " + ec.message());
  // A .dat beside an .nhdr of the same name describes the same voxels; list the volume once.
  for (const auto& d : dats)
    if (!nrrd_stems.count(stem_of(d))) found.push_back(d);
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace volperf::volume
