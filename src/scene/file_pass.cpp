#include "scene/file_pass.hpp"

#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "volume/slabs.hpp"

namespace volperf::scene {
namespace {

// Slabs in flight: the one being read and summarised, and those the hash thread has still to take.
constexpr int buffers = 3;

// The hash thread: takes the slabs in order and hashes them; a slab's buffer is free again once hashed.
class HashThread {
 public:
  HashThread(volume::ContentHasher& hasher, std::array<volume::Slab, buffers>& slabs)
      : hasher_(hasher), slabs_(slabs), thread_([this] { run(); }) {}
  ~HashThread() { stop(); }

  void wait_free(int b) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !busy_[b]; });
  }
  void push(int b) {
    {
      std::lock_guard lock(mutex_);
      busy_[b] = true;
      queue_.push_back(b);
    }
    changed_.notify_all();
  }
  // Every pushed slab hashed, and the thread ended.
  void stop() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run() {
    for (;;) {
      int b;
      {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return done_ || !queue_.empty(); });
        if (queue_.empty()) return;
        b = queue_.front();
        queue_.pop_front();
      }
      hasher_.add(slabs_[b]);
      {
        std::lock_guard lock(mutex_);
        busy_[b] = false;
      }
      changed_.notify_all();
    }
  }

  volume::ContentHasher& hasher_;
  std::array<volume::Slab, buffers>& slabs_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<int> queue_;
  std::array<bool, buffers> busy_{};
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

FilePass pass_file(const volume::Header& header, const FilePassOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  FilePass out;
  out.volume = volume::descriptor(header);
  volume::SlabReader reader(header, o.slab_bytes);
  const auto& v = out.volume;
  volume::StatsAccumulator stats(v.dims, v.storage, o.noise_threshold, o.stats_brick_size);
  volume::ContentHasher hasher(v.dims, v.source_type, v.storage);
  std::optional<BrickSummaryBuilder> bricks;
  if (o.bricks) bricks.emplace(v.dims, v.spacing, v.storage, summary_brick_size(v.dims, o.work_brick_size));

  const std::size_t slab_values = std::size_t(reader.rows_per_slab()) * v.dims[0];
  const std::size_t slab_bytes = slab_values * volume::storage_bytes_per_voxel(v.storage);
  std::array<std::vector<std::uint8_t>, buffers> memory;
  for (auto& m : memory) m.resize(slab_bytes);  // uint16 values are 2-byte aligned in a vector's storage
  std::array<volume::Slab, buffers> slabs;
  {
    HashThread hash(hasher, slabs);
    for (int b = 0;; b = (b + 1) % buffers) {
      hash.wait_free(b);
      if (!reader.next(slabs[b], memory[b].data())) break;
      hash.push(b);
      stats.add(slabs[b]);
      if (bricks) bricks->add(slabs[b]);
    }
    hash.stop();
  }
  out.volume.value_min = reader.value_min();
  out.volume.value_max = reader.value_max();
  out.volume.disk_bytes = reader.disk_bytes();
  out.stats = stats.finish();
  out.content_hash = hasher.finish();
  if (bricks) out.bricks = bricks->finish();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace volperf::scene
