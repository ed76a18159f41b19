#!/usr/bin/env bash
# Ray-caster benchmark (not a unit test: the figures depend on the machine and its load).
#
# With the comparison settings (volperf render's defaults: 512x512, one sample per voxel, 90 degree FOV,
# eye at two half-extents, 1 degree about y per frame, no shading, ramp TF) it times volperf's OpenCL ray
# caster and, back to back on the same data, VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper via
# shared/tools/vtk_fixedpoint_bench.py, which is run from where it is, not copied). Volumes: bonsai 256^3 and
# engine 256x256x128 (decompressed into the work directory) and a generated dense Marschner-Lobb 256^3.
# The whole run holds /tmp/volperf-bench.lock so no two benchmarks overlap; `uptime` is printed beside
# every figure.
#
# Usage: tests/bench/render_bench.sh [FRAMES]
#   VOLPERF        volperf binary (default build/volperf)
#   VOLPERF_SHARED the shared folder with data/volumes and tools (default ../shared, else /work/shared)
#   BENCH_DIR      work directory (default ${TMPDIR:-/tmp}/volperf-render-bench); results.json lands there
#   VTK_PYTHON     a python3 that imports vtk (default: python3, else /usr/bin/python3); NO_VTK=1 skips VTK
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
frames=${1:-20}
volperf=${VOLPERF:-$root/build/volperf}
shared=${VOLPERF_SHARED:-$root/../shared}
[ -d "$shared/data/volumes" ] || shared=/work/shared
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-render-bench}
mkdir -p "$work"
[ -x "$volperf" ] || { echo "render_bench: $volperf not built" >&2; exit 1; }

vtk_python=${VTK_PYTHON:-}
if [ -z "$vtk_python" ]; then
  for p in python3 /usr/bin/python3; do
    if "$p" -c 'import vtk' 2>/dev/null; then vtk_python=$p; break; fi
  done
fi
vtk_tool=$shared/tools/vtk_fixedpoint_bench.py
if [ -n "${NO_VTK:-}" ] || [ -z "$vtk_python" ] || ! command -v xvfb-run >/dev/null || [ ! -f "$vtk_tool" ]; then
  echo "render_bench: VTK comparison skipped (needs python3-vtk9, xvfb and $vtk_tool)" >&2
  vtk_python=""
fi

# Inputs: never written into the shared folder.
for v in bonsai_256x256x256_uint8 engine_256x256x128_uint8; do
  [ -f "$work/$v.raw" ] || gunzip -c "$shared/data/volumes/$v.raw.gz" >"$work/$v.raw"
  cp -f "$shared/data/volumes/$v.nhdr" "$work/$v.nhdr"
  chmod u+w "$work/$v.nhdr"
done
[ -f "$work/marschner_lobb_256.nhdr" ] ||
  "$volperf" -q volumes generate --kind marschner-lobb --dims 256 256 256 --out "$work" --name marschner_lobb_256 >/dev/null

# name | header | raw | dims | the thesis author's OpenCL renderer on PoCL here, ms (shared/NOTES.md)
volumes="bonsai|bonsai_256x256x256_uint8.nhdr|bonsai_256x256x256_uint8.raw|256 256 256|418
engine|engine_256x256x128_uint8.nhdr|engine_256x256x128_uint8.raw|256 256 128|198
marschner-lobb|marschner_lobb_256.nhdr|marschner_lobb_256.raw|256 256 256|1749"

exec 9>/tmp/volperf-bench.lock
flock 9
echo "# $(date -u +%FT%TZ) $(uname -n), frames $frames, $("$volperf" --version)"
printf '%-15s %10s %8s %7s %11s %10s %10s %9s %11s %9s  %s\n' volume "volperf ms" "min" "MAD" "Msamples/s" "RMSE ref" \
  "VTK ms" "VTK/ours" "thesis ms" "thesis/ours" "load (1 min) volperf / VTK"
results="["
while IFS='|' read -r name header raw dims thesis; do
  load_ours=$(cut -d' ' -f1 /proc/loadavg)
  "$volperf" -q --json render "$work/$header" --frames "$frames" --compare-reference >"$work/$name.json"
  read -r median min mad rate rmse < <(python3 - "$work/$name.json" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
print(j["median_ms"], j["min_ms"], j["mad_ms"], j["samples_per_s"] / 1e6, j["image_rmse"])
EOF
)
  vtk_median=nan load_vtk=-
  if [ -n "$vtk_python" ]; then
    load_vtk=$(cut -d' ' -f1 /proc/loadavg)
    # shellcheck disable=SC2086
    xvfb-run -a "$vtk_python" "$vtk_tool" --raw "$work/$raw" --dims $dims --frames "$frames" >"$work/$name.vtk.txt" 2>&1
    vtk_median=$(sed -n 's/^ms\/frame: median \([0-9.]*\).*/\1/p' "$work/$name.vtk.txt")
  fi
  python3 - "$name" "$median" "$min" "$mad" "$rate" "$rmse" "$vtk_median" "$thesis" "$load_ours" "$load_vtk" <<'EOF'
import sys
name, median, mn, mad, rate, rmse, vtk, thesis = sys.argv[1], *map(float, sys.argv[2:9])
print(f"{name:<15} {median:10.1f} {mn:8.1f} {mad:7.2f} {rate:11.0f} {rmse:10.5f} {vtk:10.1f} {vtk / median:9.2f}"
      f" {thesis:11.0f} {thesis / median:9.1f}  {sys.argv[9]} / {sys.argv[10]}")
EOF
  results="$results{\"volume\":\"$name\",\"volperf\":$(cat "$work/$name.json"),\"vtk_median_ms\":\"$vtk_median\",\"thesis_ms\":$thesis,\"load\":\"$load_ours\"},"
done <<<"$volumes"
echo "${results%,}]" >"$work/results.json"
echo "# uptime: $(uptime)"
echo "# raw results: $work/results.json, VTK output: $work/*.vtk.txt"
