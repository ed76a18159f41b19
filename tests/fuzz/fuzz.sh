#!/usr/bin/env bash
# The libFuzzer harnesses (tests/fuzz/README.md).
#   fuzz.sh build SOURCE_DIR BUILD_DIR          configure BUILD_DIR with clang (VOLPERF_FUZZ) and build them
#   fuzz.sh run BUILD_DIR NAME SECONDS [OUT]    replay tests/fuzz/regressions/NAME, then fuzz NAME for SECONDS
#                                               from tests/fuzz/seeds/NAME; a finding is left in OUT (default
#                                               BUILD_DIR/findings/NAME) and fails the run
# Exit 77 (CTest: skipped, never passed) where clang or libFuzzer is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mode=${1:?usage: fuzz.sh build|run ...}

case $mode in
build)
  src=${2:?source dir}; build=${3:?build dir}
  command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (Debian: clang)" >&2; exit 77; }
  probe=$(mktemp -d)
  trap 'rm -rf "$probe"' EXIT
  printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' > "$probe/p.cpp"
  clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" 2>/dev/null ||
    { echo "fuzz: clang++ cannot link libFuzzer (Debian: libclang-rt-14-dev)" >&2; exit 77; }
  # -O1 -g: the sanitizers' usual build (readable reports, most of the speed).
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DVOLPERF_FUZZ=ON -DCMAKE_BUILD_TYPE=Release \
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g" >/dev/null
  cmake --build "$build" --target fuzzers -j "$(nproc)"
  ;;
run)
  build=$(cd "${2:?build dir}" && pwd); name=${3:?fuzzer name}; seconds=${4:?seconds}
  out=${5:-$build/findings/$name}
  mkdir -p "$out" && out=$(cd "$out" && pwd)
  binary=$build/tests/fuzz/fuzz_$name
  [ -x "$binary" ] || { echo "fuzz: $binary is not built (fuzz.sh build)" >&2; exit 77; }
  mkdir -p "$out"
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  export TMPDIR=$work
  # -rss_limit_mb: a parser that allocates gigabytes for a few bytes of input is a finding.
  # -error_exitcode=1: libFuzzer's default, 77, is what CTest reads as skipped.
  limits=(-rss_limit_mb=2048 -timeout=20 -error_exitcode=1)
  if [ -d "$here/regressions/$name" ]; then
    for input in "$here/regressions/$name"/*; do
      (cd "$work" && "$binary" "${limits[@]}" "$input" >"$work/replay.log" 2>&1) || {
        cat "$work/replay.log" >&2
        echo "fuzz: $name: regression input $(basename "$input") fails again" >&2
        exit 1
      }
    done
    echo "fuzz: $name: $(ls "$here/regressions/$name" | wc -l) regression input(s) replayed clean"
  fi
  mkdir -p "$work/corpus"
  status=0
  (cd "$work" && "$binary" "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 \
    -artifact_prefix="$out/" "$work/corpus" "$here/seeds/$name" >"$work/fuzz.log" 2>&1) || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log")
  cp "$work/fuzz.log" "$out/fuzz.log"
  if [ "$status" -ne 0 ]; then
    grep -E "ERROR|SUMMARY|==[0-9]+==|runtime error|uncaught|Test unit written" "$work/fuzz.log" | head -20 >&2
    echo "fuzz: $name: finding after ${runs:-?} executions (exit $status); input and log in $out" >&2
    exit 1
  fi
  echo "fuzz: $name: ${runs:-?} executions in ${seconds} s, no finding"
  ;;
*) echo "usage: fuzz.sh build|run ..." >&2; exit 2 ;;
esac
