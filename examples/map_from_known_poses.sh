#!/usr/bin/env bash
# A reference map from images with known poses: COLMAP extracts and matches
# SIFT features and triangulates them with every pose held fixed; proca
# stores the result (images, keypoints, descriptors, 3D points) as one map.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
synth_tiny
run map --dataset "$WORK/data" --slice 3 --out "$WORK/maps/slice3"
# How good is it? Track lengths, reprojection error, and the distance of the
# points to the synthetic world's true surfaces.
run map --stats "$WORK/maps/slice3" --mesh "$WORK/data/scene.ply" --export-ply "$WORK/slice3.ply" --voxel 0.2
