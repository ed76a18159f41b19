#!/usr/bin/env bash
# How the cross-validated reports scale with the number of devices (issue: every report in seconds).
# A benchmark, not a test. For each device count: a synthetic fleet (tests/bench/synthetic_fleet.py,
# 20 workloads) imported into a scratch database, then the wall time of
# `report logo|lovo --model M --format json` for every model and for `--model all`, and the same on the
# AIWC data. With several binaries (e.g. before and after a change) each command runs on each binary in
# turn, ROUNDS times, alternating, so drift of the shared machine hits all alike. Under
# /tmp/volperf-bench.lock.
#   tests/bench/cv_scale.sh COUNTS TIMEOUT_S VOLPERF...
# e.g. ROUNDS=2 MODELS="nearest-gpu all" tests/bench/cv_scale.sh "25 50 100 200 400" 120 /tmp/old build/volperf
# Prints one line per (data, scheme, model): per binary the seconds of each round (">T": no finish).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
counts=${1-"25 50 100 200 400"}
limit=${2:-120}
shift 2 || true
bins=()
for b in "${@:-$root/build/volperf}"; do bins+=("$(realpath "$b")"); done
rounds=${ROUNDS:-1}
schemes=${SCHEMES:-"logo lovo"}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
exec 9>/tmp/volperf-bench.lock
flock 9

# The registry's models (override with MODELS="a b"); a model that does not answer a scheme takes ~0 s.
models=${MODELS:-"thesis-unseen-volume thesis-unseen-gpu loglog-unseen-gpu pooled-loglog pooled-loglog-size nearest-gpu latency-throughput naive-ratio all"}

time_one() {  # binary db scheme model -> seconds or >limit
  local s e rc=0
  s=$(date +%s%N)
  timeout "$limit" "$1" -q --db "$2" report "$3" --model "$4" --format json --out "$scratch/out" >/dev/null 2>&1 || rc=$?
  e=$(date +%s%N)
  if [ "$rc" = 124 ]; then echo ">$limit"; elif [ "$rc" != 0 ]; then echo "rc$rc"; else
    awk -v ns=$((e - s)) 'BEGIN { printf "%.2f", ns / 1e9 }'; fi
}

run_db() {  # label db-stem (one database per binary: each imports with its own schema)
  for scheme in $schemes; do
    for m in $models; do
      declare -A t=()
      for ((r = 0; r < rounds; ++r)); do
        for i in "${!bins[@]}"; do t[$i]+="$(time_one "${bins[$i]}" "$2.$i.sqlite" "$scheme" "$m") "; done
      done
      line="$1	$scheme	$m"
      for i in "${!bins[@]}"; do line+="	${t[$i]% }"; done
      printf '%s\n' "$line"
      unset t
    done
  done
}

for b in "${bins[@]}"; do printf '%s: %s\n' "$b" "$("$b" --version)"; done
printf 'data\tscheme\tmodel'; for b in "${bins[@]}"; do printf '\t%s' "$(basename "$(dirname "$b")")/$(basename "$b")"; done; echo
for n in $counts; do
  python3 "$root/tests/bench/synthetic_fleet.py" "$n" "$scratch/fleet$n"
  for i in "${!bins[@]}"; do
    "${bins[$i]}" -q --db "$scratch/fleet$n.$i.sqlite" import --source synthetic --devices "$scratch/fleet$n/devices.csv" \
      --timings "$scratch/fleet$n/timings.csv" >/dev/null
  done
  run_db "synthetic-$n" "$scratch/fleet$n"
done
if [ -z "${NO_AIWC:-}" ]; then
  for i in "${!bins[@]}"; do
    "${bins[$i]}" -q --db "$scratch/aiwc.$i.sqlite" import --format aiwc --devices "$root/db/external/aiwc/aiwc-devices.csv" \
      --timings "$root/db/external/aiwc/aiwc-kernel-times.csv" >/dev/null 2>&1
  done
  run_db aiwc "$scratch/aiwc"
fi
printf 'load: %s\n' "$(uptime)"
