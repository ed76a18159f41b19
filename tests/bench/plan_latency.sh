#!/usr/bin/env bash
# Wall time of one `volperf plan` query against the full embedded catalog (the issue's target: < 100 ms).
# A benchmark, not a test: run it by hand on a database with collected timings, e.g. after scripts/setup.
#   tests/bench/plan_latency.sh [DB] [RUNS]
# Prints the cold query (cross-validations computed and cached) and the median, min and max of the warm
# ones, with the load average, under /tmp/volperf-bench.lock so two benchmarks never overlap.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
db=${1:-$root/db/volperf.sqlite}
runs=${2:-30}
vp=$root/build/volperf
query=(--db "$db" --json plan --file-size 134217728 --fps 25 --image 1024x1024)

exec 9>/tmp/volperf-bench.lock
flock 9
ms() { local s e; s=$(date +%s%N); "$vp" "${query[@]}" >/dev/null 2>&1; e=$(date +%s%N); echo $(( (e - s) / 1000 )); }

sqlite3 "$db" "DELETE FROM plan_cache" 2>/dev/null || true
cold=$(ms)
times=()
for _ in $(seq "$runs"); do times+=("$(ms)"); done
printf 'volperf %s\n' "${query[*]}"
printf '%s\n' "${times[@]}" | sort -n | awk -v cold="$cold" -v runs="$runs" '
  { a[NR] = $1 }
  END {
    median = (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
    printf "cold (plan_cache emptied): %.1f ms\n", cold / 1000
    printf "warm, %d runs: median %.1f ms, min %.1f ms, max %.1f ms\n", runs, median / 1000, a[1] / 1000, a[NR] / 1000
  }'
"$vp" --version
printf 'load: %s\n' "$(uptime)"
