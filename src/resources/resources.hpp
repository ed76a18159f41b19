#pragma once
// Kernels (kernels/*.cl), migrations (schema/*.sql) and the GPU catalog (db/catalog/*.csv) embedded at build time.
#include <string>
#include <string_view>
#include <vector>

namespace volperf::resources {

namespace detail {
struct Entry {
  const char* path;
  std::string_view content;
};
extern const Entry entries[];
}  // namespace detail

// Content of an embedded file such as "kernels/probe.cl"; throws if it was not embedded.
std::string_view get(std::string_view path);
bool exists(std::string_view path);
// Embedded paths starting with `prefix`, sorted.
std::vector<std::string> list(std::string_view prefix);

}  // namespace volperf::resources
