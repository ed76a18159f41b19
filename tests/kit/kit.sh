#!/usr/bin/env bash
# Tests of the collector kit (cmake/Packaging.cmake), one CTest test per mode:
#   package  builds the tarball and the .deb with cpack into BUILD/kit-test and unpacks the tarball (fixture)
#   tarball  moves the kit to a new folder and runs it there in a clean environment (env -i)
#   ldd      every library resolves, the bundled ones from the kit's lib/, glibc and libstdc++ from the node
#   deb      the .deb's Depends (from dpkg-shlibdeps) and that it carries no bundled library
#   icd      volperf-gpu-run's fallback: no ICD file but the library present -> a private vendors folder
#   gpu-run  volperf-gpu-run --quick --allow-cpu end to end on PoCL (never GPU rows), and exit 4 without a GPU
# Usage: kit.sh MODE BUILD_DIR
set -uo pipefail
mode=${1:?mode}
build=$(cd "${2:?build folder}" && pwd)
work="$build/kit-test"
fail() { echo "FAILED: $*"; exit 1; }
clean_env=(env -i PATH=/usr/bin:/bin)
kit() { ls -d "$work"/unpacked/volperf-*-Linux-* 2>/dev/null | head -n 1; }

# from_empty_folder BIN SCRATCH: an installed volperf used as a new user would, from an empty folder in a clean
# environment with neither --db nor --volumes: the shipped volumes come from the install's share/volperf, the
# database is ~/.local/share/volperf/volperf.sqlite, and collect, plan and report summary work.
from_empty_folder() {
  local bin=$1 scratch=$2
  mkdir -p "$scratch/empty" "$scratch/home"
  local run=("${clean_env[@]}" HOME="$scratch/home" VOLPERF_LOCK_DIR="$scratch")
  (cd "$scratch/empty" && "${run[@]}" "$bin" -q collect --quick --configs 1 >/dev/null) ||
    fail "collect --quick from an empty folder ($bin)"
  local db="$scratch/home/.local/share/volperf/volperf.sqlite"
  [ -f "$db" ] || fail "collect from an empty folder did not use the default database $db"
  local runs
  runs=$(sqlite3 "$db" "SELECT count(*) FROM run WHERE kind = 'collect' AND status = 'complete'")
  [ "$runs" = 1 ] || fail "the default database holds $runs complete collect runs, expected 1"
  local volumes
  volumes=$(sqlite3 "$db" "SELECT count(*) FROM volume")
  [ "$volumes" = 3 ] || fail "the shipped volumes were not all collected ($volumes of 3)"
  (cd "$scratch/empty" && "${run[@]}" "$bin" plan --file-size 2000000 --fps 25 --top 3 >"$scratch/plan.txt") ||
    fail "plan from an empty folder"
  grep -q "meet\|No " "$scratch/plan.txt" || fail "plan printed no answer: $(cat "$scratch/plan.txt")"
  (cd "$scratch/empty" && "${run[@]}" "$bin" -q report summary --format md >/dev/null) || fail "report summary from an empty folder"
  [ -s "$scratch/empty/reports/summary.md" ] || fail "report summary wrote no reports/summary.md in the working folder"
  [ "$(ls -A "$scratch/empty")" = reports ] || fail "the empty folder got more than reports/: $(ls -A "$scratch/empty")"
}

case "$mode" in
package)
  rm -rf "$work" && mkdir -p "$work/unpacked"
  cpack --config "$build/CPackConfig.cmake" -B "$work" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack"; }
  version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
  tarball="$work/volperf-$version-Linux-$(uname -m).tar.gz"
  [ -f "$tarball" ] || { ls "$work"; fail "no $tarball"; }
  ls "$work"/volperf_"$version"_*.deb >/dev/null 2>&1 || { ls "$work"; fail "no .deb for $version"; }
  tar -xzf "$tarball" -C "$work/unpacked" || fail "cannot unpack $tarball"
  k=$(kit)
  for f in bin/volperf bin/volperf-gpu-run share/volperf/scripts/nightly share/volperf/scripts/slurm/submit \
           share/volperf/scripts/slurm/collect-array.sbatch share/volperf/scripts/slurm/merge.sbatch \
           share/volperf/scripts/systemd/volperf-nightly.timer share/volperf/db/volumes/fuel_64x64x64_uint8.nhdr; do
    [ -e "$k/$f" ] || fail "the kit lacks $f"
  done
  echo "kit: $(du -sh "$tarball" | cut -f1) $(basename "$tarball"), $(ls "$k/lib" | wc -l) bundled libraries"
  ;;
tarball)
  here=$(mktemp -d /tmp/volperf-kit.XXXXXX)
  trap 'rm -rf "$here"' EXIT
  cp -a "$(kit)" "$here/moved kit" || fail "copy the kit"
  k="$here/moved kit"
  version=$("${clean_env[@]}" "$k/bin/volperf" --version) || fail "--version from $k: $version"
  want=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
  grep -q "^$want (" <<<"$version" || fail "--version printed '$version', the package is $want"
  readelf -d "$k/bin/volperf" | grep -q 'R.*PATH.*\[\$ORIGIN/../lib\]' || fail "bin/volperf's RPATH is not \$ORIGIN/../lib"
  (cd / && "${clean_env[@]}" "$k/bin/volperf" --json devices >"$here/devices.json") || fail "devices --json"
  grep -q '"fingerprint"' "$here/devices.json" || fail "devices --json lists no device"
  # The device lock goes in this test's folder: a collector elsewhere on this machine must not refuse it.
  (cd "$here" && "${clean_env[@]}" VOLPERF_LOCK_DIR="$here" "$k/bin/volperf" --db "$here/fresh.sqlite" --quiet collect --quick --no-bench \
    --configs 2 --volumes "$k/share/volperf/db/volumes/fuel_64x64x64_uint8.nhdr") || fail "collect --quick from the kit"
  "${clean_env[@]}" "$k/bin/volperf" --db "$here/fresh.sqlite" db check || fail "db check"
  runs=$(sqlite3 "$here/fresh.sqlite" "SELECT count(*) FROM run WHERE kind = 'collect' AND status = 'complete'")
  [ "$runs" = 1 ] || fail "the fresh database holds $runs complete collect runs, expected 1"
  # The kit's nightly script finds the kit's binary and volumes by itself.
  "${clean_env[@]}" VOLPERF_LOCK_DIR="$here" VOLPERF_DB="$here/nightly.sqlite" VOLPERF_LOG_DIR="$here/logs" \
    VOLPERF_COLLECT_ARGS="--quick --no-bench --configs 1" "$k/share/volperf/scripts/nightly" || fail "the kit's nightly"
  grep -q "^# binary: $k/bin/volperf " "$here"/logs/nightly-*.log || fail "nightly did not use the kit's binary"
  from_empty_folder "$k/bin/volperf" "$here/anywhere"
  echo "kit ran from '$k' in a clean environment: $version"
  ;;
ldd)
  k=$(kit)
  out=$("${clean_env[@]}" ldd "$k/bin/volperf") || fail "ldd"
  echo "$out"
  ! grep -q "not found" <<<"$out" || fail "ldd: a library is not found"
  for lib in libsqlite3.so libpng16.so libz.so libcsv.so libOpenCL.so; do
    path=$(awk -v l="$lib" 'index($1, l) == 1 && $2 == "=>" {print $3}' <<<"$out")
    [ -n "$path" ] && [ "$(realpath "$(dirname "$path")")" = "$(realpath "$k/lib")" ] ||
      fail "$lib resolves to '${path:-nothing}', not from the kit's lib/"
  done
  for lib in libc.so libstdc++.so libgcc_s.so libm.so ld-linux; do
    ! ls "$k/lib" | grep -q "^$lib" || fail "the kit bundles $lib, which must come from the node"
  done
  ;;
deb)
  deb=$(ls "$work"/volperf_*.deb | head -n 1)
  info=$(dpkg-deb -I "$deb") || fail "dpkg-deb -I $deb"
  echo "$info"
  depends=$(sed -n 's/^ Depends: //p' <<<"$info")
  for pkg in libc6 libstdc++6 libsqlite3-0 libpng16-16 zlib1g libcsv3 ocl-icd-libopencl1; do
    grep -q "\b$pkg\b" <<<"$depends" || fail "Depends lacks $pkg: $depends"
  done
  files=$(dpkg-deb -c "$deb")
  grep -q '\./usr/bin/volperf$' <<<"$files" || fail "the .deb has no /usr/bin/volperf"
  grep -q '\./usr/share/volperf/scripts/slurm/submit$' <<<"$files" || fail "the .deb has no Slurm scripts"
  ! grep -q '\./usr/lib/lib' <<<"$files" || fail "the .deb carries bundled libraries: $(grep '/usr/lib/lib' <<<"$files")"
  # Unpacked (not installed: this machine's /usr stays as it is), its binary runs on Debian's libraries.
  here=$(mktemp -d /tmp/volperf-deb.XXXXXX)
  trap 'rm -rf "$here"' EXIT
  dpkg-deb -x "$deb" "$here" || fail "dpkg-deb -x"
  "${clean_env[@]}" "$here/usr/bin/volperf" --version >/dev/null || fail "the .deb's volperf does not start"
  out=$("${clean_env[@]}" ldd "$here/usr/bin/volperf")
  ! grep -q "not found" <<<"$out" || fail "the .deb's volperf: a library is not found: $out"
  # Its share/volperf beside its bin: found as /usr/share/volperf would be once installed.
  from_empty_folder "$here/usr/bin/volperf" "$here/anywhere"
  ;;
icd)
  here=$(mktemp -d /tmp/volperf-icd.XXXXXX)
  trap 'rm -rf "$here"' EXIT
  mkdir "$here/no-icd-files"
  k=$(kit)
  # A node whose loader finds no ICD file: only the library is there (PoCL's stands in for the vendor's).
  "${clean_env[@]}" OCL_ICD_VENDORS="$here/no-icd-files" "$k/bin/volperf-gpu-run" --check-only --allow-cpu \
    "$here/none" >"$here/none.out" 2>&1
  rc=$?
  [ "$rc" = 4 ] || { cat "$here/none.out"; fail "no platform and no vendor library: exit $rc, expected 4"; }
  grep -q "error: no usable GPU OpenCL platform" "$here/none.out" || { cat "$here/none.out"; fail "no clear line for exit 4"; }
  "${clean_env[@]}" OCL_ICD_VENDORS="$here/no-icd-files" VOLPERF_OPENCL_VENDOR_LIBS=libpocl.so.2 \
    "$k/bin/volperf-gpu-run" --check-only --allow-cpu "$here/out" >"$here/out.txt" 2>&1
  rc=$?
  cat "$here/out.txt"
  [ "$rc" = 0 ] || fail "with the library present: exit $rc"
  icd="$here/out/opencl-vendors/volperf-libpocl.so.2.icd"
  [ -f "$icd" ] || fail "no $icd"
  lib=$(cat "$icd")
  case "$lib" in /*libpocl.so.2) [ -e "$lib" ] || fail "$icd names $lib, which does not exist" ;;
                 *) fail "$icd names '$lib', not an absolute path to libpocl.so.2" ;; esac
  grep -q "private vendors folder $here/out/opencl-vendors" "$here/out/run.log" || fail "run.log does not say it used the folder"
  grep -q '"usable": true' "$here/out/devices-check.json" || fail "devices --check found no usable device"
  ;;
gpu-run)
  here=$(mktemp -d /tmp/volperf-gpurun.XXXXXX)
  trap 'rm -rf "$here"' EXIT
  k=$(kit)
  if ! grep -q '"device_type": "gpu"' <("${clean_env[@]}" "$k/bin/volperf" --json devices 2>/dev/null); then
    "${clean_env[@]}" "$k/bin/volperf-gpu-run" --check-only "$here/cpu-only" >"$here/cpu-only.txt" 2>&1
    rc=$?
    [ "$rc" = 4 ] || { cat "$here/cpu-only.txt"; fail "a CPU-only node without --allow-cpu: exit $rc, expected 4"; }
  fi
  t0=$(date +%s)
  (cd "$here" && "${clean_env[@]}" "$k/bin/volperf-gpu-run" --quick --allow-cpu --budget-s 240 out) >"$here/run.txt" 2>&1
  rc=$?
  cat "$here/run.txt"
  [ "$rc" = 0 ] || fail "volperf-gpu-run --quick --allow-cpu: exit $rc"
  for f in volperf.sqlite run.log environment.txt devices.json devices-check.json bench.json collect-defaults.json \
           collect-1024.json frame.json frame.csv db-info.json; do
    [ -s "$here/out/$f" ] || fail "OUTDIR lacks $f"
  done
  db="$here/out/volperf.sqlite"
  counts=$(sqlite3 "$db" "SELECT group_concat(kind || '=' || n, ' ') FROM (SELECT kind, count(*) n FROM run
                           WHERE status = 'complete' GROUP BY kind ORDER BY kind)")
  [ "$counts" = "bench=1 collect=2 frame=1" ] || fail "complete runs: '$counts', expected bench=1 collect=2 frame=1"
  big=$(sqlite3 "$db" "SELECT count(*) FROM run WHERE kind = 'collect' AND json_extract(parameters, '$.image[0]') = 1024
                       AND json_extract(parameters, '$.image[1]') = 1024")
  [ "$big" = 1 ] || fail "no collect run at 1024x1024 (parameters: $(sqlite3 "$db" "SELECT parameters FROM run WHERE kind = 'collect'"))"
  grep -q "every step ran" "$here/out/run.log" || fail "run.log does not end with every step run"
  echo "volperf-gpu-run --quick --allow-cpu on PoCL: $(($(date +%s) - t0)) s"
  ;;
*) fail "unknown mode $mode" ;;
esac
