#pragma once
// Logs and progress go to stderr, data to stdout. Colour only on a terminal and never with NO_COLOR.
#include <string>

namespace volperf::log {

enum class Level { Quiet = 0, Normal = 1, Verbose = 2 };

void set_level(Level level);
Level level();
bool color_enabled();
bool stderr_is_terminal();

void info(const std::string& message);
void verbose(const std::string& message);
void warn(const std::string& message);
void error(const std::string& message);
// A progress line that overwrites itself on a terminal; silent when stderr is not a terminal.
void progress(const std::string& message);
void progress_done();

}  // namespace volperf::log
