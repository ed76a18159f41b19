#!/usr/bin/env bash
# The tests under AddressSanitizer and UndefinedBehaviorSanitizer (GCC), in BUILD (default build/sanitize):
#   tests/sanitize.sh [BUILD] [ctest arguments...]     e.g. tests/sanitize.sh build/sanitize -L unit
# Not part of CI: a second full build does not fit its 15 minutes on two cores (the fuzz.* tests run the
# parsers sanitized there instead). Any sanitizer report aborts the test that made it. Leaks inside the
# OpenCL runtime (PoCL's compiler keeps its caches until exit) are suppressed, volperf's own are not.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/sanitize}
shift || true
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=$flags" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j "$(nproc)" --target volperf volperf_tests
export ASAN_OPTIONS=abort_on_error=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$root/tests/sanitize.supp:print_suppressions=0
cd "$build"
# Left out: the test that runs volperf under `prlimit --as` (200 MiB of address space), where AddressSanitizer
# cannot map its shadow memory and aborts before main ("ReserveShadowMemoryRange failed").
ctest --output-on-failure -j "$(nproc)" -LE "oclgrind|fuzz|kit" -E "address-space limit" "$@"
