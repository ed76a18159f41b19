#include "scene/schedule.hpp"

#include <algorithm>
#include <stdexcept>

namespace volperf::scene {

std::string to_string(GroupDispatch d) { return d == GroupDispatch::PoclChunks ? "pocl-chunks" : "single"; }

GroupDispatch parse_group_dispatch(const std::string& text) {
  if (text == "single") return GroupDispatch::Single;
  if (text == "pocl-chunks") return GroupDispatch::PoclChunks;
  throw std::invalid_argument("unknown group dispatch '" + text + "'; expected single or pocl-chunks");
}

std::vector<std::size_t> dispatch_runs(std::size_t groups, const GroupSchedule& s) {
  if (s.dispatch == GroupDispatch::Single) return std::vector<std::size_t>(groups, 1);
  const std::size_t units = std::max(1u, s.units);
  std::vector<std::size_t> runs;
  for (std::size_t left = groups; left > 0;) {
    const std::size_t limit = left <= 256 * units * units ? 32 * units : 256 * units;
    const std::size_t run = std::min({limit, (left + units - 1) / units, left});
    runs.push_back(run);
    left -= run;
  }
  return runs;
}

double busiest_unit_cost(const std::vector<double>& costs, const GroupSchedule& s) {
  const std::size_t units = std::max(1u, s.units);
  std::vector<double> busy(units, 0.0);  // when each unit is free again, in cost units
  std::size_t next = 0;
  for (std::size_t run : dispatch_runs(costs.size(), s)) {
    double work = 0;
    for (std::size_t k = 0; k < run; ++k) work += costs[next++];
    *std::min_element(busy.begin(), busy.end()) += work;  // the unit free first takes the run
  }
  return double(units) * *std::max_element(busy.begin(), busy.end());
}

std::vector<double> group_costs(const std::vector<double>& cells, int cells_x, int cells_y, int width, int height,
                                const GroupSchedule& s) {
  const int gw = std::max(1, s.group_width), gh = std::max(1, s.group_height);
  const int groups_x = (width + gw - 1) / gw, groups_y = (height + gh - 1) / gh;
  std::vector<double> out(std::size_t(groups_x) * std::size_t(groups_y), 0.0);
  if (cells_x <= 0 || cells_y <= 0 || cells.size() != std::size_t(cells_x) * std::size_t(cells_y)) return out;
  const double cell_w = double(width) / cells_x, cell_h = double(height) / cells_y;
  // Overlap of [a0, a1) with [b0, b1), as a fraction of the cell's length.
  auto overlap = [](double a0, double a1, double b0, double b1, double length) {
    return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)) / length;
  };
  for (int cy = 0; cy < cells_y; ++cy)
    for (int cx = 0; cx < cells_x; ++cx) {
      const double v = cells[std::size_t(cy) * std::size_t(cells_x) + std::size_t(cx)];
      if (v == 0) continue;
      const double x0 = cx * cell_w, x1 = x0 + cell_w, y0 = cy * cell_h, y1 = y0 + cell_h;
      for (int gy = int(y0) / gh; gy < groups_y && gy * gh < y1; ++gy) {
        const double fy = overlap(y0, y1, gy * gh, std::min(height, (gy + 1) * gh), cell_h);
        for (int gx = int(x0) / gw; gx < groups_x && gx * gw < x1; ++gx)
          out[std::size_t(gy) * std::size_t(groups_x) + std::size_t(gx)] +=
              v * fy * overlap(x0, x1, gx * gw, std::min(width, (gx + 1) * gw), cell_w);
      }
    }
  return out;
}

}  // namespace volperf::scene
