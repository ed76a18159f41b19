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
# SHAPES="base archs1 archs50 missing unbalanced repeated ties" (default base) repeats every count on each of
# the generator's data shapes (synthetic_fleet.py --shape), so no fast path holds on one shape only.
# Prints one line per (data, scheme, model): per binary the wall seconds of each round (">T": no finish)
# and, in brackets, the CPU seconds (user + system) of the last; then the growth table: per scheme,
# model and binary the median wall (CPU) seconds at each device count and the exponent of the last
# doubling of CPU time (time ~ n^k between the two largest counts that finished), and with two
# binaries the outputs of the last round compared number by number (tests/bench/compare_reports.py).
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
models=${MODELS:-"thesis-unseen-volume thesis-unseen-gpu loglog-unseen-gpu pooled-loglog pooled-loglog-bw pooled-loglog-size nearest-gpu latency-throughput naive-ratio all"}

time_one() {  # binary db scheme model out -> seconds or >limit; CPU seconds in $scratch/cpu
  local s e rc=0
  s=$(date +%s%N)
  /usr/bin/time -f "%U %S" -o "$scratch/cpu" timeout "$limit" "$1" -q --db "$2" report "$3" --model "$4" --format json \
    --out "$5" >/dev/null 2>&1 || rc=$?
  e=$(date +%s%N)
  if [ "$rc" = 124 ]; then echo ">$limit"; elif [ "$rc" != 0 ]; then echo "rc$rc"; else
    awk -v ns=$((e - s)) 'BEGIN { printf "%.2f", ns / 1e9 }'; fi
}
results=$scratch/results  # data scheme model binary-index wall cpu

run_db() {  # label db-stem (one database per binary: each imports with its own schema)
  for scheme in $schemes; do
    for m in $models; do
      declare -A t=() cpu=()
      for ((r = 0; r < rounds; ++r)); do
        for i in "${!bins[@]}"; do
          w=$(time_one "${bins[$i]}" "$2.$i.sqlite" "$scheme" "$m" "$scratch/out.$i")
          c=$(tail -n 1 "$scratch/cpu" | awk '{ printf "%.2f", $1 + $2 }' 2>/dev/null || echo "?")  # after any exit-status line
          t[$i]+="$w "
          cpu[$i]=$c
          printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$scheme" "$m" "$i" "$w" "$c" >>"$results"
        done
      done
      line="$1	$scheme	$m"
      for i in "${!bins[@]}"; do line+="	${t[$i]% } [${cpu[$i]}]"; done
      if [ "${#bins[@]}" -gt 1 ] && [ -f "$scratch/out.0/$scheme.json" ] && [ -f "$scratch/out.1/$scheme.json" ]; then
        line+="	$(python3 "$root/tests/bench/compare_reports.py" "$scratch/out.0/$scheme.json" "$scratch/out.1/$scheme.json" 1e-9 2>/dev/null | head -1 || true)"
      fi
      rm -rf "$scratch"/out.*
      printf '%s\n' "$line"
      unset t cpu
    done
  done
}

for b in "${bins[@]}"; do printf '%s: %s\n' "$b" "$("$b" --version)"; done
printf 'data\tscheme\tmodel'; for b in "${bins[@]}"; do printf '\t%s' "$(basename "$(dirname "$b")")/$(basename "$b")"; done; echo
for shape in ${SHAPES:-base}; do
  label=$([ "$shape" = base ] && echo synthetic || echo "$shape")
  for n in $counts; do
    python3 "$root/tests/bench/synthetic_fleet.py" "$n" "$scratch/fleet$n" --shape "$shape"
    for i in "${!bins[@]}"; do
      rm -f "$scratch/fleet$n.$i.sqlite"
      "${bins[$i]}" -q --db "$scratch/fleet$n.$i.sqlite" import --source synthetic --devices "$scratch/fleet$n/devices.csv" \
        --timings "$scratch/fleet$n/timings.csv" >/dev/null
    done
    run_db "$label-$n" "$scratch/fleet$n"
  done
done
if [ -z "${NO_AIWC:-}" ]; then
  for i in "${!bins[@]}"; do
    "${bins[$i]}" -q --db "$scratch/aiwc.$i.sqlite" import --format aiwc --devices "$root/db/external/aiwc/aiwc-devices.csv" \
      --timings "$root/db/external/aiwc/aiwc-kernel-times.csv" >/dev/null 2>&1
  done
  run_db aiwc "$scratch/aiwc"
fi
python3 - "$results" "$counts" "${#bins[@]}" <<'PY'
import math, statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
counts, nbins = sys.argv[2].split(), int(sys.argv[3])
for shape in sorted({r[0].rsplit("-", 1)[0] for r in rows if r[0] != "aiwc"} - {"synthetic"}):
    # Other shapes: the wall seconds of every (scheme, model) at each count, beside the base shape's.
    print(f"\nshape {shape}: median wall seconds by device count (base shape in brackets)")
    print("scheme\tmodel\tbinary\t" + "\t".join(counts))
    keys = sorted({(r[1], r[2], int(r[3])) for r in rows})
    for scheme, model, b in keys:
        cells = []
        for n in counts:
            def med(label):
                ws = [float(r[4]) for r in rows if r[:4] == [label, scheme, model, str(b)] and not r[4].startswith((">", "rc"))]
                al = [r for r in rows if r[:4] == [label, scheme, model, str(b)]]
                return f"{statistics.median(ws):.2f}" if ws and len(ws) == len(al) else (al[0][4] if al else "-")
            cells.append(f"{med(f'{shape}-{n}')} ({med(f'synthetic-{n}')})")
        print(f"{scheme}\t{model}\t{b}\t" + "\t".join(cells))
wall, cpu = {}, {}
for data, scheme, model, b, w, c in rows:
    wall.setdefault((scheme, model, int(b)), {}).setdefault(data, []).append(w)
    cpu.setdefault((scheme, model, int(b)), {}).setdefault(data, []).append(c)
def median(ws):
    done = [float(w) for w in ws if not w.startswith((">", "rc"))]
    return statistics.median(done) if len(done) == len(ws) else None
print("\ngrowth: median wall (CPU) seconds by device count (synthetic), k = exponent of the last doubling of CPU time; '>' no finish")
print("scheme\tmodel\tbinary\t" + "\t".join(counts) + "\tk\taiwc")
for (scheme, model, b) in sorted(wall):
    cells, done = [], []  # done: (count, CPU seconds), steadier than wall time on a shared machine
    for n in counts:
        ws = wall[(scheme, model, b)].get(f"synthetic-{n}", [])
        m = median(ws) if ws else None
        cs = [float(c) for c in cpu[(scheme, model, b)].get(f"synthetic-{n}", []) if c.replace(".", "", 1).isdigit()]
        cells.append(f"{m:.2f} ({statistics.median(cs):.2f})" if m is not None and cs else (ws[0] if ws else "-"))
        if m is not None and cs: done.append((int(n), statistics.median(cs)))
    k = "-"
    if len(done) >= 2 and done[-1][1] > 0.05 and done[-2][1] > 0:
        k = f"{math.log(done[-1][1] / done[-2][1]) / math.log(done[-1][0] / done[-2][0]):.1f}"
    a = wall[(scheme, model, b)].get("aiwc")
    am = median(a) if a else None
    print(f"{scheme}\t{model}\t{b}\t" + "\t".join(cells) + f"\t{k}\t" + (f"{am:.2f}" if am is not None else (a[0] if a else "-")))
PY
printf 'load: %s\n' "$(uptime)"
