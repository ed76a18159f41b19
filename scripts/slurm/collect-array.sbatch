#!/usr/bin/env bash
# One collection per GPU node, each into its own database (no shared-file locking over NFS).
# Submit with scripts/slurm/submit, which also queues the merge job after the array.
#SBATCH --job-name=volperf-collect
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --exclusive
#SBATCH --gres=gpu:1
#SBATCH --time=04:00:00
#SBATCH --output=volperf-collect-%A_%a.log
set -euo pipefail
: "${VOLPERF_BIN:?set VOLPERF_BIN to the volperf binary}"
: "${VOLPERF_OUT:?set VOLPERF_OUT to a shared directory for the per-node databases}"
: "${VOLPERF_VOLUMES:?set VOLPERF_VOLUMES to the volume directory}"
db="$VOLPERF_OUT/node-$(hostname -s)-${SLURM_ARRAY_JOB_ID:-0}-${SLURM_ARRAY_TASK_ID:-0}.sqlite"
# A local copy avoids SQLite's WAL on a network file system; the finished file is moved into place.
local_db="${TMPDIR:-/tmp}/volperf-$$.sqlite"
# shellcheck disable=SC2086
"$VOLPERF_BIN" --db "$local_db" --quiet collect --device all --volumes "$VOLPERF_VOLUMES" ${VOLPERF_COLLECT_ARGS:-}
"$VOLPERF_BIN" --db "$local_db" db check
# volperf checkpoints and removes the WAL when it closes the file, so the database is one file by now.
mv "$local_db" "$db"
