#include "core/log.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace volperf::log {

static Level current_level = Level::Normal;
static std::mutex output_mutex;
static bool progress_active = false;

void set_level(Level l) { current_level = l; }
Level level() { return current_level; }
bool stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

bool color_enabled() {
  const char* no_color = std::getenv("NO_COLOR");
  if (no_color && *no_color) return false;
  return stderr_is_terminal();
}

static void write_line(const char* tag, const char* color, const std::string& message) {
  std::lock_guard lock(output_mutex);
  if (progress_active) {
    std::fputs("\r\033[K", stderr);
    progress_active = false;
  }
  if (tag && color_enabled())
    std::fprintf(stderr, "\033[%sm%s\033[0m %s\n", color, tag, message.c_str());
  else if (tag)
    std::fprintf(stderr, "%s %s\n", tag, message.c_str());
  else
    std::fprintf(stderr, "%s\n", message.c_str());
}

void info(const std::string& m) {
  if (current_level >= Level::Normal) write_line(nullptr, nullptr, m);
}
void verbose(const std::string& m) {
  if (current_level >= Level::Verbose) write_line(nullptr, nullptr, m);
}
void warn(const std::string& m) { write_line("volperf: warning:", "33", m); }
void error(const std::string& m) { write_line("volperf: error:", "31", m); }

void progress(const std::string& m) {
  if (current_level < Level::Normal || !stderr_is_terminal()) return;
  std::lock_guard lock(output_mutex);
  std::fprintf(stderr, "\r\033[K%s", m.c_str());
  std::fflush(stderr);
  progress_active = true;
}

void progress_done() {
  std::lock_guard lock(output_mutex);
  if (progress_active) std::fputs("\r\033[K", stderr);
  progress_active = false;
}

}  // namespace volperf::log
