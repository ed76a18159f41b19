#pragma once
// How a device hands a frame's work-groups to its compute units, and what that makes of the frame's time.
// A frame takes as long as its busiest unit, not as its total work over the units. On this host's PoCL
// CPU device (2 threads), in 140 random frames of bonsai at 512 x 512, the busiest thread's counted
// samples times 2 were 1.24x the total at the median and up to 2.0x (all the work in one thread's run of
// groups); the same view turned upside down, the same samples, took up to 17 % longer with 2 threads and
// up to 8 % with 1 (docs/measurements.md, "Dynamic frame prediction"). Device-free, so the frame
// predictor (and plan) can estimate it before anything is rendered.
#include <cstddef>
#include <string>
#include <vector>

namespace volperf::scene {

enum class GroupDispatch {
  // One work-group at a time to whichever unit is free (a GPU's hardware dispatcher, to a first order).
  Single,
  // PoCL's CPU (pthread) driver as Debian 12 ships it (PoCL 3.1, lib/CL/devices/pthread/
  // pthread_scheduler.c, get_wg_index_range): a free thread takes the next run of work-groups in index
  // order, min(32 x threads, remaining / threads rounded up) of them while at most 256 x threads^2
  // remain, else up to 256 x threads. At 512 x 512 with 32 x 32-pixel groups and 2 threads that is a
  // quarter of the image per run.
  PoclChunks,
};
std::string to_string(GroupDispatch dispatch);          // single, pocl-chunks
GroupDispatch parse_group_dispatch(const std::string&);  // throws std::invalid_argument

struct GroupSchedule {
  int group_width = 1, group_height = 1;  // pixels one work-group covers
  unsigned units = 1;                     // compute units that run work-groups at the same time
  GroupDispatch dispatch = GroupDispatch::Single;
};

// The runs of work-groups, in index order, that `dispatch` hands out for `groups` groups (Single: one each).
std::vector<std::size_t> dispatch_runs(std::size_t groups, const GroupSchedule& schedule);

// The busiest unit's total cost times the number of units when work-groups with `costs` (in the
// device's index order, x fastest) are handed out as the schedule says, each run to the unit that is free
// first. Equals the sum of the costs when the units finish together, and is never below it.
double busiest_unit_cost(const std::vector<double>& costs, const GroupSchedule& schedule);

// Each work-group's share of a coarse grid of values over the image (cells_x x cells_y cells, row-major
// from the top-left, each the total of its cell), by the area the group covers of each cell; groups in
// the device's index order. Totals are kept: the groups' costs sum to the cells' (parts of groups past
// the image's edge cover nothing).
std::vector<double> group_costs(const std::vector<double>& cells, int cells_x, int cells_y, int width, int height,
                                const GroupSchedule& schedule);

}  // namespace volperf::scene
