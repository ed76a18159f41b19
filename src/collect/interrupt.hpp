#pragma once
// Ctrl-C during a collection: the first SIGINT or SIGTERM asks the collector to stop after the current
// configuration (the run is then marked partial and can be resumed); a second one ends the process.
namespace volperf::collect {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers
  ~InterruptGuard();  // restores the previous ones
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

bool interrupted();
int interrupt_signal();  // the signal that asked to stop, 0 if none

}  // namespace volperf::collect
