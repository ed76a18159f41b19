#include "core/output.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace volperf::output {
namespace {

// errno from the failing call when there was one; a stream's error flag alone keeps no cause.
[[noreturn]] void fail(const std::string& path, int error) {
  throw Error(ErrorKind::Runtime, path + ": cannot write: " + (error ? std::strerror(error) : "write error"));
}

}  // namespace

std::FILE* open_file(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw Error(ErrorKind::Runtime, path + ": cannot create: " + std::strerror(errno));
  return file;
}

void close_file(std::FILE* file, const std::string& path) {
  errno = 0;
  const bool flushed = std::fflush(file) == 0;
  int error = errno;
  const bool had_error = std::ferror(file) != 0;
  errno = 0;
  const bool closed = std::fclose(file) == 0;
  if (!error) error = errno;
  if (!flushed || had_error || !closed) fail(path, error);
}

void write_file(const std::string& path, std::string_view content) {
  std::FILE* file = open_file(path);
  errno = 0;
  if (std::fwrite(content.data(), 1, content.size(), file) != content.size()) {
    const int error = errno;
    std::fclose(file);
    fail(path, error);
  }
  close_file(file, path);
}

void buffer_stdout() {
  static char buffer[std::size_t(1) << 20];  // glibc ignores the size unless given the buffer itself
  if (!isatty(STDOUT_FILENO)) std::setvbuf(stdout, buffer, _IOFBF, sizeof buffer);
}

void finish_stdout() {
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  if (!flushed || std::ferror(stdout)) fail("<stdout>", errno);
}

}  // namespace volperf::output
