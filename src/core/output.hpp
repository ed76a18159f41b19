#pragma once
// Every file and stdout a command writes is flushed and closed with the result checked, so a full disk,
// a quota or /dev/full is an error (exit 1, naming the file) instead of a silently short output.
#include <cstdio>
#include <string>
#include <string_view>

namespace volperf::output {

// Creates or truncates `path` and writes `content`; throws Error(Runtime) "<path>: cannot write: <strerror>".
void write_file(const std::string& path, std::string_view content);

// Opens `path` for writing ("wb"); throws Error(Runtime) naming it and the cause when it cannot.
std::FILE* open_file(const std::string& path);
// Flushes and closes a stream from open_file; throws naming `path` when any earlier write, the flush or
// the close failed. The stream is closed in every case.
void close_file(std::FILE* file, const std::string& path);

// A 1 MiB buffer for stdout when it is not a terminal: one write at the end for every ordinary output, so
// the failing write's errno is still there when finish_stdout reports it. Called once, before any output.
void buffer_stdout();

// Flushes stdout; throws Error(Runtime) "<stdout>: <strerror>" when that or any earlier write failed.
// Called once by the top-level handler after a command returns.
void finish_stdout();

}  // namespace volperf::output
