#!/usr/bin/env bash
# A real one-machine Slurm cluster for checking scripts/slurm/: munged,
# slurmctld and slurmd started in a temporary folder with their own key,
# config, state and ports (nothing of the system's /etc/slurm or munge is
# used or touched). It runs the tiny benchmark through benchmark.sh's job
# arrays, then one process (`proca localize` without --shard on the same
# maps and indexes) and checks that the merged submission equals that
# run's byte for byte and that the eval tables came out; then it stops the
# cluster. Needs root (slurmd starts jobs as their user) and Debian's
# slurmctld, slurmd, slurm-client and munge (scripts/install-deps.sh).
#   local-cluster.sh PROCA [WORK_DIR]     (env: SHARDS, default 3; SEED, default 5)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
proca="$(readlink -f "$1")"
work="${2:-$(mktemp -d /tmp/proca-slurm.XXXXXX)}"
shards="${SHARDS:-3}"
seed="${SEED:-5}"
fail() { echo "FAIL: $*" >&2; exit 1; }
# Exit 77 (ctest: skipped, and said so) where the cluster cannot start.
skip() { echo "SKIPPED: $*" >&2; exit 77; }
for tool in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$tool" > /dev/null || skip "$tool not found: scripts/install-deps.sh installs Slurm and munge"
done
[ "$(id -u)" -eq 0 ] || skip "run as root: slurmd starts each job as the user who submitted it"

rm -rf "$work"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
c="$work/cluster"
mkdir -p "$c/state" "$c/spool" "$c/munge"
chmod 700 "$c/munge"
node="$(hostname -s)"
# Ports of their own, so a system Slurm (6817/6818) is not disturbed.
port=$((20000 + ($$ % 20000)))

stop() {
  set +e
  [ -f "$c/slurmd.pid" ] && kill "$(cat "$c/slurmd.pid")" 2> /dev/null
  [ -f "$c/slurmctld.pid" ] && kill "$(cat "$c/slurmctld.pid")" 2> /dev/null
  sleep 1
  [ -f "$c/munge/munged.pid" ] && kill "$(cat "$c/munge/munged.pid")" 2> /dev/null
  pkill -f "slurmstepd.*$c" 2> /dev/null
  return 0
}
trap stop EXIT

dd if=/dev/urandom of="$c/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$c/munge/munge.key"
munged --force --key-file="$c/munge/munge.key" --socket="$c/munge/munge.socket" \
  --pid-file="$c/munge/munged.pid" --log-file="$c/munge/munged.log" --seed-file="$c/munge/munged.seed"

cpus=$(nproc)
mem=$(($(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) * 8 / 10))
cat > "$c/slurm.conf" << CONF
ClusterName=proca-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$c/munge/munge.socket
StateSaveLocation=$c/state
SlurmdSpoolDir=$c/spool
SlurmctldPidFile=$c/slurmctld.pid
SlurmdPidFile=$c/slurmd.pid
SlurmctldLogFile=$c/slurmctld.log
SlurmdLogFile=$c/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$c/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N "$node"
for _ in $(seq 60); do
  if sinfo -h -o '%T' 2> /dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
  sleep 1
done
sinfo -h -o '%T' | grep -qE '^(idle|mixed|allocated)' || { tail -20 "$c/slurmctld.log" "$c/slurmd.log" >&2; fail "the node did not come up"; }
echo "local-cluster: slurmctld and slurmd up on $node ($cpus CPUs, $mem MB), port $port"

start=$(date +%s)
"$proca" synth --preset tiny --seed "$seed" --out "$work/data" > "$work/synth.out" 2>&1 || { cat "$work/synth.out" >&2; fail synth; }
# Two cores per task on this machine: one task at a time, never two heavy ones.
export PROCA_SLURM_MAP_CPUS=$cpus PROCA_SLURM_INDEX_CPUS=$cpus PROCA_SLURM_LOCALIZE_CPUS=$cpus
bash "$here/benchmark.sh" --proca "$proca" --data "$work/data" --out "$work/bench" --shards "$shards" --wait ||
  { tail -n 30 "$work"/bench/logs/*.out >&2; fail "the benchmark's jobs failed"; }
cluster_s=$(($(date +%s) - start))
[ -f "$work/bench/tables.md" ] || fail "no tables from the eval job"

# One process on the same maps and indexes: the same poses, byte for byte.
start=$(date +%s)
mkdir -p "$work/single"
for m in "$work"/bench/maps/slice*; do
  s="${m##*slice}"
  "$proca" localize --map "$m" --dataset "$work/data" --slice "$s" --retrieval index \
    --index "$work/bench/indexes/densevlad-slice$s" --mode refine --threads "$cpus" \
    --out "$work/single/slice$s.txt" > "$work/single/slice$s.out" 2>&1 || { cat "$work/single/slice$s.out" >&2; fail "single-process localize"; }
  cmp "$work/single/slice$s.txt" "$work/bench/poses/slice$s.txt" ||
    fail "slice $s: the merged parts differ from one process's poses"
done
single_s=$(($(date +%s) - start))
parts=$(ls "$work"/bench/parts/slice*/part*.txt | wc -l)
echo "local-cluster: passed: $(ls -d "$work"/bench/maps/slice* | wc -l) slices, $parts localization parts merged into" \
  "$(wc -l < "$work/bench/poses/all.txt") poses equal to one process's; cluster run ${cluster_s} s" \
  "(maps, indexes, localization, merge, eval), single-process localization ${single_s} s"
