#!/usr/bin/env bash
# Fleet collection under a real scheduler: starts munged, slurmctld and slurmd (Debian's slurm-wlm and
# munge) on this machine with a generated slurm.conf in a temporary folder, submits scripts/slurm/submit
# with a two-task array over the shipped volumes and its merge job, waits, and checks the merged database:
# both tasks' runs present exactly once, `db check` clean, a second merge adds nothing.
# The node declares one "gpu" generic resource (its device file is /dev/null) because collect-array.sbatch asks
# for --gres=gpu:1 as on a real GPU cluster; the collections themselves run on the local OpenCL device.
# Usage: slurm_fleet.sh VOLPERF_BINARY SOURCE_DIR. Exit 77 (CTest: skipped) when it cannot run here.
set -uo pipefail
vp=${1:?volperf binary}
src=${2:?source folder}
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || skip "a Slurm cluster needs root to start its daemons (run the tests as root, as CI does)"
for tool in munged slurmctld slurmd sbatch squeue scontrol sqlite3; do
  command -v "$tool" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin:/sbin
  command -v "$tool" >/dev/null 2>&1 || skip "$tool is missing (Debian packages slurm-wlm, munge, sqlite3; scripts/test installs them as root)"
done

tmp=$(mktemp -d /tmp/volperf-slurm.XXXXXX)
chmod 700 "$tmp"
pids=()
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  [ -n "${KEEP_TMP:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
show_logs() { for f in "$tmp"/*.log "$tmp"/run/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 30 "$f"; }; done; }

# Ports from the process id, so two test runs on one machine (two worktrees) do not meet.
port=$((20000 + ($$ % 2000) * 4))
node="volperf-node-$$"
host=$(hostname -s)
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/run" "$tmp/out"
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 600 "$tmp/munge.key"
# munged runs as root here (--force: it would rather not) with its own key, socket and files.
munged --force -F --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" --pid-file="$tmp/munged.pid" \
  --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" >"$tmp/munged.out" 2>&1 &
pids+=($!)

cat >"$tmp/slurm.conf" <<EOF
ClusterName=volperf$$
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
GresTypes=gpu
SlurmdTimeout=30
MinJobAge=600
NodeName=$node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$(nproc) Gres=gpu:1 State=UNKNOWN
PartitionName=fleet Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
# slurmd drops a GPU without a device file; /dev/null under a GPU-like name stands in for /dev/nvidia0.
ln -s /dev/null "$tmp/gpu0"
printf 'AutoDetect=off\nNodeName=%s Name=gpu File=%s\n' "$node" "$tmp/gpu0" >"$tmp/gres.conf"
export SLURM_CONF="$tmp/slurm.conf"

for _ in $(seq 50); do [ -S "$tmp/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge.sock" ] || { show_logs; fail "munged did not start"; }
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 150); do
  state=$(sinfo -h -n "$node" -o %t 2>/dev/null)
  case "$state" in idle*) ready=1; break ;; esac
  sleep 0.2
done
[ "$ready" = 1 ] || { show_logs; cat "$tmp"/*.out; fail "the Slurm node did not become idle (state '${state:-none}')"; }
echo "Slurm up: node $node idle"

export VOLPERF_BIN="$vp" VOLPERF_OUT="$tmp/out" VOLPERF_VOLUMES="$src/db/volumes"
export VOLPERF_COLLECT_ARGS="--quick --no-bench --configs 2"
export VOLPERF_LOCK_DIR="$tmp"
cd "$tmp/run" || fail "cd $tmp/run"
submitted=$("$src/scripts/slurm/submit" 2) || { show_logs; fail "scripts/slurm/submit failed: $submitted"; }
echo "$submitted"
array=$(sed -n 's/^collection array job \([0-9]*\), merge job \([0-9]*\)$/\1/p' <<<"$submitted")
merge=$(sed -n 's/^collection array job \([0-9]*\), merge job \([0-9]*\)$/\2/p' <<<"$submitted")
[ -n "$array" ] && [ -n "$merge" ] || fail "cannot read the job ids from: $submitted"

for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] || { show_logs; fail "jobs still queued or running after 120 s"; }
for job in "${array}_0" "${array}_1" "$merge"; do
  state=$(scontrol show job "$job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1)
  [ "$state" = COMPLETED ] || { show_logs; fail "job $job ended $state, not COMPLETED"; }
done

merged="$tmp/out/merged.sqlite"
mapfile -t parts < <(ls "$tmp"/out/node-*-"$array"-*.sqlite)
[ "${#parts[@]}" -eq 2 ] || fail "expected 2 per-node databases, found ${#parts[@]}: ${parts[*]}"
for part in "${parts[@]}"; do
  uuids=$(sqlite3 "$part" "SELECT uuid FROM run WHERE kind = 'collect'")
  [ "$(wc -w <<<"$uuids")" -eq 1 ] || fail "$part: expected one collect run, got: $uuids"
  copies=$(sqlite3 "$merged" "SELECT count(*) FROM run WHERE uuid = '$uuids'")
  [ "$copies" = 1 ] || fail "run $uuids of $part is in the merged database $copies times"
  want=$(sqlite3 "$part" "SELECT count(*) FROM config_result")
  have=$(sqlite3 "$merged" "SELECT count(*) FROM config_result cr JOIN run r USING (run_id) WHERE r.uuid = '$uuids'")
  [ "$want" = "$have" ] && [ "$want" -gt 0 ] || fail "run $uuids: $want configuration results in $part, $have merged"
done
runs=$(sqlite3 "$merged" "SELECT count(*) FROM run WHERE kind = 'collect'")
[ "$runs" = 2 ] || fail "merged database holds $runs collect runs, expected 2"
"$vp" --db "$merged" db check || fail "db check on the merged database"

before=$("$vp" --db "$merged" --json db info) || fail "db info"
VOLPERF_ARRAY_JOB=$array bash "$src/scripts/slurm/merge.sbatch" >"$tmp/remerge.out" 2>&1 || { cat "$tmp/remerge.out"; fail "second merge failed"; }
after=$("$vp" --db "$merged" --json db info) || fail "db info"
[ "$before" = "$after" ] || { diff <(echo "$before") <(echo "$after"); fail "merging again changed the merged database"; }
echo "fleet on Slurm: array $array (2 tasks) and merge $merge completed; $runs runs merged once each; re-merge added nothing"
