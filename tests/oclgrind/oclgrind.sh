#!/usr/bin/env bash
# volperf's kernels on a second, strict OpenCL implementation: Oclgrind (Debian's oclgrind), a simulator that
# checks every memory access, data races between work-items and the use of the OpenCL API. Each case renders
# a tiny frame (or runs the micro-benchmarks) under `oclgrind --data-races --check-api`; the case fails on any
# simulator diagnostic, on a non-zero exit, or when the image is off the CPU reference by more than a bound.
#
# Usage: tests/oclgrind/oclgrind.sh VOLPERF GROUP     GROUP: packet16 packet8 scalar split bench
# Exit 0 when every case of the group is clean, 1 when one is not, 77 (CTest: skipped) without oclgrind.
set -uo pipefail
volperf=$1
group=$2
if ! command -v oclgrind >/dev/null; then
  echo "SKIPPED: oclgrind is not installed (Debian package oclgrind; scripts/test installs it as root)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

# Tiny volumes: odd extents that are no multiple of the 16-voxel brick (partial bricks at every high face),
# uint8 and uint16.
"$volperf" -q volumes generate --kind cloud --dims 24 20 18 --out . --name u8 >/dev/null || exit 1
"$volperf" -q volumes generate --kind phantom --dims 21 18 13 --type uint16 --out . --name u16 >/dev/null || exit 1

# Oclgrind reports on stderr; every report carries one of these.
diagnostic='Invalid (read|write|access)|data race|Uninitiali[sz]ed|Oclgrind - |Entity: |Work-group divergence|Unaligned'
# The image against the CPU reference: the renderer tests' bounds are for 64x64 and larger frames; on 16x16
# frames a few edge pixels weigh more, so the bound here only catches a kernel gone wrong.
rmse_bound=0.02
failures=0
cases=0

# simulate OCLGRIND-OPTIONS -- VOLPERF-ARGS...: one volperf command under the simulator; 0 when it exited 0
# with no simulator diagnostic, else it prints what went wrong.
simulate() {
  local options=()
  while [ "$1" != -- ]; do options+=("$1"); shift; done
  shift
  oclgrind --data-races --check-api "${options[@]}" "$volperf" -q --json "$@" >out.json 2>err.txt
  local rc=$?
  local errors
  errors=$(grep -cE "$diagnostic" err.txt)
  [ "$rc" -eq 0 ] && [ "$errors" -eq 0 ] && return 0
  echo "FAIL $name: exit $rc, $errors simulator diagnostics${options[*]:+ (${options[*]})}: volperf $*"
  head -n 12 err.txt | sed 's/^/    /'
  return 1
}

# Oclgrind 21.10 runs some optimised packet kernels wrongly though every access is in bounds: the split
# kernels' images and one-row tiles (--tile-width 8 with 8 lanes) come out wrong there, while the same
# kernels built with -cl-opt-disable in the simulator, and as built on PoCL (tests/unit/test_render_split.cpp,
# test_render_kernel.cpp), render them right. Such a case (unoptimised=1) is checked for diagnostics as
# built, then once more unoptimised, where its image is checked.
unoptimised=0

# run NAME VOLPERF-ARGS...: one checked command.
run() {
  local name=$1
  shift
  cases=$((cases + 1))
  if ! simulate -- "$@"; then failures=$((failures + 1)); return; fi
  if [ "$unoptimised" = 1 ] && ! simulate --build-options -cl-opt-disable -- "$@"; then
    failures=$((failures + 1))
    return
  fi
  if [ "$1" = render ]; then
    # The top-level fields of the pretty-printed JSON (two-space indent), read without a JSON tool.
    local verdict
    verdict=$(awk -v bound="$rmse_bound" '
      /^  "image_rmse": / { rmse = $2; sub(",", "", rmse) }
      /^  "valid": / { valid = $2; sub(",", "", valid) }
      /^  "samples_per_frame": / { samples = $2; sub(",", "", samples) }
      /^    "variant": / { variant = $2; gsub("[\",]", "", variant) }
      /^    "volume_path": / { path = $2; gsub("[\",]", "", path) }
      /^    "image_rmse_vs_unsplit": / { parts = $2; sub(",", "", parts) }
      END {
        ok = rmse != "" && rmse != "null" && rmse + 0 < bound && valid == "true" && samples + 0 > 0
        if (parts != "") { ok = ok && parts != "null" && parts + 0 < bound; path = path " split-vs-unsplit=" parts }
        printf "%s rmse=%s valid=%s samples=%s kernel=%s/%s\n", ok ? "ok" : "bad", rmse, valid, samples, variant, path
      }' out.json)
    case "$verdict" in
      ok*) echo "ok   $name: $verdict" ;;
      *) echo "FAIL $name: $verdict: volperf $*"; failures=$((failures + 1)) ;;
    esac
  else
    echo "ok   $name"
  fi
}

# render NAME VOLUME ARGS...: one frame (plus the counting frame render always adds, with its `touched`
# writes) at 16x16, compared with the CPU reference.
render() {
  local name=$1 volume=$2
  shift 2
  run "$name" render "$volume" --image 16x16 --frames 1 --warmup 0 --compare-reference --rotate 20,35 "$@"
}

# The packet kernel's variants for one packet width.
packet_cases() {
  local p="--packet $1"
  for path in pairs plain; do
    render "$1 u8 $path dvr segments" u8.nhdr $p --volume-path $path --tf-path segments
    render "$1 u8 $path dvr table" u8.nhdr $p --volume-path $path --tf-path table
    render "$1 u8 $path mip" u8.nhdr $p --volume-path $path --mode mip
    render "$1 u8 $path los" u8.nhdr $p --volume-path $path --mode los
  done
  render "$1 u16 plain dvr segments" u16.nhdr $p --volume-path plain --tf-path segments
  render "$1 u16 plain dvr table" u16.nhdr $p --volume-path plain --tf-path table
  render "$1 u16 plain mip" u16.nhdr $p --volume-path plain --mode mip
  render "$1 u16 plain los" u16.nhdr $p --volume-path plain --mode los
  render "$1 u8 nearest" u8.nhdr $p --sampling nearest
  render "$1 u16 nearest" u16.nhdr $p --sampling nearest
  render "$1 u8 shading" u8.nhdr $p --shading
  render "$1 u8 no ERT" u8.nhdr $p --no-ert
  render "$1 u8 no ESS" u8.nhdr $p --no-ess
  render "$1 u8 no ERT no ESS" u8.nhdr $p --no-ert --no-ess --mode mip
  render "$1 u8 step 0.5 (table with opacity correction)" u8.nhdr $p --step 0.5
  render "$1 u8 brick 4" u8.nhdr $p --brick-size 4
  render "$1 u8 tile width 2" u8.nhdr $p --tile-width 2
  unoptimised=$([ "$1" = 8 ] && echo 1 || echo 0)  # a one-row tile with 8 lanes
  render "$1 u8 tile width 8" u8.nhdr $p --tile-width 8
  unoptimised=0
  render "$1 u8 eye inside the volume" u8.nhdr $p --distance 0.5
}

case "$group" in
  packet16) packet_cases 16 ;;
  packet8) packet_cases 8 ;;
  scalar)
    for path in plain image; do
      for mode in dvr mip los iso; do
        render "scalar u8 $path $mode" u8.nhdr --packet 0 --volume-path $path --mode $mode
        render "scalar u16 $path $mode" u16.nhdr --packet 0 --volume-path $path --mode $mode
      done
    done
    render "scalar u8 shading" u8.nhdr --packet 0 --shading
    render "scalar u8 nearest" u8.nhdr --packet 0 --sampling nearest
    render "scalar u8 no ERT no ESS" u8.nhdr --packet 0 --no-ert --no-ess
    render "scalar u8 downsample 2" u8.nhdr --packet 0 --downsample 2
    render "packet u8 downsample 2" u8.nhdr --packet 16 --downsample 2
    ;;
  split)
    # Split parts: each part rendered on its own in the whole camera (the SPLIT kernels), then composited.
    unoptimised=1
    render "split 2 packet 16 pairs" u8.nhdr --packet 16 --volume-path pairs --split 2
    render "split 4 packet 16 plain" u8.nhdr --packet 16 --volume-path plain --split 4
    render "split 2 packet 8 u16" u16.nhdr --packet 8 --split 2
    render "split 2 packet 16 shading" u8.nhdr --packet 16 --split 2 --shading
    render "split 2 packet 16 no ESS" u8.nhdr --packet 16 --split 2 --no-ess
    unoptimised=0
    render "split 2 scalar" u8.nhdr --packet 0 --split 2
    render "split 4 scalar iso" u16.nhdr --packet 0 --split 4 --mode iso
    ;;
  bench)
    # Every micro-benchmark kernel (stream operations, FP32 chains, launch latency) at one width, each result
    # verified by bench itself; and the probe kernel of `devices --check`.
    run "bench kernels" --db bench.sqlite bench --quick --array-mib 0.25 --budget-ms 1 --widths 4
    run "devices --check (probe kernel)" devices --check
    ;;
  *)
    echo "unknown group '$group'" >&2
    exit 2
    ;;
esac
echo "$group: $cases cases, $failures failed"
[ "$failures" -eq 0 ]
