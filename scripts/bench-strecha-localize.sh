#!/usr/bin/env bash
# Real photographs, fine stage only: map the even-numbered Strecha
# fountain-P11 images with their ground-truth poses, then localize the
# odd-numbered ones with every reference image as a candidate, and report
# position and rotation errors against their ground truth.
#   scripts/bench-strecha-localize.sh STRECHA_DIR OUT_DIR [PROCA_BINARY]
#   e.g. scripts/bench-strecha-localize.sh ../shared/data/strecha-fountain-P11-768 /tmp/strecha build/pipeline/proca
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 STRECHA_DIR OUT_DIR [PROCA_BINARY]" >&2
  exit 2
fi
data="$1"; out="$2"; proca="${3:-build/pipeline/proca}"
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$out"
"$here/strecha-to-colmap.sh" "$data/cameras" png "$out/all-model" >/dev/null

# Even images are the map, odd ones the queries (by the number in the name).
mkdir -p "$out/even-model"
awk 'NF > 0 { n = $10; sub(/\..*/, "", n); if (n % 2 == 0) { print; print "" } }' \
  "$out/all-model/images.txt" > "$out/even-model/images.txt"
awk 'NR == FNR { if (NF > 0) { n = $10; sub(/\..*/, "", n); if (n % 2 == 0) keep[$9] = 1 }; next }
     ($1 in keep)' "$out/all-model/images.txt" "$out/all-model/cameras.txt" > "$out/even-model/cameras.txt"
: > "$out/even-model/points3D.txt"
awk 'NR == FNR { cam[$1] = $0; next }
     NF > 0 { n = $10; sub(/\..*/, "", n); if (n % 2 == 1) { split(cam[$9], c, " "); print $10, c[2], c[3], c[4], c[5], c[6], c[7], c[8] } }' \
  "$out/all-model/cameras.txt" "$out/all-model/images.txt" > "$out/odd-queries.txt"
awk 'NF > 0 { n = $10; sub(/\..*/, "", n); if (n % 2 == 1) print $10, $2, $3, $4, $5, $6, $7, $8 }' \
  "$out/all-model/images.txt" > "$out/odd-truth.txt"

"$proca" map --images "$data/images" --model "$out/even-model" --out "$out/map"
"$proca" localize --map "$out/map" --queries "$out/odd-queries.txt" --query-images "$data/images" \
  --truth "$out/odd-truth.txt" --retrieval exhaustive --out "$out/odd-poses.txt" --report "$out/report.json"
