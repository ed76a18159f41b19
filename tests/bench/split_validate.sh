#!/usr/bin/env bash
# Split-frame prediction against measurement, leave one volume out (a benchmark: it collects for minutes and
# needs the shared volumes and `volperf render --split`, the render half of issue 19).
# For every real volume of the shared folder (bench_volumes.sh, generated ones left out):
#   1. collect every volume in one collection, timed together (once, kept in $work; ALONE=1: each volume in
#      a collection of its own, one after another, as before the collector interleaved volumes), with split
#      frames of COLLECT_SPLIT parts (default 4; 0: none), from which the plan calibrates its parts;
#   2. a copy of that database without the held-out volume (ALONE=1: the other volumes' databases merged):
#      the held-out volume is never in the data its prediction rests on;
#   3. predict with `plan --volume V --gpus N --json` for N in $SPLITS: each part's time on the measured
#      OpenCL device (split.options[].parts[].predicted_ms), the slowest part and the imbalance (slowest / mean);
#   4. measure with `render V --split N --json` on every configuration of the collected sequence (the frames
#      the prediction averages over; read from the volume's own database, with the kernel variant and volume
#      path the collection timed it with), each part's kernel_ms averaged over the sequence like the prediction;
#   5. print per volume and N the predicted and measured slowest part and imbalance, their relative errors and
#      the median over all (target <= 15 %); compositing separately: the measured composite_ms beside the
#      model's (the model is a GPU interconnect's, PoCL composites in host memory, so it is stated, not scored).
# PREDICT_ONLY=1 stops after step 3 and prints the predictions (runs without the render half).
#   tests/bench/split_validate.sh   env: VOLPERF, BENCH_DIR, VOLPERF_SHARED, IMAGE (256x256), BUDGET_MS (100),
#                                   ROUNDS (2), SPLITS ("2 4 8"), FRAMES (3 timed frames per configuration), NO_LOCK, ALONE,
#                                   COLLECT_SPLIT (4)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
volperf=${VOLPERF:-$root/build/volperf}
work=${BENCH_DIR:-${TMPDIR:-/tmp}/volperf-split-validate}
image=${IMAGE:-256x256}
budget=${BUDGET_MS:-100}
rounds=${ROUNDS:-2}
splits=${SPLITS:-2 4 8}
frames=${FRAMES:-3}
source "$root/tests/bench/bench_volumes.sh"
real=()
for v in "${volumes[@]}"; do
  case $(basename "$v" .nhdr) in cloud_128 | marschner_lobb_96 | cloud_160x160x96_uint16) ;; *) real+=("$v") ;; esac
done
if [ -z "${PREDICT_ONLY:-}" ] &&
  ! "$volperf" --json render "${real[0]}" --split 2 --frames 1 --warmup 0 --image 16x16 >/dev/null 2>&1; then
  echo "this volperf has no 'render --split' (the render half of issue 19): nothing to measure; PREDICT_ONLY=1 predicts only" >&2
  exit 3
fi
# NO_LOCK=1 skips waiting for /tmp/volperf-bench.lock (then say so with the figures).
if [ -z "${NO_LOCK:-}" ]; then exec 9>/tmp/volperf-bench.lock; flock 9; fi
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg); ${#real[@]} volumes, image $image, splits $splits"
name_of() { basename "$1" .nhdr; }
collect_args=(--image "$image" --budget-ms "$budget" --rounds "$rounds" --min-reps 3)
# The collection also measures split frames (COLLECT_SPLIT parts, 0: none): the plan's split calibration
# comes from the other volumes' (the held-out volume's are deleted with it).
[ "${COLLECT_SPLIT:-4}" = 0 ] || collect_args+=(--split "${COLLECT_SPLIT:-4}")
if [ -n "${ALONE:-}" ]; then  # each volume in a collection of its own, one after another
  for v in "${real[@]}"; do
    one=$work/one_$(name_of "$v").sqlite
    [ -f "$one" ] || "$volperf" --db "$one" --quiet collect --volumes "$v" "${collect_args[@]}"
  done
else  # one collection of every volume, timed together (collect/interleave.hpp)
  [ -f "$work/all.sqlite" ] || "$volperf" --db "$work/all.sqlite" --quiet collect --volumes "${real[@]}" "${collect_args[@]}"
fi
for v in "${real[@]}"; do
  name=$(name_of "$v")
  lovo=$work/lovo_$name.sqlite
  rm -f "$lovo"
  if [ -n "${ALONE:-}" ]; then
    source_db=$work/one_$name.sqlite
    others=()
    for o in "${real[@]}"; do [ "$o" = "$v" ] || others+=("$work/one_$(name_of "$o").sqlite"); done
    "$volperf" --db "$lovo" --quiet merge "${others[@]}"
  else
    # The collection without the held-out volume: every row that names it deleted (a copy; the benchmark's
    # own surgery, not a volperf command).
    source_db=$work/all.sqlite
    cp "$source_db" "$lovo"
    python3 - "$lovo" "$name" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("PRAGMA foreign_keys = ON")
(vid,) = db.execute("SELECT volume_id FROM volume WHERE name = ?", (sys.argv[2],)).fetchone()
tables = [t for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
          if t != "volume" and any(c[1] == "volume_id" for c in db.execute(f"PRAGMA table_info({t})"))]
for t in tables:
    db.execute(f"DELETE FROM {t} WHERE volume_id = ?", (vid,))
db.execute("DELETE FROM volume WHERE volume_id = ?", (vid,))
db.commit()
PY
    "$volperf" --db "$lovo" --quiet db check >/dev/null
  fi
  for n in $splits; do
    "$volperf" --db "$lovo" --json plan --volume "$v" --gpus "$n" --image "$image" >"$work/pred_${name}_$n.json"
  done
  [ -n "${PREDICT_ONLY:-}" ] && continue
  # The collected sequence as render options, one line per configuration (transfer functions as CSV files).
  python3 - "$source_db" "$work/tf_$name" "$name" >"$work/configs_$name.txt" <<'PY'
import json, os, sqlite3, sys
db, tf_dir, volume = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(tf_dir, exist_ok=True)
# With each configuration the kernel the collection timed it with (the probe chose it once per volume; a
# render of its own would probe again and may choose another).
rows = sqlite3.connect(f"file:{db}?mode=ro", uri=True).execute(
    "SELECT c.configuration_id, c.params, r.kernel_variant, r.volume_path FROM configuration c "
    "JOIN config_result r USING (configuration_id) JOIN volume v USING (volume_id) "
    "WHERE r.status = 'ok' AND v.name = ? ORDER BY c.configuration_id", (volume,)).fetchall()
for cid, params, variant, path in rows:
    p = json.loads(params)
    tf = f"{tf_dir}/tf_{cid}.csv"
    with open(tf, "w") as f:
        f.write("value,r,g,b,a\n" + "".join(",".join(str(x) for x in pt) + "\n" for pt in p["tf"]["points"]))
    opts = [f"--mode {p['mode']}", f"--sampling {p['sampling']}", f"--tf {tf}", f"--image {p['width']}x{p['height']}",
            f"--step {p['step']}", f"--rotate {p['rotate_x_deg']},{p['rotate_y_deg']}", f"--distance {p['distance']}",
            f"--fov {p['fov_y_deg']}", f"--ert-threshold {p['ert_threshold']}", f"--brick-size {p['brick_size']}",
            f"--noise-threshold {p['noise_threshold']}", f"--iso {p['iso_value']}", f"--downsample {p['downsample']}",
            f"--los-scale {p['los_scale']}"]
    opts += [] if p["ert"] else ["--no-ert"]
    opts += [] if p["ess"] else ["--no-ess"]
    opts += ["--shading"] if p["shading"] else []
    opts += [f"--volume-path {path}"] if path else []
    opts += [f"--packet {16 if variant == 'packet' else 0}"] if variant else []
    print(" ".join(opts))
PY
  for n in $splits; do
    k=0
    while read -r opts; do
      # shellcheck disable=SC2086
      "$volperf" --json render "$v" --split "$n" --frames "$frames" --warmup 1 $opts >"$work/meas_${name}_${n}_$k.json"
      k=$((k + 1))
    done <"$work/configs_$name.txt"
  done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" "${PREDICT_ONLY:-}" "$splits" "${real[@]}" <<'PY'
import glob, json, os, statistics, sys
work, predict_only, splits, vols = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4:]
def predicted(name, n):
    j = json.load(open(f"{work}/pred_{name}_{n}.json"))
    opt = next(o for o in j["split"]["options"] if o["gpus"] == int(n))
    device = next(iter(opt["parts"][0]["predicted_ms"]))  # the measured OpenCL device
    ms = [p["predicted_ms"][device] for p in opt["parts"]]
    row = next(r for r in j["rows"] if r["source"] == "measured")
    return device, ms, row["composite_ms"]
errors, imb_errors, comp = [], [], []
print(f"{'volume':30} {'N':>2} {'pred slowest':>12} {'meas':>8} {'err':>7} {'pred imb':>8} {'meas':>6} {'err':>7}"
      f" {'composite meas':>14} {'model':>6}")
for v in vols:
    name = os.path.basename(v)[:-5]
    for n in splits:
        device, ms, comp_model = predicted(name, n)
        slow, imb = max(ms), max(ms) / statistics.mean(ms)
        if predict_only:
            print(f"{name:30} {n:>2} {slow:12.2f} {'-':>8} {'-':>7} {imb:8.3f}  parts (ms on {device}): "
                  + " ".join(f"{x:.2f}" for x in ms))
            continue
        runs = [json.load(open(f))["split"] for f in sorted(glob.glob(f"{work}/meas_{name}_{n}_*.json"))]
        parts = [statistics.mean(r["part"][i]["kernel_ms"] for r in runs) for i in range(int(n))]
        m_slow, m_imb = max(parts), max(parts) / statistics.mean(parts)
        m_comp = statistics.mean(r["composite_ms"] for r in runs)
        e, ei = abs(slow - m_slow) / m_slow, abs(imb - m_imb) / m_imb
        errors.append(e), imb_errors.append(ei), comp.append(m_comp)
        print(f"{name:30} {n:>2} {slow:12.2f} {m_slow:8.2f} {100*e:6.1f}% {imb:8.3f} {m_imb:6.3f} {100*ei:6.1f}%"
              f" {m_comp:14.3f} {comp_model:6.3f}")
if errors:
    print(f"median relative error over {len(errors)} (volume, N): slowest part {100*statistics.median(errors):.1f} %, "
          f"imbalance {100*statistics.median(imb_errors):.1f} % (target <= 15 %)")
    print(f"compositing (measured on the OpenCL device, host memory): median {statistics.median(comp):.3f} ms; "
          "the plan's compositing term is a GPU link's model and is not scored here")
PY
