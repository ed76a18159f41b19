#include "core/progress.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>

#include "core/log.hpp"

namespace volperf::progress {
namespace {

using Clock = std::chrono::steady_clock;

struct State {
  std::mutex mutex;
  bool open = false, shown = false;
  std::string title, stage;
  double units = 0, done = 0, unit = 1;
  Clock::time_point start, drawn;
};

State& state() {
  static State s;
  return s;
}

}  // namespace

std::string duration_text(double seconds) {
  char buf[32];
  if (seconds < 90) std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  else std::snprintf(buf, sizeof buf, "%.1f min", seconds / 60);
  return buf;
}

Task::Task(std::string title, double units) {
  State& s = state();
  std::lock_guard lock(s.mutex);
  if (s.open) return;
  owner_ = true;
  s.open = true, s.shown = false;
  s.title = std::move(title), s.stage.clear();
  s.units = std::max(units, 1.0), s.done = 0, s.unit = 1;
  s.start = s.drawn = Clock::now();
}

Task::~Task() {
  if (!owner_) return;
  State& s = state();
  bool shown;
  {
    std::lock_guard lock(s.mutex);
    s.open = false;
    shown = s.shown;
  }
  if (shown) log::progress_done();
}

void Task::stage(const std::string& label, double unit) {
  if (!owner_) return;
  State& s = state();
  std::lock_guard lock(s.mutex);
  s.stage = label, s.unit = unit;
}

bool active() {
  State& s = state();
  std::lock_guard lock(s.mutex);
  return s.open;
}

void advance(const std::string& detail) {
  State& s = state();
  std::string line;
  {
    std::lock_guard lock(s.mutex);
    if (!s.open) return;
    s.done = std::min(s.done + s.unit, s.units);
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - s.start).count();
    if (elapsed < 1 || (s.shown && now - s.drawn < std::chrono::milliseconds(100))) return;
    s.shown = true, s.drawn = now;
    const double left = elapsed / s.done * (s.units - s.done);
    char share[16];
    std::snprintf(share, sizeof share, "%.0f %%", 100 * s.done / s.units);
    line = s.title + ": " + s.stage + (detail.empty() ? "" : ", " + detail) + "; " + share + " done, about " +
           duration_text(left) + " left";
  }
  log::progress(line);
}

}  // namespace volperf::progress
