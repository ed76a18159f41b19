#pragma once
// Independent tasks on the host's cores (cross-validation folds, extrapolation fits).
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace volperf::parallel {

// Calls task(i) once for each i in [0, n) on up to one thread per core, this one included. A shared counter
// hands the indices out and each task writes only its own slot, so what the tasks produce does not depend on
// the number of threads or their timing. The first exception stops the hand-out; it is rethrown here once
// every thread has stopped.
template <class Task>
void for_each_index(std::size_t n, Task&& task) {
  std::atomic<std::size_t> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
        return;
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), std::max<std::size_t>(n, 1));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace volperf::parallel
