#!/usr/bin/env bash
# Fleet-scale benchmark (not a test; figures go in the report): a synthetic fleet of MACHINES x NIGHTS
# nightly databases merged into one, as scripts/slurm/merge.sbatch does (9 files per `volperf merge`).
#
# Every nightly database is a copy of one real collection on the local OpenCL device (`collect --quick
# --configs 20` over db/volumes, with its quick micro-benchmarks: runs, per-configuration medians and raw
# samples), given per machine its own device (fingerprint, name, stream processors, clock and bandwidth,
# timings scaled by the bandwidth) and per night a new run UUID and date. It measures, with /usr/bin/time -v:
#   1. merging the first N databases into an empty target, N = 10, 50, 150, 500 and the whole fleet (time,
#      peak memory);
#   2. `report summary` and `report logo` on each of those merged databases;
#   3. the incremental cost: the whole fleet is merged night by night, each night's MACHINES databases into
#      the target holding the nights before. Merging must cost in proportion to the new rows, not the target.
# Usage: tests/bench/fleet_scale.sh VOLPERF_BINARY [WORKDIR] (default WORKDIR: a new /tmp/volperf-fleet.*;
#        MACHINES=50 NIGHTS=30 in the environment to change the fleet). Needs sqlite3 and GNU time.
set -euo pipefail
vp=$(realpath "${1:?volperf binary}")
root=$(cd "$(dirname "$0")/../.." && pwd)
work=${2:-$(mktemp -d /tmp/volperf-fleet.XXXXXX)}
machines=${MACHINES:-50}
nights=${NIGHTS:-30}
mkdir -p "$work/nights" "$work/merged" "$work/reports"
export VOLPERF_LOCK_DIR="$work"
echo "# fleet_scale: $machines machines x $nights nights in $work; $("$vp" --version); $(date -u +%FT%TZ)"

template="$work/template.sqlite"
if [ ! -f "$template" ]; then
  "$vp" --db "$template" --quiet collect --quick --configs 20 --volumes "$root/db/volumes" >/dev/null
fi
sqlite3 "$template" "SELECT 'template: ' || (SELECT count(*) FROM run) || ' runs, ' ||
  (SELECT count(*) FROM config_result) || ' configuration results, ' || (SELECT count(*) FROM sample) ||
  ' samples, ' || (SELECT count(*) FROM device_measurement) || ' micro-benchmark rows, ' ||
  (SELECT page_count * page_size / 1024 FROM pragma_page_count, pragma_page_size) || ' KiB'"

# One database per machine and night. Machine m: bandwidth 200 + 40 m GB/s; its timings are the template's
# scaled by 300 / bandwidth with a per-machine wobble, so the unseen-GPU models have something to fit.
name_of() { printf '%s/nights/m%02d-n%02d.sqlite' "$work" "$1" "$2"; }
if [ ! -f "$(name_of $((machines - 1)) $((nights - 1)))" ]; then
  for ((m = 0; m < machines; m++)); do
    base="$work/nights/machine-$m.sqlite"
    cp "$template" "$base"
    sqlite3 "$base" "
      UPDATE device SET fingerprint = printf('synthetic-%02d', $m), name = printf('Synthetic GPU %02d', $m),
        device_type = 'gpu', stream_processors = 1024 * (1 + $m % 8), max_clock_mhz = 1200 + 10 * $m,
        vendor_bandwidth_gbs = 200 + 40 * $m;
      UPDATE device_measurement SET value = value * (200 + 40 * $m) / 50.0 WHERE unit = 'GB/s';
      UPDATE config_result SET median_ms = median_ms * 300.0 / (200 + 40 * $m) * (1 + 0.1 * ($m % 5)),
        min_ms = min_ms * 300.0 / (200 + 40 * $m), mean_ms = mean_ms * 300.0 / (200 + 40 * $m);
      UPDATE sample SET ms = ms * 300.0 / (200 + 40 * $m);"
    for ((n = 0; n < nights; n++)); do
      f=$(name_of "$m" "$n")
      cp "$base" "$f"
      sqlite3 "$f" "UPDATE run SET uuid = lower(hex(randomblob(16))), host = printf('node-%02d', $m),
        started_at = strftime('%Y-%m-%dT%H:%M:%SZ', started_at, '+$n days'),
        finished_at = strftime('%Y-%m-%dT%H:%M:%SZ', finished_at, '+$n days')"
    done
    rm "$base"
  done
fi

# measure LABEL COMMAND...: wall seconds and peak resident KiB of one command (appended to $work/times.tsv).
measure() {
  local label=$1
  shift
  /usr/bin/time -f '%e %M' -o "$work/time.out" "$@" >/dev/null
  read -r secs kib <"$work/time.out"
  printf '%s\t%s\t%s\n' "$label" "$secs" "$kib" >>"$work/times.tsv"
  echo "$secs $kib"
}
# merge_into TARGET FILE...: 9 per call, like merge.sbatch; prints total seconds and the largest peak KiB.
merge_into() {
  local target=$1 total=0 peak=0 secs kib i
  shift
  local files=("$@")
  for ((i = 0; i < ${#files[@]}; i += 9)); do
    read -r secs kib < <(measure "merge" "$vp" --db "$target" --quiet merge "${files[@]:i:9}")
    total=$(echo "$total + $secs" | bc)
    [ "$kib" -gt "$peak" ] && peak=$kib
  done
  echo "$total $peak"
}
all=()
for ((n = 0; n < nights; n++)); do for ((m = 0; m < machines; m++)); do all+=("$(name_of "$m" "$n")"); done; done
rows() { sqlite3 "$1" "SELECT (SELECT count(*) FROM run) || ' runs, ' || (SELECT count(*) FROM sample) || ' samples'"; }

report_row() {  # report_row COUNT TARGET MERGE_SECONDS MERGE_PEAK_KIB
  local count=$1 target=$2 ssecs skib lsecs lkib
  read -r ssecs skib < <(measure "summary-$count" "$vp" --db "$target" --quiet report summary --format md --out "$work/reports")
  read -r lsecs lkib < <(measure "logo-$count" "$vp" --db "$target" --quiet report logo --format md --out "$work/reports")
  printf '| %d | %.1f | %.0f | %s | %.0f | %.2f | %.0f | %.2f | %.0f |\n' "$count" "$3" "$(echo "$4 / 1024" | bc -l)" \
    "$(rows "$target")" "$(echo "$(stat -c %s "$target") / 1048576" | bc -l)" "$ssecs" "$(echo "$skib / 1024" | bc -l)" \
    "$lsecs" "$(echo "$lkib / 1024" | bc -l)"
}

# The whole fleet night by night: night n's databases merged into the target holding nights 0..n-1.
target="$work/merged/fleet.sqlite"
rm -f "$target"*
"$vp" --db "$target" --quiet db init >/dev/null
total=0 peak=0
: >"$work/nightly.tsv"
for ((n = 0; n < nights; n++)); do
  before=$(sqlite3 "$target" "SELECT count(*) FROM run")
  read -r secs kib < <(merge_into "$target" "${all[@]:n * machines:machines}")
  printf '%d\t%d\t%s\t%s\n' "$n" "$before" "$secs" "$kib" >>"$work/nightly.tsv"
  total=$(echo "$total + $secs" | bc)
  [ "$kib" -gt "$peak" ] && peak=$kib
done

echo
echo "## 1-2. merge N nightly databases into an empty target (9 per call); reports on the result"
echo "| databases | merge s | merge peak MiB | merged | MiB on disk | summary s | summary MiB | logo s | logo MiB |"
echo "|---|---|---|---|---|---|---|---|---|"
for count in 10 50 150 500; do
  [ "$count" -lt "${#all[@]}" ] || continue
  part="$work/merged/first-$count.sqlite"
  rm -f "$part"*
  "$vp" --db "$part" --quiet db init >/dev/null
  read -r msecs mkib < <(merge_into "$part" "${all[@]:0:count}")
  report_row "$count" "$part" "$msecs" "$mkib"
done
report_row "${#all[@]}" "$target" "$total" "$peak"

echo
echo "## 3. each night's $machines databases merged into the target holding the nights before it"
echo "| night | runs in the target before | merge s | peak MiB | ms per new database |"
echo "|---|---|---|---|---|"
while read -r n before secs kib; do
  printf '| %d | %d | %.2f | %.0f | %.0f |\n' "$n" "$before" "$secs" "$(echo "$kib / 1024" | bc -l)" \
    "$(echo "$secs * 1000 / $machines" | bc -l)"
done <"$work/nightly.tsv"
echo
echo "# every command's time and peak: $work/times.tsv"
