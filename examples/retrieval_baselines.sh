#!/usr/bin/env bash
# The coarse stage's two classic baselines on one slice: the SeqSLAM
# thumbnail and DenseVLAD, each as a FAISS index of the map's reference
# images, scored by Recall@K (a hit: within 5 m and 30 degrees).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
synth_tiny
[[ -f "$WORK/maps/slice3/report.json" ]] || run map --dataset "$WORK/data" --slice 3 --out "$WORK/maps/slice3"
for method in tiny densevlad; do
  run index --map "$WORK/maps/slice3" --retrieval "$method" --out "$WORK/indexes/$method-slice3"
  run recall --index "$WORK/indexes/$method-slice3" --map "$WORK/maps/slice3" --dataset "$WORK/data" --slice 3
done
