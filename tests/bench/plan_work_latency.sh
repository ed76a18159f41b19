#!/usr/bin/env bash
# What the work path adds to `volperf plan --volume FILE` (target: pre-pass + work model < 100 ms for 256^3).
# Alternating rounds on one database: A = plan --file-size (size model), B = plan --volume FILE (the file's
# estimated work over the collector's 20-configuration sequence, then work-rates). B's JSON reports
# basis.work_estimate_ms (the pre-pass) and basis.work_model_ms (fit + predict; its cross-validation comes
# from plan_cache after the first query); the script prints their median, min and max and the whole-command
# wall times of A and B (B also reads, hashes and counts the file, which --volume did before).
#   tests/bench/plan_work_latency.sh DB FILE [ROUNDS]     env: VOLPERF, NO_LOCK
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
vp=${VOLPERF:-$root/build/volperf}
db=$1 file=$2 rounds=${3:-10}
bytes=$(stat -c %s "${file%.nhdr}.raw" 2>/dev/null || echo 16777216)
# NO_LOCK=1 skips waiting for /tmp/volperf-bench.lock (then say so with the figures).
if [ -z "${NO_LOCK:-}" ]; then exec 9>/tmp/volperf-bench.lock; flock 9; fi
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
"$vp" --db "$db" --json plan --volume "$file" --fps 10 >/dev/null  # fills plan_cache
out=$(mktemp -d)
for i in $(seq "$rounds"); do
  s=$(date +%s%N); "$vp" --db "$db" --json plan --file-size "$bytes" --fps 10 >/dev/null; e=$(date +%s%N)
  echo "A $(( (e - s) / 1000 ))" >>"$out/times"
  s=$(date +%s%N); "$vp" --db "$db" --json plan --volume "$file" --fps 10 >"$out/b$i.json"; e=$(date +%s%N)
  echo "B $(( (e - s) / 1000 ))" >>"$out/times"
done
python3 - "$out" "$rounds" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
t = {"A": [], "B": []}
for line in open(f"{out}/times"):
    k, us = line.split(); t[k].append(int(us) / 1000)
est = [json.load(open(f"{out}/b{i}.json"))["basis"]["work_estimate_ms"] for i in range(1, n + 1)]
mod = [json.load(open(f"{out}/b{i}.json"))["basis"]["work_model_ms"] for i in range(1, n + 1)]
basis = json.load(open(f"{out}/b1.json"))["basis"]
f = lambda v: f"median {statistics.median(v):.1f} ms (min {min(v):.1f}, max {max(v):.1f})"
print(f"volume step: {basis['volume_basis']}: {basis['volume_basis_note']}")
print(f"pre-pass (work_estimate_ms): {f(est)}")
print(f"work model (work_model_ms):  {f(mod)}")
print(f"pre-pass + model:            {f([a + b for a, b in zip(est, mod)])}")
print(f"A plan --file-size wall:     {f(t['A'])}")
print(f"B plan --volume wall:        {f(t['B'])}")
PY
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
