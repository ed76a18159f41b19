// The progress line of long cross-validations and of whole reports: on a terminal it shows the folds
// done and an estimate of the time left; under -q (log level Quiet) and when stderr is not a terminal
// it writes nothing.
// stderr is pointed at a real pseudo-terminal (or a pipe) for the duration of each check.
#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>

#include "core/log.hpp"
#include "core/progress.hpp"
#include "model/validate.hpp"
#include "report/report.hpp"

using namespace volperf;

namespace {

// stderr goes to `fd` until destruction; what the other end received is read by drain().
class StderrTo {
 public:
  explicit StderrTo(int fd) : saved_(dup(STDERR_FILENO)) { dup2(fd, STDERR_FILENO); }
  ~StderrTo() {
    std::fflush(stderr);
    dup2(saved_, STDERR_FILENO);
    close(saved_);
  }

 private:
  int saved_;
};

std::string drain(int fd) {
  std::fflush(stderr);
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) out.append(buf, std::size_t(n));
  return out;
}

struct Pty {
  int master = -1, slave = -1;
  Pty() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master >= 0 && grantpt(master) == 0 && unlockpt(master) == 0) slave = open(ptsname(master), O_RDWR | O_NOCTTY);
  }
  ~Pty() {
    if (slave >= 0) close(slave);
    if (master >= 0) close(master);
  }
};

// N devices x 4 workloads of a multiplicative speed x work model with a deterministic wobble.
model::Dataset fleet(int n) {
  model::Dataset d;
  for (int i = 0; i < n; ++i) {
    model::Device v;
    v.key = v.name = "d" + std::to_string(100 + i);
    v.vendor = i % 2 ? "AMD" : "NVIDIA";
    v.device_type = "gpu";
    v.vendor_bandwidth_gbs = 100.0 * std::pow(1.2, i);
    v.stream_processors = 256.0 * (1 + (i * 5) % 11);
    v.clock_mhz = 1000.0 + 97 * ((i * 3) % 7);
    v.fp32_gflops = 2e-3 * v.stream_processors * v.clock_mhz;
    d.devices.push_back(v);
  }
  for (int w = 0; w < 4; ++w) {
    model::Workload k;
    k.name = "k/" + std::to_string(w);
    k.family = "k";
    k.source = "synthetic";
    k.bytes = std::ldexp(1.0, 20 + 2 * w);
    d.workloads.push_back(k);
  }
  for (int i = 0; i < n; ++i)
    for (int w = 0; w < 4; ++w)
      d.rows.push_back({i, w, d.workloads[std::size_t(w)].bytes * 1e-5 / d.devices[std::size_t(i)].vendor_bandwidth_gbs *
                                  std::exp(0.2 * std::sin(2.3 * i + 1.1 * w))});
  return d;
}

}  // namespace

TEST_CASE("a progress line reaches a terminal, but not under -q and not a pipe", "[progress]") {
  Pty pty;
  REQUIRE(pty.slave >= 0);
  const auto level = log::level();
  {
    StderrTo to(pty.slave);
    log::set_level(log::Level::Normal);
    log::progress("fold 3/9, about 2 s left");
    log::progress_done();
  }
  CHECK(drain(pty.master).find("fold 3/9, about 2 s left") != std::string::npos);
  {
    StderrTo to(pty.slave);
    log::set_level(log::Level::Quiet);
    log::progress("quiet please");
    log::progress_done();
  }
  CHECK(drain(pty.master).find("quiet please") == std::string::npos);
  int pipe_fds[2];
  REQUIRE(pipe(pipe_fds) == 0);
  {
    StderrTo to(pipe_fds[1]);
    log::set_level(log::Level::Normal);
    log::progress("not a terminal");
    log::progress_done();
  }
  CHECK(drain(pipe_fds[0]).empty());
  close(pipe_fds[0]);
  close(pipe_fds[1]);
  log::set_level(level);
}

// Runs `job` (brute-force nearest-gpu: every inner fold refitted, O(n^4)) on growing fleets with
// stderr on a pseudo-terminal until a run takes over two seconds, so that folds finish after the first
// second with others still to run; what the terminal received, and the last run's seconds.
std::string until_slow(const std::function<void(const model::Dataset&, const model::FitContext&)>& job, double& seconds) {
  Pty pty;
  REQUIRE(pty.slave >= 0);
  const auto level = log::level();
  log::set_level(log::Level::Normal);
  std::string seen;
  seconds = 0;
  for (int n = 14; n <= 64 && seconds < 2; n = n * 3 / 2) {
    model::FitContext c{model::Scheme::UnseenGpu};
    c.exact_refits = true;
    const auto data = fleet(n);
    const auto start = std::chrono::steady_clock::now();
    {
      StderrTo to(pty.slave);
      job(data, c);
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    seen += drain(pty.master);
    if (seconds < 1) CHECK(seen.find("left") == std::string::npos);  // quiet for a short run
  }
  log::set_level(level);
  return seen;
}

TEST_CASE("a cross-validation longer than a second shows its folds and the time left", "[progress]") {
  double seconds = 0;
  const std::string seen = until_slow(
      [](const model::Dataset& d, const model::FitContext& c) { model::cross_validate("nearest-gpu", d, c); }, seconds);
  REQUIRE(seconds >= 2);
  CHECK(seen.find("nearest-gpu: fold ") != std::string::npos);
  CHECK(seen.find(" left") != std::string::npos);
}

TEST_CASE("a report shows one line for all its models, with the stage and the time left", "[progress]") {
  double seconds = 0;
  const std::string seen = until_slow(
      [](const model::Dataset& d, const model::FitContext& c) {
        report::build(d, c, {"thesis-unseen-gpu", "nearest-gpu"}, true);
      },
      seconds);
  REQUIRE(seconds >= 2);
  // The report's line, not one per cross-validation: its stage, the stage's folds, the report's share.
  CHECK(seen.find("report logo: nearest-gpu (model 2/2), fold ") != std::string::npos);
  CHECK(seen.find("% done, about ") != std::string::npos);
  CHECK(seen.find("nearest-gpu: fold ") == std::string::npos);
}

TEST_CASE("a job's progress line is quiet under -q and on a pipe and shows after a second", "[progress]") {
  Pty pty;
  REQUIRE(pty.slave >= 0);
  int pipe_fds[2];
  REQUIRE(pipe(pipe_fds) == 0);
  const auto level = log::level();
  {
    progress::Task task("job", 4);
    task.stage("step one");
    {
      StderrTo to(pty.slave);
      log::set_level(log::Level::Normal);
      progress::advance("first");  // under a second: nothing yet
    }
    CHECK(drain(pty.master).find("job") == std::string::npos);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    {
      StderrTo to(pty.slave);
      log::set_level(log::Level::Quiet);
      progress::advance("quiet");
    }
    CHECK(drain(pty.master).find("job") == std::string::npos);
    std::this_thread::sleep_for(std::chrono::milliseconds(120));  // the line redraws at most ten times a second
    {
      StderrTo to(pipe_fds[1]);
      log::set_level(log::Level::Normal);
      progress::advance("piped");
    }
    CHECK(drain(pipe_fds[0]).empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
    {
      StderrTo to(pty.slave);
      progress::advance("shown");
    }
    // 4 units, all 4 done now: the share and an estimate of what is left.
    CHECK(drain(pty.master).find("job: step one, shown; 100 % done, about 0 s left") != std::string::npos);
    {
      progress::Task nested("inner", 1);  // leaves the open job in charge
      CHECK(progress::active());
    }
    CHECK(progress::active());
  }
  CHECK_FALSE(progress::active());
  close(pipe_fds[0]);
  close(pipe_fds[1]);
  log::set_level(level);
}
