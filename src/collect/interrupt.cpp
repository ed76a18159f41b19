#include "collect/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace volperf::collect {

static std::atomic<int> stop_signal{0};
static struct sigaction previous_int, previous_term;

static void on_signal(int sig) {
  if (stop_signal.load() != 0) {
    // Second request: the user means it. Default action, so the exit status says which signal.
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  stop_signal.store(sig);
  static const char message[] =
      "\nvolperf: stopping after the current configuration (again to abort now; the run can be resumed)\n";
  (void)!write(STDERR_FILENO, message, sizeof message - 1);
}

InterruptGuard::InterruptGuard() {
  stop_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

bool interrupted() { return stop_signal.load() != 0; }
int interrupt_signal() { return stop_signal.load(); }

}  // namespace volperf::collect
