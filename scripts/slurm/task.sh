#!/usr/bin/env bash
# One task of scripts/slurm/benchmark.sh: the stage's proca command for the
# slice (and query part) this array task stands for. Each command resumes,
# so a task that failed or was preempted is run again as it is.
#   task.sh STAGE ENV_FILE      STAGE: map, train, index, localize, merge, eval
set -euo pipefail
stage="$1"
source "$2"
task="${SLURM_ARRAY_TASK_ID:-0}"
threads="${SLURM_CPUS_PER_TASK:-1}"
say() { echo "[$(date -u +%FT%TZ) $(hostname -s) $stage task $task] $*"; }
run() { say "$*"; "$@"; }
index_dir() { echo "$OUT/indexes/$METHOD-slice$1"; }
part_dir() { echo "$OUT/parts/slice$1"; }

case "$stage" in
  map)
    s="${SLICES[$task]}"
    run "$PROCA" map --dataset "$DATA" --slice "$s" --out "$OUT/maps/slice$s" --threads "$threads"
    ;;
  train)
    resume=()
    if ls "$RUN"/checkpoints/iter-*.pt > /dev/null 2>&1; then resume=(--resume); fi
    run "$PROCA" train --data "$DATA/training" --out "$RUN" --iters "$TRAIN_ITERS" --threads "$threads" "${resume[@]}"
    ;;
  index)
    s="${SLICES[$task]}"
    model=()
    if [ "$METHOD" = proca ]; then model=(--model "$RUN"); fi
    run "$PROCA" index --map "$OUT/maps/slice$s" --retrieval "$METHOD" "${model[@]}" --out "$(index_dir "$s")"
    ;;
  localize)
    s="${SLICES[$((task / SHARDS))]}"
    part=$((task % SHARDS))
    mkdir -p "$(part_dir "$s")"
    run "$PROCA" localize --map "$OUT/maps/slice$s" --dataset "$DATA" --slice "$s" --retrieval index \
      --index "$(index_dir "$s")" --mode refine --query-stride "$QUERY_STRIDE" --threads "$threads" \
      "${LOCALIZE_ARGS[@]}" --shard "$part/$SHARDS" --out "$(part_dir "$s")/part$part.txt"
    ;;
  merge)
    mkdir -p "$OUT/poses"
    all=()
    for s in "${SLICES[@]}"; do
      parts=()
      for ((p = 0; p < SHARDS; p++)); do parts+=("$(part_dir "$s")/part$p.txt"); done
      run "$PROCA" merge "${parts[@]}" --out "$OUT/poses/slice$s.txt"
      all+=("$OUT/poses/slice$s.txt")
    done
    # One submission over all slices, as the benchmark takes it.
    cat "${all[@]}" > "$OUT/poses/all.txt.tmp"
    mv "$OUT/poses/all.txt.tmp" "$OUT/poses/all.txt"
    say "wrote $(wc -l < "$OUT/poses/all.txt") poses to $OUT/poses/all.txt"
    ;;
  eval)
    run "$PROCA" eval --dataset "$DATA" --query-stride "$QUERY_STRIDE" --poses "$OUT/poses/all.txt" \
      --label "$METHOD + refine" --out "$OUT/tables"
    ;;
  *)
    echo "task.sh: unknown stage $stage" >&2
    exit 2
    ;;
esac
