#include "resources/resources.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace volperf::resources {

static const detail::Entry* find(std::string_view path) {
  for (const detail::Entry* e = detail::entries; e->path; ++e)
    if (path == e->path) return e;
  return nullptr;
}

bool exists(std::string_view path) { return find(path) != nullptr; }

std::string_view get(std::string_view path) {
  if (const detail::Entry* e = find(path)) return e->content;
  throw Error(ErrorKind::Runtime, "embedded resource '" + std::string(path) + "' is missing from this build");
}

std::vector<std::string> list(std::string_view prefix) {
  std::vector<std::string> out;
  for (const detail::Entry* e = detail::entries; e->path; ++e)
    if (std::string_view(e->path).substr(0, prefix.size()) == prefix) out.emplace_back(e->path);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace volperf::resources
