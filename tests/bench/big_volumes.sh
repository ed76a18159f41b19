#!/usr/bin/env bash
# Big-volume benchmark (not a unit test: the figures depend on the machine, its disk and its load): the
# streamed passes, plan's pass cache, the generator, the resampler and render's set-up and memory on
# volumes of 1 GiB and more. Prints one line per measurement with the wall time and the process's peak
# resident memory (volperf -v: VmHWM).
#
# Usage: tests/bench/big_volumes.sh [EDGE] [HUGE_EDGE]
#   EDGE       the cube edge of the in-cache volumes (default 1024: 1 GiB uint8)
#   HUGE_EDGE  the cube edge of the larger-than-RAM volume (default 0: skipped; 3250 is 34 GB)
#   VOLPERF    volperf binary (default build/volperf)
#   BENCH_DIR  work directory (default ${TMPDIR:-/tmp}/volperf-big-bench); needs the volumes' bytes free
#   DB         a database with collected runs for plan (default db/volperf.sqlite, copied, never written)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
edge=${1:-1024}
huge=${2:-0}
volperf=${VOLPERF:-$root/build/volperf}
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-big-bench}
db=${DB:-$root/db/volperf.sqlite}
mkdir -p "$work"
[ -x "$volperf" ] || { echo "big_volumes: $volperf not built" >&2; exit 1; }
[ -f "$db" ] || { echo "big_volumes: $db missing (run scripts/setup, or give DB=...)" >&2; exit 1; }

exec 9>/tmp/volperf-bench.lock
flock 9
echo "# $(date -u +%FT%TZ) $(uname -n), $("$volperf" --version), edge $edge, huge $huge"
printf '%-46s %9s %12s  %s\n' measurement "wall s" "peak RSS" "load (1 min)"

# measure NAME COMMAND...: wall time and the peak resident memory volperf -v reports.
measure() {
  local name=$1
  shift
  local start end peak
  start=$(date +%s.%N)
  peak=$("$volperf" -v "$@" 2>&1 >/dev/null | sed -n 's/.*peak resident memory \(.*\) (.*/\1/p' | tail -1)
  end=$(date +%s.%N)
  printf '%-46s %9.2f %12s  %s\n' "$name" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" "${peak:--}" \
    "$(cut -d' ' -f1 /proc/loadavg)"
}

stem=cloud_${edge}x${edge}x${edge}_uint8
rm -f "$work/$stem".*
measure "generate cloud ${edge}^3" volumes generate --kind cloud --dims "$edge" "$edge" "$edge" --out-dir "$work"
measure "generate phantom ${edge}^3" volumes generate --kind phantom --dims "$edge" "$edge" "$edge" --out-dir "$work"
measure "resample hydrogen_atom to ${edge}^3" volumes resample "$root/db/volumes/hydrogen_atom_128x128x128_uint8.nhdr" \
  --dims "$edge" "$edge" "$edge" --out-dir "$work" --name hydrogen_${edge}
for round in 1 2 3; do
  measure "inspect --work ${edge}^3 (page cache), round $round" volumes inspect "$work/$stem.nhdr" --work --collect-sequence
done
if [ "$(id -u)" -eq 0 ] && sync && echo 3 >/proc/sys/vm/drop_caches 2>/dev/null; then
  measure "inspect --work ${edge}^3 (cold: caches dropped)" volumes inspect "$work/$stem.nhdr" --work --collect-sequence
fi
for round in 1 2 3; do
  cp "$db" "$work/plan.sqlite"  # a fresh copy: nothing of this file cached yet
  "$volperf" -q --db "$work/plan.sqlite" db init >/dev/null
  measure "plan --volume ${edge}^3, first call, round $round" --db "$work/plan.sqlite" plan --volume "$work/$stem.nhdr" --fps 10
  measure "plan --volume ${edge}^3, second call, round $round" --db "$work/plan.sqlite" plan --volume "$work/$stem.nhdr" --fps 10
done
measure "render ${edge}^3, 3 frames 512x512 (probe)" render "$work/$stem.nhdr" --frames 3
measure "render ${edge}^3, 3 frames, pairs" render "$work/$stem.nhdr" --frames 3 --packet 16 --volume-path pairs
measure "render ${edge}^3, 3 frames, plain" render "$work/$stem.nhdr" --frames 3 --packet 16 --volume-path plain

if [ "$huge" -gt 0 ]; then
  hstem=phantom_${huge}x${huge}x${huge}_uint8
  [ -f "$work/$hstem.nhdr" ] || measure "generate phantom ${huge}^3" volumes generate --kind phantom --dims "$huge" "$huge" "$huge" --out-dir "$work"
  measure "inspect --work ${huge}^3" volumes inspect "$work/$hstem.nhdr" --work --collect-sequence
  "$volperf" -q --db "$work/plan.sqlite" db init >/dev/null
  measure "plan --volume ${huge}^3, first call" --db "$work/plan.sqlite" plan --volume "$work/$hstem.nhdr" --fps 10
  measure "plan --volume ${huge}^3, second call" --db "$work/plan.sqlite" plan --volume "$work/$hstem.nhdr" --fps 10
fi
