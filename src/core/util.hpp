#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace volperf::util {

// 64-bit FNV-1a: identity of kernel sources and configurations, not a security hash.
std::uint64_t fnv1a64(std::string_view data, std::uint64_t seed = 0xcbf29ce484222325ULL);
std::string hex64(std::uint64_t value);

std::string new_uuid();             // random RFC 4122 version 4
std::string utc_now_iso8601();      // 2026-12-14T19:36:15.123Z
std::string host_name();
std::string os_description();       // uname: sysname release machine
std::string machine_id();           // /etc/machine-id, empty when absent

// The items (strings) with `separator` between them, none before the first non-empty text.
template <class Range>
std::string join(const Range& items, std::string_view separator) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

std::string to_lower(std::string s);
std::string trim(std::string_view s);
bool contains_icase(std::string_view haystack, std::string_view needle);

}  // namespace volperf::util
