#!/usr/bin/env bash
# Leave one volume out with the work-based model beside the thesis model and today's models (a benchmark:
# it collects for several minutes). The volumes of bench_volumes.sh (the real volumes of the shared folder,
# two dense generated volumes, one 16-bit volume) are collected on the OpenCL device at the collector's
# default sequence (20 configurations, seed 1, 512x512) and again at a second image size (256x256), each into
# its own database; then `volperf report lovo --model all --json` on each prints every model's median
# relative error, R^2 and fit + cross-validation time over the same folds.
#   tests/bench/work_lovo.sh   env: VOLPERF, BENCH_DIR, VOLPERF_SHARED; BUDGET_MS (per configuration,
#                              default 150), ROUNDS (default 3), SIZES (default "512x512 256x256"), NO_LOCK
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
volperf=${VOLPERF:-$root/build/volperf}
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-work-lovo}
budget=${BUDGET_MS:-150}
rounds=${ROUNDS:-3}
sizes=${SIZES:-512x512 256x256}
source "$root/tests/bench/bench_volumes.sh"
# NO_LOCK=1 skips waiting for /tmp/volperf-bench.lock (then say so with the figures).
if [ -z "${NO_LOCK:-}" ]; then exec 9>/tmp/volperf-bench.lock; flock 9; fi
for size in $sizes; do
  db=$work/lovo_$size.sqlite
  echo "== $size: collecting ${#volumes[@]} volumes into $db (budget $budget ms, $rounds rounds); load $(cut -d' ' -f1-3 /proc/loadavg)"
  start=$(date +%s)
  [ -f "$db" ] || "$volperf" --db "$db" --quiet collect --volumes "${volumes[@]}" --image "$size" --budget-ms "$budget" \
    --rounds "$rounds" --min-reps 3
  echo "collected in $(( $(date +%s) - start )) s; load $(cut -d' ' -f1-3 /proc/loadavg)"
  # The thesis model needs a vendor bandwidth, which OpenCL does not report for a CPU: a copy of the database
  # gives each device its best measured bandwidth (on one device it is a constant, so the thesis model is
  # then time ~ log(file size) over the same folds).
  cp -f "$db" "$work/thesis_$size.sqlite"
  "$volperf" --db "$work/thesis_$size.sqlite" db init >/dev/null
  python3 - "$work/thesis_$size.sqlite" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("""UPDATE device SET vendor_bandwidth_gbs = (SELECT max(value) FROM device_measurement m WHERE
              m.device_id = device.device_id AND m.status = 'ok' AND m.unit = 'GB/s' AND m.metric LIKE 'bandwidth%')
              WHERE vendor_bandwidth_gbs IS NULL""")
db.commit()
PY
  "$volperf" --db "$work/thesis_$size.sqlite" --json report lovo --model all --out "$work/reports_$size" >"$work/lovo_$size.json"
  python3 - "$work/lovo_$size.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{'model':22} {'median rel. err':>15} {'R^2':>7} {'fit+CV ms':>10}")
for s in j["summary"]:
    med, r2 = s["median_rel_error"], s["r2"]
    print(f"{s['model']:22} {('%.1f %%' % (100 * med)) if med is not None else '-':>15} "
          f"{('%.3f' % r2) if r2 is not None else '-':>7} {s['fit_ms']:10.1f}")
print("best:", j["best_model"])
PY
done
