#pragma once
// One error type; its kind decides the documented exit code. The top-level handler in cli/app.cpp
// prints "volperf: error: <message>" and exits with exit_code(kind).
#include <stdexcept>
#include <string>

namespace volperf {

enum class ErrorKind {
  Runtime = 1,   // something failed while doing valid work (I/O, OpenCL runtime, kernel error)
  Usage = 2,     // the command line is wrong
  Input = 3,     // input data is bad (file contents, CSV cells, volume headers)
  NoDevice = 4,  // no usable OpenCL platform/device
  Database = 5,  // the database cannot be used (locked, newer schema, foreign file, damaged)
};

inline int exit_code(ErrorKind kind) { return static_cast<int>(kind); }

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// "<file>: <problem>" and "<file>:<line>: <problem>", the two shapes every input message takes.
inline std::string at(const std::string& file, const std::string& problem) { return file + ": " + problem; }
inline std::string at(const std::string& file, long line, const std::string& problem) {
  return file + ":" + std::to_string(line) + ": " + problem;
}

[[noreturn]] inline void fail_input(const std::string& file, const std::string& problem) {
  throw Error(ErrorKind::Input, at(file, problem));
}
[[noreturn]] inline void fail_input(const std::string& file, long line, const std::string& problem) {
  throw Error(ErrorKind::Input, at(file, line, problem));
}
[[noreturn]] inline void fail_usage(const std::string& problem) { throw Error(ErrorKind::Usage, problem); }

}  // namespace volperf
