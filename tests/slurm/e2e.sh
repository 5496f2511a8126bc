#!/usr/bin/env bash
# End-to-end check of `granlift sweep slurm` against a real single-node SLURM (docs/sweeps.md).
#
# Installs Debian's slurm-wlm and munge if they are absent, starts munged, slurmctld and slurmd
# on localhost with a private configuration (everything under one temporary directory: no file
# outside it is written, and the daemons are stopped at the end, whatever happens), submits a
# small sweep as a job array plus a merge job that depends on it, waits for both, and checks
# that the merged table is the one a local `granlift sweep run` + `merge` of the same sweep
# gives, bit for bit. Needs root (the daemons). Not part of .ci/run.
#
# It never purges packages or runs `apt-get autoremove` (removing libmunge2 would also remove
# lammps and OpenMPI).
#
# Usage, from anywhere: tests/slurm/e2e.sh        (KEEP=1 keeps the temporary directory)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
cd "$repo"

if [ "$(id -u)" -ne 0 ]; then
  echo "e2e.sh: needs root (it starts munged, slurmctld and slurmd)" >&2
  exit 2
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "== installing slurm-wlm and munge"
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge
fi

echo "== building granlift"
cargo build --release -q -p granlift-cli
bin=$repo/target/release/granlift

work=$(mktemp -d /tmp/granlift-slurm-e2e.XXXXXX)
chmod 700 "$work"
pids=()
cleanup() {
  status=$?
  for p in "${pids[@]}"; do
    kill "$p" 2>/dev/null || true
  done
  for p in "${pids[@]}"; do
    wait "$p" 2>/dev/null || true
  done
  if [ "${KEEP:-0}" = 1 ] || [ $status -ne 0 ]; then
    echo "e2e.sh: logs and state kept in $work"
  else
    rm -rf "$work"
  fi
  exit $status
}
trap cleanup EXIT

host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024) - 1024}' /proc/meminfo)
mkdir -p "$work/state" "$work/spool"

echo "== starting munged (private key and socket)"
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
munged --force --foreground \
  --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed" \
  >"$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$work/munge.socket" ] && break; sleep 0.1; done
[ -S "$work/munge.socket" ] || { echo "munged did not start"; cat "$work/munged.log"; exit 1; }

cat > "$work/slurm.conf" <<EOF
ClusterName=granlift-e2e
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.socket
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
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MaxArraySize=1001
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=e2e Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf

echo "== starting slurmctld and slurmd on $host"
slurmctld -D -c -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
sleep 1
slurmd -D -N "$host" -f "$SLURM_CONF" >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 120); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n1 || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
sinfo -N
[ "$state" = idle ] || { echo "the node did not come up"; tail -n 30 "$work/slurmctld.log" "$work/slurmd.log"; exit 1; }

echo "== the sweep"
cat > "$work/sweep.toml" <<'EOF'
# 2 tilts x 2 restitutions x 2 members of a small system: 8 tasks.
seeds = 2
[base]
system = { n = 200, lx = 30.0, ly = 30.0, seed = 3 }
obstacle = { a = 3.0 }
run = { thermal_steps = 500, measure_steps = 5000, block = 500 }
[axes]
"obstacle.phi" = [-0.7853981633974483, 0.0]
"contact.gamma_n" = [10, 100]
EOF
"$bin" sweep plan "$work/sweep.toml" --speed 10 | tail -n 3

echo "== submitting the array and the merge"
"$bin" sweep slurm "$work/sweep.toml" --out "$work/cluster" --partition e2e --array-limit 2 \
  --time 00:10:00 --submit
cat "$work/cluster/slurm/array.sbatch"

echo "== waiting for the jobs"
for _ in $(seq 600); do
  left=$(squeue -h | wc -l)
  [ "$left" -eq 0 ] && break
  sleep 1
done
[ "$left" -eq 0 ] || { echo "jobs still queued after 10 minutes"; squeue; exit 1; }
"$bin" sweep status "$work/cluster"
echo "-- merge job log:"
cat "$work/cluster/slurm/logs/merge.out"
[ -f "$work/cluster/table/points.csv" ] || { echo "the merge job wrote no table"; ls "$work/cluster/slurm/logs"; cat "$work/cluster/slurm/logs/"*; exit 1; }

echo "== the same sweep locally"
"$bin" sweep run "$work/sweep.toml" --out "$work/local" --jobs 2 --quiet
"$bin" sweep merge "$work/local" --out "$work/local-table"

echo "== comparing"
diff -r "$work/local-table" "$work/cluster/table"
echo "points.csv:"
cut -d, -f1-6 "$work/cluster/table/points.csv"
echo "e2e.sh: the SLURM array + merge gives the local table bit for bit ($(ls "$work/cluster/runs" | wc -l) runs)"

echo "== granlift reproduce --slurm: the runs as an array, then merge and figures"
cat > "$work/micro.toml" <<'EOF'
# The paper's a = 10 geometry, very short runs: 2 k x 2 gamma_n x 3 phi x 2 members.
seeds = 2
[base]
system = { n = 2500, lx = 100.0, ly = 100.0, seed = 3 }
obstacle = { a = 10.0, k = 0.8 }
run = { thermal_steps = 200, measure_steps = 800, block = 200, field_every = 20 }
[first_member]
output = { snapshot = true }
[axes]
"obstacle.k" = [0.8, 0.2]
"contact.gamma_n" = [10, 100]
"obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 3 }
EOF
"$bin" reproduce --sweep "$work/micro.toml" --out "$work/paper" --slurm --partition e2e \
  --array-limit 2 --time 00:10:00 --submit
for _ in $(seq 600); do
  left=$(squeue -h | wc -l)
  [ "$left" -eq 0 ] && break
  sleep 1
done
[ "$left" -eq 0 ] || { echo "jobs still queued after 10 minutes"; squeue; exit 1; }
cat "$work/paper/sweep/slurm/logs/merge.out"
for f in report.md claims.json lift_k.png lift_k.svg lift_k.csv; do
  [ -s "$work/paper/$f" ] || { echo "reproduce --slurm wrote no $f"; exit 1; }
done
"$bin" reproduce --sweep "$work/micro.toml" --out "$work/paper-local" --jobs 2 --quiet >/dev/null
cmp "$work/paper/claims.json" "$work/paper-local/claims.json"
cmp "$work/paper/table/points.csv" "$work/paper-local/table/points.csv"
echo "e2e.sh: PASS: the SLURM array + merge gives the local table bit for bit, and reproduce --slurm the local claims.json"
