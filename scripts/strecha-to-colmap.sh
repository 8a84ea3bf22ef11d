#!/usr/bin/env bash
# Converts Strecha-style ground-truth cameras (one NAME.camera per image: K
# as 3 rows, a row of distortion zeros, R camera-to-world as 3 rows, the
# centre C, then width height) into a COLMAP text model (world-to-camera),
# so that `proca map --images DIR --model MODEL` can map the images with
# the true poses.
#   scripts/strecha-to-colmap.sh CAMERAS_DIR IMAGE_EXT OUT_MODEL_DIR
#   e.g. scripts/strecha-to-colmap.sh ../shared/data/strecha-fountain-P11-768/cameras png /tmp/fountain-model
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: $0 CAMERAS_DIR IMAGE_EXT OUT_MODEL_DIR" >&2
  exit 2
fi
cams="$1"; ext="$2"; out="$3"
mkdir -p "$out"
: > "$out/cameras.txt.tmp"; : > "$out/images.txt.tmp"
id=0
for f in "$cams"/*.camera; do
  id=$((id + 1))
  name="$(basename "$f" .camera).$ext"
  awk -v id="$id" -v name="$name" -v camfile="$out/cameras.txt.tmp" -v imgfile="$out/images.txt.tmp" '
    NF > 0 { for (i = 1; i <= NF; i++) v[n++] = $i }
    END {
      if (n != 26) { printf "%s: expected 26 numbers, got %d\n", FILENAME, n > "/dev/stderr"; exit 1 }
      fx = v[0]; cx = v[2]; fy = v[4]; cy = v[5];
      # R (camera-to-world) rows at v[12..20]; world-to-camera is its transpose.
      for (r = 0; r < 3; r++) for (c = 0; c < 3; c++) W[r, c] = v[12 + 3 * c + r];
      Cx = v[21]; Cy = v[22]; Cz = v[23]; w = v[24]; h = v[25];
      tx = -(W[0,0]*Cx + W[0,1]*Cy + W[0,2]*Cz);
      ty = -(W[1,0]*Cx + W[1,1]*Cy + W[1,2]*Cz);
      tz = -(W[2,0]*Cx + W[2,1]*Cy + W[2,2]*Cz);
      # Rotation matrix to Hamilton quaternion (Shepperd).
      tr = W[0,0] + W[1,1] + W[2,2];
      if (tr > 0) { s = sqrt(tr + 1) * 2; qw = s / 4; qx = (W[2,1] - W[1,2]) / s; qy = (W[0,2] - W[2,0]) / s; qz = (W[1,0] - W[0,1]) / s }
      else if (W[0,0] > W[1,1] && W[0,0] > W[2,2]) { s = sqrt(1 + W[0,0] - W[1,1] - W[2,2]) * 2; qw = (W[2,1] - W[1,2]) / s; qx = s / 4; qy = (W[0,1] + W[1,0]) / s; qz = (W[0,2] + W[2,0]) / s }
      else if (W[1,1] > W[2,2]) { s = sqrt(1 + W[1,1] - W[0,0] - W[2,2]) * 2; qw = (W[0,2] - W[2,0]) / s; qx = (W[0,1] + W[1,0]) / s; qy = s / 4; qz = (W[1,2] + W[2,1]) / s }
      else { s = sqrt(1 + W[2,2] - W[0,0] - W[1,1]) * 2; qw = (W[1,0] - W[0,1]) / s; qx = (W[0,2] + W[2,0]) / s; qy = (W[1,2] + W[2,1]) / s; qz = s / 4 }
      printf "%d PINHOLE %d %d %.10g %.10g %.10g %.10g\n", id, w, h, fx, fy, cx, cy >> camfile;
      printf "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %d %s\n\n", id, qw, qx, qy, qz, tx, ty, tz, id, name >> imgfile;
    }' "$f"
done
mv "$out/cameras.txt.tmp" "$out/cameras.txt"
mv "$out/images.txt.tmp" "$out/images.txt"
: > "$out/points3D.txt"
echo "wrote $id cameras and images to $out"
