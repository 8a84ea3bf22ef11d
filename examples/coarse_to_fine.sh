#!/usr/bin/env bash
# Coarse to fine with PROCA: a short training (40 iterations: enough to run
# every stage, not to retrieve well; the demo trains 1,500), the place codes
# as an index, then localization of the slice's queries — the top 10
# candidates matched to the map's 3D points, RANSAC PnP, refinement — and
# the benchmark's tables, with the copied top-1 pose (the paper's protocol)
# as a second row.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
synth_tiny
[[ -f "$WORK/maps/slice3/report.json" ]] || run map --dataset "$WORK/data" --slice 3 --out "$WORK/maps/slice3"
[[ -f "$WORK/runs/proca.json" ]] ||
  run train --data "$WORK/data/training" --out "$WORK/runs/proca" --iters 40 --report "$WORK/runs/proca.json"
run index --map "$WORK/maps/slice3" --retrieval proca --model "$WORK/runs/proca" --out "$WORK/indexes/proca-slice3"
for mode in refine copy; do
  run localize --map "$WORK/maps/slice3" --dataset "$WORK/data" --slice 3 --retrieval index \
    --index "$WORK/indexes/proca-slice3" --mode "$mode" --out "$WORK/poses/proca-$mode.txt"
done
run eval --dataset "$WORK/data" --slices 3 --poses "$WORK/poses/proca-refine.txt" --label "PROCA + refine" \
  --poses "$WORK/poses/proca-copy.txt" --label "PROCA, copy" --out "$WORK/tables"
