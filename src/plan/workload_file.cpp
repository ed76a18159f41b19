// The workload file of plan --workload (plan/workload.hpp): its schema, checked field by field.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/util.hpp"
#include "plan/workload.hpp"

namespace volperf::plan {
namespace {

using nlohmann::json;

std::string workload_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

class Fields {
 public:
  Fields(const json& j, std::string file, std::string where) : j_(j), file_(std::move(file)), where_(std::move(where)) {}
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    fail_input(file_, (where_.empty() ? "" : where_ + ".") + field + ": " + problem);
  }
  void only(const std::set<std::string>& known) const {
    for (const auto& [key, value] : j_.items())
      if (!known.count(key)) fail(key, "unknown field (known: " + util::join(std::vector<std::string>(known.begin(), known.end()), ", ") + ")");
  }
  bool has(const std::string& key) const { return j_.contains(key) && !j_[key].is_null(); }
  // The value of a field that must be there (a const json's operator[] on a missing key is undefined: found by
  // tests/fuzz on a session without "name").
  const json& at(const std::string& key) const {
    if (!has(key)) fail(key, "missing");
    return j_.at(key);
  }
  double number(const std::string& key, double low, double high) const {
    const json& v = at(key);
    if (!v.is_number()) fail(key, "must be a number");
    const double x = v.get<double>();
    if (!(x >= low && x <= high)) fail(key, "must be " + workload_number(low) + " to " + workload_number(high) + ", not " + workload_number(x));
    return x;
  }
  int integer(const std::string& key, int low, int high) const {
    const double x = number(key, low, high);
    if (x != std::floor(x)) fail(key, "must be a whole number, not " + workload_number(x));
    return int(x);
  }
  std::string text(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_string() || v.get<std::string>().empty()) fail(key, "must be a non-empty string");
    return v.get<std::string>();
  }

 private:
  const json& j_;
  std::string file_, where_;
};

WorkloadSession parse_session(const json& j, const std::string& file, const std::string& where) {
  if (!j.is_object()) fail_input(file, where + ": must be an object");
  const Fields f(j, file, where);
  f.only({"name", "volume", "file_size", "dims", "bits", "image", "fps", "users"});
  WorkloadSession s;
  s.name = f.text("name");
  if (f.has("volume") == f.has("file_size")) f.fail("volume", "give exactly one of \"volume\" (a file) and \"file_size\" (bytes)");
  if (f.has("volume")) {
    s.volume = f.text("volume");
    if (f.has("dims") || f.has("bits")) f.fail("dims", "\"dims\" and \"bits\" describe a \"file_size\"; a volume file has its own");
  } else {
    s.shape.file_bytes = f.number("file_size", 1, 1e18);
    if (s.shape.file_bytes != std::floor(s.shape.file_bytes)) f.fail("file_size", "must be a whole number of bytes");
    if (f.has("dims") != f.has("bits")) f.fail(f.has("dims") ? "bits" : "dims", "\"dims\" and \"bits\" go together");
    if (f.has("dims")) {
      const json& d = j["dims"];
      if (!d.is_array() || d.size() != 3) f.fail("dims", "must be three sizes [X, Y, Z]");
      std::array<std::uint32_t, 3> dims{};
      for (int a = 0; a < 3; ++a) {
        if (!d[std::size_t(a)].is_number_integer() || d[std::size_t(a)].get<long long>() < 1 ||
            d[std::size_t(a)].get<long long>() > (1 << 20))
          f.fail("dims", "each size must be a whole number from 1 to 1048576");
        dims[std::size_t(a)] = std::uint32_t(d[std::size_t(a)].get<long long>());
      }
      const int bits = f.integer("bits", 8, 32);
      if (bits != 8 && bits != 16 && bits != 32) f.fail("bits", "must be 8, 16 or 32");
      const double implied = double(dims[0]) * dims[1] * dims[2] * bits / 8;
      if (implied != s.shape.file_bytes)
        f.fail("file_size", workload_number(s.shape.file_bytes) + " disagrees with dims and bits (" + workload_number(implied) + " bytes)");
      s.shape.dims = dims;
      s.shape.bits = unsigned(bits);
    }
  }
  if (f.has("image")) {
    const std::string image = f.text("image");
    const auto x = image.find('x');
    int w = 0, h = 0;
    char tail = 0;
    if (x == std::string::npos || std::sscanf(image.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1 ||
        w > 16384 || h > 16384)
      f.fail("image", "must be WIDTHxHEIGHT, each 1 to 16384, not '" + image + "'");
    s.width = w, s.height = h;
  }
  s.fps = f.has("fps") ? f.number("fps", 0.001, 1000) : s.fps;
  s.users = f.has("users") ? f.integer("users", 1, max_session_users) : 1;
  return s;
}

}  // namespace

Workload parse_workload(const json& j, const std::string& file) {
  if (!j.is_object()) fail_input(file, "a workload is a JSON object with \"sessions\" (docs/cli.md)");
  const Fields f(j, file, "");
  f.only({"sessions", "gpus_per_node", "headroom", "budget_usd", "vendor", "comment"});
  Workload w;
  w.file = file;
  if (!j.contains("sessions") || !j["sessions"].is_array() || j["sessions"].empty())
    f.fail("sessions", "must be a non-empty array of sessions");
  if (j["sessions"].size() > std::size_t(max_workload_sessions))
    f.fail("sessions", "at most " + std::to_string(max_workload_sessions) + " sessions");
  std::set<std::string> names;
  for (std::size_t i = 0; i < j["sessions"].size(); ++i) {
    const std::string where = "sessions[" + std::to_string(i) + "]";
    w.sessions.push_back(parse_session(j["sessions"][i], file, where));
    if (!names.insert(w.sessions.back().name).second)
      fail_input(file, where + ".name: '" + w.sessions.back().name + "' names two sessions");
  }
  if (f.has("gpus_per_node")) w.gpus_per_node = f.integer("gpus_per_node", 1, 64);
  if (f.has("headroom")) w.headroom = f.number("headroom", 0, 0.9);
  if (f.has("budget_usd")) w.budget_usd = f.number("budget_usd", 1, 1e12);
  if (f.has("vendor")) {
    const std::string v = f.text("vendor");
    for (const char* known : {"NVIDIA", "AMD", "Intel"})
      if (util::to_lower(v) == util::to_lower(known)) w.vendor = known;
    if (!w.vendor) f.fail("vendor", "'" + v + "' is not one of NVIDIA, AMD, Intel");
  }
  return w;
}

Workload load_workload(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail_input(path, "cannot read the workload file");
  std::stringstream text;
  text << in.rdbuf();
  const json j = json::parse(text.str(), nullptr, false);
  if (j.is_discarded()) fail_input(path, "not JSON (the schema is in docs/cli.md, an example in db/workloads/)");
  Workload w = parse_workload(j, path);
  // Volume files are relative to the workload file, as a header's data file is to the header.
  const auto dir = std::filesystem::path(path).parent_path();
  for (auto& s : w.sessions)
    if (!s.volume.empty() && std::filesystem::path(s.volume).is_relative() && !dir.empty()) s.volume = (dir / s.volume).string();
  return w;
}

}  // namespace volperf::plan
