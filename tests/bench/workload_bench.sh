#!/usr/bin/env bash
# How long plan --workload takes for a mix of many sessions over the whole catalog (issue: <= 1 s for 20
# sessions over the 232-GPU catalog). A benchmark, not a test.
#   tests/bench/workload_bench.sh DB [SESSIONS] [ROUNDS] [VOLPERF]
# DB: a database with a collection (e.g. scripts/setup's db/volperf.sqlite). The mix: SESSIONS size-only sessions
# (sizes 1 MB to 300 MB, 1 to 8 users at 10 to 30 fps up to 2560x1440; every fifth one wall display at 4K and
# 10 fps; fixed seed).
# Prints per round the wall seconds of the whole command and the optimiser's own (packing and probabilities,
# optimise_seconds), the fleets evaluated and whether every packing was exact; then the medians.
set -euo pipefail
db=${1:?usage: workload_bench.sh DB [SESSIONS] [ROUNDS] [VOLPERF]}
sessions=${2:-20}
rounds=${3:-5}
root=$(cd "$(dirname "$0")/../.." && pwd)
volperf=${4:-$root/build/volperf}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
python3 - "$sessions" > "$scratch/mix.json" <<'PY'
import json, random, sys
rng = random.Random(20261225)
images = ["1280x720", "1920x1080", "2560x1440", "3840x2160"]
sessions = []
for i in range(int(sys.argv[1])):
    wall = i % 5 == 4
    sessions.append({"name": f"s{i:02d}", "file_size": int(10 ** rng.uniform(6, 8.5)),
                     "image": images[3] if wall else rng.choice(images[:3]),
                     "fps": 10 if wall else rng.choice([10, 15, 24, 30]), "users": 1 if wall else rng.randint(1, 8)})
print(json.dumps({"sessions": sessions, "gpus_per_node": 8, "headroom": 0.2}))
PY
echo "$("$volperf" --version); $sessions sessions; $(nproc) cores"
printf 'round\twall_s\toptimise_s\tfleets\tall_exact\n'
for ((r = 1; r <= rounds; ++r)); do
  s=$(date +%s%N)
  "$volperf" -q --db "$db" --json plan --workload "$scratch/mix.json" > "$scratch/out.json" 2>/dev/null
  e=$(date +%s%N)
  python3 - "$scratch/out.json" "$r" "$(( (e - s) / 1000000 ))" <<'PY' | tee -a "$scratch/rows"
import json, sys
j = json.load(open(sys.argv[1]))
exact = all(f["exact"] for f in j["fleets"]) if j["fleets"] else None
print(f"{sys.argv[2]}\t{int(sys.argv[3]) / 1000:.3f}\t{j['optimise_seconds']:.3f}\t{len(j['fleets'])}\t{exact}")
PY
done
python3 - "$scratch/rows" <<'PY'
import statistics, sys
rows = [l.split("\t") for l in open(sys.argv[1])]
w = [float(r[1]) for r in rows]; o = [float(r[2]) for r in rows]
print(f"median wall {statistics.median(w):.3f} s (range {min(w):.3f}-{max(w):.3f}), "
      f"median optimiser {statistics.median(o):.3f} s (range {min(o):.3f}-{max(o):.3f})")
PY
printf 'load: %s\n' "$(uptime)"
