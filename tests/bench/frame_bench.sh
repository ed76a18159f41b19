#!/usr/bin/env bash
# Frame-prediction benchmark (not a unit test: the figures depend on the machine and its load).
#
# Runs `volperf frame` (random training sequence of 140 frames, an independent test sequence) on three
# volumes of different size and shape, with both test sequences: random (70 frames) and realistic (144
# frames of small camera steps and transfer-function switches), and prints per run the test R^2 (on ms),
# median relative error, prediction cost against the median frame time, the thesis's OLS baseline on the
# same frames, and the load average at the start and end of the run. Thesis figures to beat (test R^2,
# Table 4.5): random 0.82 / 0.97 / 0.62, realistic 0.96 / 0.91 / 0.67 (small / medium / large volume).
#
# Volumes: neghip 64^3 and hydrogen_atom 128^3 (shipped in db/volumes), bonsai 256^3 from the shared data
# folder (decompressed into the work directory, never into the shared folder), else a generated phantom
# 256^3. The whole run holds /tmp/volperf-bench.lock so no two benchmarks overlap.
#
# Usage: tests/bench/frame_bench.sh [REPEATS]     (timed renders per frame, default 7)
#   VOLPERF        volperf binary (default build/volperf)
#   VOLPERF_SHARED the shared folder with data/volumes (default ../shared, else /work/shared)
#   BENCH_DIR      work directory (default ${TMPDIR:-/tmp}/volperf-frame-bench): JSON, CSV and the database
#   IMAGE          image size (default 512x512)
#   STATISTIC      a configuration's time: min (default here: on a shared 2-core machine the other load only
#                  ever adds time, so the minimum of the repeats is the reproducible part) or median
#   EXTRA          more volperf frame options
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
repeats=${1:-7}
volperf=${VOLPERF:-$root/build/volperf}
shared=${VOLPERF_SHARED:-$root/../shared}
[ -d "$shared/data/volumes" ] || shared=/work/shared
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-frame-bench}
image=${IMAGE:-512x512}
extra="--statistic ${STATISTIC:-min} ${EXTRA:-}"
mkdir -p "$work"
[ -x "$volperf" ] || { echo "frame_bench: $volperf not built" >&2; exit 1; }

large=$work/bonsai_256x256x256_uint8.nhdr
if [ -f "$shared/data/volumes/bonsai_256x256x256_uint8.raw.gz" ]; then
  [ -f "$work/bonsai_256x256x256_uint8.raw" ] ||
    gunzip -c "$shared/data/volumes/bonsai_256x256x256_uint8.raw.gz" >"$work/bonsai_256x256x256_uint8.raw"
  cp -f "$shared/data/volumes/bonsai_256x256x256_uint8.nhdr" "$large"
  chmod u+w "$large"
else
  large=$work/phantom_256.nhdr
  [ -f "$large" ] || "$volperf" -q volumes generate --kind phantom --dims 256 256 256 --out "$work" --name phantom_256 >/dev/null
fi
volumes="neghip|$root/db/volumes/neghip_64x64x64_uint8.nhdr
hydrogen_atom|$root/db/volumes/hydrogen_atom_128x128x128_uint8.nhdr
$(basename "$large" .nhdr)|$large"

exec 9>/tmp/volperf-bench.lock
flock 9
echo "# $(date -u +%FT%TZ) $(uname -n), $("$volperf" --version), image $image, repeats $repeats $extra"
printf '%-28s %-9s %7s %7s %7s %8s %7s %9s %9s %9s  %s\n' volume sequence "train" "test" "test" "thesis" "model" \
  "frame ms" "cost us" "cost %" "load start / end"
printf '%-28s %-9s %7s %7s %7s %8s %7s %9s %9s %9s\n' "" "" "R^2" "R^2" "error" "test R^2" "form" "median" "" ""
while IFS='|' read -r name header; do
  for sequence in random realistic; do
    out=$work/$name-$sequence
    # shellcheck disable=SC2086
    "$volperf" -q --db "$work/frames.sqlite" --json frame --volume "$header" --sequence "$sequence" --image "$image" \
      --repeats "$repeats" --csv "$out.csv" $extra >"$out.json"
    python3 - "$name" "$sequence" "$out.json" <<'EOF'
import json, sys
name, sequence, path = sys.argv[1:4]
j = json.load(open(path))
cost = j["feature_us"] + j["predict_us"]
s = j["settings"]
print(f"{name:<28} {sequence:<9} {j['train_r2']:7.3f} {j['test_r2']:7.3f} {100 * j['test_median_rel_error']:6.1f}%"
      f" {j['thesis']['test']['r2']:8.3f} {j['model']['form'][:7]:>7} {j['median_frame_ms']:9.2f} {cost:9.1f}"
      f" {100 * j['prediction_cost_fraction']:8.3f}%  {s['load_average_start'][0]:.2f} / {s['load_average_end'][0]:.2f}")
EOF
  done
done <<<"$volumes"
echo "# uptime: $(uptime)"
echo "# per-run JSON and CSV: $work/*-random.* and $work/*-realistic.*, database: $work/frames.sqlite"
