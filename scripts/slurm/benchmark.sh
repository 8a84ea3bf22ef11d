#!/usr/bin/env bash
# The benchmark on a Slurm cluster, as job arrays with dependencies:
#   maps (one task per slice) [+ PROCA training, beside them]
#   -> indexes (one task per slice)
#   -> localization (one task per slice and query part: --shard I/N)
#   -> merge (proca merge per slice, then one submission)  -> eval
# Every task is a proca command that resumes, so a failed or preempted task
# is simply submitted again. A failed task cancels the jobs that need it
# (--kill-on-invalid-dep). Prints the job ids; with --wait, blocks until the
# tables are written and exits with the last job's status.
#
#   benchmark.sh --data DATA --out OUT [options]
#     --proca BIN           proca executable on the nodes (default: proca on PATH)
#     --method M            densevlad (default), tiny, or proca (trained here unless --model)
#     --model RUN           a trained PROCA run for --method proca
#     --train-iters N       iterations when PROCA is trained here (default 4000)
#     --shards N            query parts per slice (default 4)
#     --query-stride S      every Sth query of each slice (default 1)
#     --localize-args "A"   more localize options, e.g. "--sequence --rig"
#     --partition P         Slurm partition (default: the cluster's default)
#     --wait                wait for the tables
# Resources per task (cores and memory, MB) come from PROCA_SLURM_<STAGE>_CPUS
# and _MEM (stages MAP, TRAIN, INDEX, LOCALIZE, MERGE). The defaults (2
# cores; 4,000 MB for maps and indexes, 6,000 for training, 3,000 for
# localization, 1,000 for merge and eval) are starting points, not
# measurements: docs/scale-out.md has what a 1024x768 slice was measured
# to need so far.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

data="" out="" proca="proca" method="densevlad" model="" iters=4000 shards=4 stride=1 loc_args="" partition="" wait=0
while [ $# -gt 0 ]; do
  case "$1" in
    --data) data="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --proca) proca="$2"; shift 2 ;;
    --method) method="$2"; shift 2 ;;
    --model) model="$2"; shift 2 ;;
    --train-iters) iters="$2"; shift 2 ;;
    --shards) shards="$2"; shift 2 ;;
    --query-stride) stride="$2"; shift 2 ;;
    --localize-args) loc_args="$2"; shift 2 ;;
    --partition) partition="$2"; shift 2 ;;
    --wait) wait=1; shift ;;
    *) echo "benchmark.sh: unknown option $1 (see the head of $0)" >&2; exit 2 ;;
  esac
done
[ -n "$data" ] && [ -n "$out" ] || { echo "benchmark.sh: give --data DATA --out OUT" >&2; exit 2; }
[ -d "$data" ] || { echo "benchmark.sh: $data: no such dataset folder" >&2; exit 1; }
case "$method" in densevlad | tiny | proca) ;; *) echo "benchmark.sh: --method $method: densevlad, tiny or proca" >&2; exit 2 ;; esac
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "benchmark.sh: --shards $shards: a positive number" >&2; exit 2; }
command -v sbatch > /dev/null || { echo "benchmark.sh: sbatch not found (Slurm's client, package slurm-client)" >&2; exit 1; }

data="$(cd "$data" && pwd)"
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
command -v "$proca" > /dev/null || { echo "benchmark.sh: --proca $proca: not found or not executable" >&2; exit 1; }
proca="$(readlink -f "$(command -v "$proca")")"  # an absolute path for the nodes
slices=$(cd "$data" && ls -d slice* 2> /dev/null | sed 's/^slice//' | sort -n | tr '\n' ' ')
[ -n "$slices" ] || { echo "benchmark.sh: $data has no slice folders" >&2; exit 1; }
set -- $slices
nslices=$#
run=""
if [ -n "$model" ]; then
  [ -e "$model" ] || { echo "benchmark.sh: --model $model: no such run" >&2; exit 1; }
  run="$(readlink -f "$model")"  # the tasks run in OUT
elif [ "$method" = proca ]; then
  run="$out/runs/full"
fi

# What every task reads (task.sh sources it).
cat > "$out/benchmark.env" << ENV
PROCA=$(printf '%q' "$proca")
DATA=$(printf '%q' "$data")
OUT=$(printf '%q' "$out")
SLICES=($slices)
METHOD=$method
RUN=$(printf '%q' "$run")
TRAIN_ITERS=$iters
SHARDS=$shards
QUERY_STRIDE=$stride
LOCALIZE_ARGS=($loc_args)
ENV

res() {  # res STAGE DEFAULT_CPUS DEFAULT_MEM: sbatch resource options
  local c m
  c="$(eval echo "\${PROCA_SLURM_$1_CPUS:-$2}")"
  m="$(eval echo "\${PROCA_SLURM_$1_MEM:-$3}")"
  echo "--cpus-per-task=$c --mem=$m"
}
submit() {  # submit NAME DEPENDENCY ARRAY RESOURCES STAGE: prints the job id
  local name="$1" dep="$2" array="$3" resources="$4" stage="$5" args=()
  args=(--parsable --job-name="proca-$name" --chdir="$out" $resources)
  if [ -n "$array" ]; then args+=(--array="$array" --output="$out/logs/%x-%A_%a.out"); else args+=(--output="$out/logs/%x-%j.out"); fi
  [ -n "$partition" ] && args+=(--partition="$partition")
  [ -n "$dep" ] && args+=(--dependency="afterok:$dep" --kill-on-invalid-dep=yes)
  [ "$stage" = eval ] && [ "$wait" -eq 1 ] && args+=(--wait)
  sbatch "${args[@]}" "$here/task.sh" "$stage" "$out/benchmark.env" | cut -d';' -f1
}

maps=$(submit map "" "0-$((nslices - 1))" "$(res MAP 2 4000)" map)
echo "maps: job $maps (array of $nslices)"
index_dep="$maps"
if [ "$method" = proca ] && [ -z "$model" ]; then
  train=$(submit train "" "" "$(res TRAIN 2 6000)" train)
  echo "training: job $train"
  index_dep="$maps:$train"
fi
indexes=$(submit index "$index_dep" "0-$((nslices - 1))" "$(res INDEX 2 4000)" index)
echo "indexes: job $indexes (array of $nslices)"
localize=$(submit localize "$indexes" "0-$((nslices * shards - 1))" "$(res LOCALIZE 2 3000)" localize)
echo "localization: job $localize (array of $((nslices * shards)): $nslices slices x $shards parts)"
merge=$(submit merge "$localize" "" "$(res MERGE 1 1000)" merge)
echo "merge: job $merge"
if [ "$wait" -eq 1 ]; then echo "eval: submitted; waiting for it (the tables go to $out/tables.md)"; fi
eval_job=$(submit eval "$merge" "" "$(res MERGE 1 1000)" eval) ||
  { echo "benchmark.sh: the eval job failed or was cancelled (logs: $out/logs)" >&2; exit 1; }
echo "eval: job $eval_job (tables: $out/tables.md)"
