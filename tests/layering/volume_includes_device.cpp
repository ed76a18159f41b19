// Must not compile: volume/ may not use the device (docs/architecture.md, "Module map"). The test
// layering.forbidden_include builds this with volperf_volume's include path and expects this include to be
// missing; layering.allowed_include builds the same with an include volume/ may use.
#ifdef VOLPERF_PROBE_ALLOWED
#include "volume/volume.hpp"
#else
#include "device/discovery.hpp"
#endif
