#!/usr/bin/env bash
# CTest `cluster` test: a real single-node Slurm on localhost (Debian's slurm-wlm), a private
# munged, the sweep submitted by scripts/slurm_sweep.sh as a 2-task job array on the smoke
# profile, and its results.csv compared with a local run (wall_seconds blanked).
#   scripts/slurm_test.sh DSPBENCH_BINARY [GRID]
# Exits 77 (CTest: skipped) when slurmctld, slurmd, sbatch or munged is not installed
# (apt-get install slurm-wlm munge). Runs as root (slurmd must), or set SLURM_TEST_USER.
set -euo pipefail

dspbench="${1:?usage: slurm_test.sh DSPBENCH_BINARY [GRID]}"
here="$(cd "$(dirname "$0")/.." && pwd)"
grid="${2:-$here/tests/benchmark/grids/tiny.toml}"
for tool in slurmctld slurmd sbatch squeue sinfo munged; do
  command -v "$tool" >/dev/null || PATH="$PATH:/usr/sbin" command -v "$tool" >/dev/null \
    || { echo "slurm_test: $tool not installed; skipping (apt-get install slurm-wlm munge)"; exit 77; }
done
export PATH="$PATH:/usr/sbin"
[ "$(id -u)" -eq 0 ] || { echo "slurm_test: slurmd needs root; skipping"; exit 77; }

work="$(mktemp -d /tmp/dspbench_slurm.XXXXXX)"
chmod 700 "$work"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ "${KEEP_SLURM_TEST_DIR:-0}" != 1 ]; then rm -rf "$work"; else echo "slurm_test: kept $work"; fi
}
trap cleanup EXIT

# A private munged: its own key and socket, so a system munge is neither needed nor touched.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" 2>/dev/null \
  || dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge/munge.key"
munged --foreground --force --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed" \
  >"$work/munge/munged.stderr" 2>&1 &
pids+=($!)

# Ports away from a system Slurm's 6817/6818.
port=$((20000 + RANDOM % 20000))
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=dspbench
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

for i in $(seq 50); do [ -S "$work/munge/munge.socket" ] && break; sleep 0.1; done
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.stdout" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$work/slurmd.stdout" 2>&1 &
pids+=($!)

ready=0
for i in $(seq 60); do
  if sinfo -h -N -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then ready=1; break; fi
  sleep 1
done
if [ "$ready" != 1 ]; then
  echo "slurm_test: the node did not come up in 60 s"
  sinfo -N -l || true
  tail -n 20 "$work/slurmctld.log" "$work/slurmd.log" "$work/slurmd.stdout" "$work/slurmctld.stdout" 2>/dev/null || true
  exit 1
fi
sinfo -N

# The sweep on Slurm: 2 shards and the collect job, bounded by a timeout.
timeout 600 "$here/scripts/slurm_sweep.sh" --shards 2 --profile smoke --grid "$grid" --results "$work/slurm_results" \
  --dspbench "$dspbench" --wait || { status=$?; echo "slurm_test: slurm_sweep.sh failed ($status)";
    tail -n 30 "$work"/slurm_results/slurm/*.out "$work/slurmctld.log" 2>/dev/null; exit 1; }
for shard in 1 2; do
  grep -q "0 failed" "$work/slurm_results/slurm/shard_$shard.out" \
    || { echo "slurm_test: shard $shard did not finish cleanly:"; cat "$work/slurm_results/slurm/shard_$shard.out"; exit 1; }
done

# The same grid on this machine, uninterrupted.
"$dspbench" sweep --grid "$grid" --profile smoke --results "$work/local_results" --jobs 2 --quiet >/dev/null

blank_wall() {
  python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
i = rows[0].index("wall_seconds")
for r in rows[1:]:
    r[i] = ""
csv.writer(sys.stdout, lineterminator="\n").writerows(rows)
PY
}
if diff <(blank_wall "$work/slurm_results/results.csv") <(blank_wall "$work/local_results/results.csv") >"$work/diff.txt"; then
  echo "slurm_test: results.csv from 2 Slurm shards equals the local run ($(($(wc -l <"$work/local_results/results.csv") - 1)) rows)"
else
  echo "slurm_test: results differ:"; head -c 4000 "$work/diff.txt"; exit 1
fi
