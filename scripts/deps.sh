# Sourced by scripts/setup and scripts/test: makes sure the Debian 12 packages volperf needs are present.
# As root it installs what is missing; otherwise it prints the exact apt-get line and stops.
# dpkg-dev (dpkg-shlibdeps) and file: the .deb's Depends, from shlibdeps (`cmake --build build --target package`).
VOLPERF_PACKAGES="g++ cmake ninja-build git pkg-config libsqlite3-dev sqlite3 libeigen3-dev libcli11-dev \
nlohmann-json3-dev catch2 ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo \
zlib1g-dev libpng-dev libcsv-dev dpkg-dev file"

# Only the tests use these (the HTML report is opened in headless Chromium; the fleet test starts a real
# single-node Slurm with munge; the kernels run under the Oclgrind simulator; clang and its runtime build the
# libFuzzer harnesses); setup does not need them and the test that needs one skips, saying why,
# when it is missing.
VOLPERF_TEST_PACKAGES="chromium slurm-wlm munge oclgrind clang libclang-rt-14-dev"

volperf_missing_packages() {
  local missing="" p
  for p in ${1:-$VOLPERF_PACKAGES}; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
  done
  echo "$missing"
}

volperf_ensure_packages() {
  local missing
  missing=$(volperf_missing_packages)
  [ -z "$missing" ] && return 0
  if [ "$(id -u)" -eq 0 ]; then
    echo "volperf: installing missing packages:$missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >&2 && apt-get install -y -q --no-install-recommends $missing >&2 || {
      echo "volperf: error: apt-get install failed" >&2
      exit 1
    }
  else
    echo "volperf: error: missing Debian packages; install them with:" >&2
    echo "  sudo apt-get install -y$missing" >&2
    exit 1
  fi
}

volperf_ensure_test_packages() {
  local missing
  missing=$(volperf_missing_packages "$VOLPERF_TEST_PACKAGES")
  [ -z "$missing" ] && return 0
  if [ "$(id -u)" -eq 0 ]; then
    echo "volperf: installing test packages:$missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -q && apt-get install -y -q --no-install-recommends $missing; } >&2 ||
      echo "volperf: warning: could not install$missing; the tests that need it will be skipped" >&2
  else
    echo "volperf: note: test packages missing ($missing); as root: apt-get install -y$missing" >&2
  fi
}

volperf_build() {
  local root=$1
  # -O2 without debug information: a third less compile time on CI's two cores (configure your own
  # build directory with -DCMAKE_BUILD_TYPE=RelWithDebInfo to debug).
  cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" >&2
  cmake --build "$root/build" -j "$(nproc)" >&2
}
