#include "plan/memory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace volperf::plan {

MemoryNeed memory_need(const VolumeShape& shape, int width, int height) {
  MemoryNeed need;
  const unsigned bits = shape.bits.value_or(8);
  // A float source is stored as uint16: half its file size. Without --bits the file size is taken as is.
  need.volume = bits == 32 ? shape.file_bytes / 2 : shape.file_bytes;
  double bricks = 0;
  if (shape.dims) {
    bricks = 1;
    for (auto d : *shape.dims) bricks *= std::ceil(double(d) / brick_size);
  } else {  // a cube of file_bytes voxels (8 bits: the most voxels the size allows)
    bricks = std::pow(std::ceil(std::cbrt(shape.file_bytes * 8.0 / bits) / brick_size), 3);
  }
  need.bricks = bricks;
  need.image = 16.0 * double(width) * double(height);
  return need;
}

MemoryCheck check_memory(const MemoryNeed& need, double vram_bytes, std::optional<double> max_alloc_bytes) {
  MemoryCheck c;
  c.needed_bytes = need.total();
  c.usable_bytes = usable_vram_share * vram_bytes;
  c.fits = c.needed_bytes <= c.usable_bytes;
  const double limit = max_alloc_bytes.value_or(std::max(vram_bytes / 4, 128.0 * 1024 * 1024));
  c.single_alloc = need.volume <= limit;
  return c;
}

std::string format_size(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, ++u;
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return buf;
}

}  // namespace volperf::plan
