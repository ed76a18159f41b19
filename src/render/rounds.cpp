#include "render/rounds.hpp"

namespace volperf::render {

void run_rounds(int rounds, std::size_t items, const RoundsSteps& steps) {
  auto stopped = [&] { return steps.stop && steps.stop(); };
  for (int round = 0; round < rounds && !stopped(); ++round) {
    for (std::size_t item = 0; item < items && !stopped(); ++item) steps.slice(round, item);
    if (steps.after_round) steps.after_round(round);
  }
}

}  // namespace volperf::render
