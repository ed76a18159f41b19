#include <cstdlib>

#include "cli/run.hpp"

int main(int argc, char** argv) {
  // PoCL's CPU worker threads, left unpinned, at times end up sharing one core: on the 2-vCPU development
  // machine 20-50 % of hydrogen_atom frames then took twice as long, in spells of seconds, and collections
  // did not reproduce. Pinned (PoCL's own option, read when the platform starts), 5-8 %. A value the user
  // set wins; other OpenCL platforms ignore the variable.
  setenv("POCL_AFFINITY", "1", 0);
  return volperf::cli::run(argc, argv);
}
