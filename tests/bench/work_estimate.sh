#!/usr/bin/env bash
# Estimated against counted work (a benchmark, not a test: it needs the shared volumes and takes a minute).
# For every volume of bench_volumes.sh: `volperf volumes inspect FILE --work --json` (the CPU brick-grid
# pre-pass, render's defaults) against `volperf render FILE --frames 1 --warmup 0 --json` (the kernel's own
# counters at the same settings). Prints per volume the counted and estimated samples and rays, the
# relative error and the estimate's wall time; then the median |estimated - counted| / counted samples
# (target <= 5 %) and the estimate's time on the 256^3 volume (target < 50 ms, the median of 5 runs).
#   tests/bench/work_estimate.sh        env: VOLPERF (binary), BENCH_DIR (work folder), IMAGE, VOLPERF_SHARED, NO_LOCK
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
volperf=${VOLPERF:-$root/build/volperf}
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-work-bench}
image=${IMAGE:-512x512}
source "$root/tests/bench/bench_volumes.sh"
# NO_LOCK=1 skips waiting for /tmp/volperf-bench.lock (then say so with the figures).
if [ -z "${NO_LOCK:-}" ]; then exec 9>/tmp/volperf-bench.lock; flock 9; fi
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for v in "${volumes[@]}"; do
  name=$(basename "$v" .nhdr)
  "$volperf" --json render "$v" --frames 1 --warmup 0 --image "$image" >"$work/$name.render.json"
  for i in 1 2 3 4 5; do "$volperf" --json volumes inspect "$v" --work --image "$image" >"$work/$name.work.$i.json"; done
done
python3 - "$work" "${volumes[@]}" <<'PY'
import json, os, statistics, sys
work, vols = sys.argv[1], sys.argv[2:]
errors = []
print(f"{'volume':34} {'counted samples':>15} {'estimated':>12} {'error':>8} {'counted rays':>12} {'est rays':>10} {'ws MB':>7} {'est ms':>7}")
for v in vols:
    name = os.path.basename(v)[:-5]
    r = json.load(open(f"{work}/{name}.render.json"))
    runs = [json.load(open(f"{work}/{name}.work.{i}.json"))["work"] for i in range(1, 6)]
    w = runs[0]
    counted, rays = r["samples_per_frame"], r["rays_per_frame"]
    ms = statistics.median(x["estimate_ms"] for x in runs)
    err = abs(w["samples"] - counted) / counted if counted > 0 else (0.0 if w["samples"] == 0 else float("inf"))
    if counted > 0: errors.append(err)
    print(f"{name:34} {counted:15.0f} {w['samples']:12.0f} {100*err:7.2f}% {rays:12.0f} {w['rays']:10.0f} "
          f"{w['working_set_bytes']/1e6:7.2f} {ms:7.1f}")
print(f"median |estimated - counted| / counted samples over {len(errors)} volumes with samples: "
      f"{100*statistics.median(errors):.2f} % (max {100*max(errors):.2f} %)")
big = [os.path.basename(v)[:-5] for v in vols if "256x256x256" in v]
for name in big:
    runs = [json.load(open(f"{work}/{name}.work.{i}.json"))["work"] for i in range(1, 6)]
    wall = sorted(r["estimate_ms"] for r in runs)
    cpu = sorted(r.get("estimate_cpu_ms", float("nan")) for r in runs)
    print(f"estimate time on {name} (256^3), 5 runs: wall median {wall[2]:.1f} ms (min {wall[0]:.1f}, max {wall[4]:.1f}), "
          f"CPU median {cpu[2]:.1f} ms (min {cpu[0]:.1f}, max {cpu[4]:.1f}) (target < 50 ms)")
PY
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
