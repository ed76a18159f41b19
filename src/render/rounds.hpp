#pragma once
// Timing in interleaved rounds, the one loop collect (a volume's configurations) and frame (its sequences)
// time with: every item gets one slice per round, in order, instead of all its repetitions back to back.
// On a shared machine the load comes in bursts (a compile next door slows every kernel for seconds), and an
// item's median over rounds seconds apart is far less affected by one burst than the median of repeats
// inside it; a burst touches every item a little instead of a few items entirely.
#include <cstddef>
#include <functional>

namespace volperf::render {

struct RoundsSteps {
  std::function<void(int round, std::size_t item)> slice;  // time one slice of one item
  std::function<void(int round)> after_round;              // between rounds (e.g. a drift probe); optional
  std::function<bool()> stop;                              // checked before every slice (an interruption); optional
};

// `rounds` rounds over items 0 .. items - 1.
void run_rounds(int rounds, std::size_t items, const RoundsSteps& steps);

}  // namespace volperf::render
