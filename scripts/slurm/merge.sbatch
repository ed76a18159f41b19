#!/usr/bin/env bash
# Merges the per-node databases of a collection array into one (queued by scripts/slurm/submit).
#SBATCH --job-name=volperf-merge
#SBATCH --ntasks=1
#SBATCH --time=00:30:00
#SBATCH --output=volperf-merge-%j.log
set -euo pipefail
: "${VOLPERF_BIN:?}" "${VOLPERF_OUT:?}" "${VOLPERF_ARRAY_JOB:?}"
target=${VOLPERF_MERGED_DB:-$VOLPERF_OUT/merged.sqlite}
mapfile -t parts < <(ls "$VOLPERF_OUT"/node-*-"$VOLPERF_ARRAY_JOB"-*.sqlite 2>/dev/null)
[ ${#parts[@]} -gt 0 ] || { echo "merge: no per-node databases for array job $VOLPERF_ARRAY_JOB" >&2; exit 3; }
# volperf merges at most 9 files per call; merging is idempotent, so a re-run after a failure is safe.
for ((i = 0; i < ${#parts[@]}; i += 9)); do
  "$VOLPERF_BIN" --db "$target" merge "${parts[@]:i:9}"
done
"$VOLPERF_BIN" --db "$target" db check
