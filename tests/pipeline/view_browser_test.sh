#!/usr/bin/env bash
# `proca view` on the tiny preset, opened in a real browser: headless
# Chromium (software WebGL) loads the page from file://, and once it has
# drawn, <body>'s data-points, data-cameras and data-queries must equal the
# map's points and images and the submission's poses. A screenshot's canvas
# must not be blank. Skipped (exit 77) without Chromium or three.js.
#   view_browser_test.sh PROCA WORK_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/script_test_setup.sh" "$@"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

command -v chromium > /dev/null || { echo "SKIP: chromium is not installed (scripts/install-deps.sh)"; exit 77; }
[ -f /usr/share/javascript/three/three.min.js ] || { echo "SKIP: three.js (libjs-three) is not installed"; exit 77; }

run synth --preset tiny --reference-frames 8 --train-frames 2 --out d
run map --dataset d --slice 3 --out m
run localize --map m --dataset d --slice 3 --retrieval oracle --query-stride 2 --out p.txt
run view --map m --dataset d --slice 3 --poses p.txt --label oracle --out v

# What the page must draw: the map's points (under the default budget, all
# of them) and images, and one frustum per pose of the submission.
stats="$("$proca" map --stats m 2> /dev/null)"
images="$(sed -n 's/.*images \([0-9]*\),.*/\1/p' <<< "$stats")"
points="$(sed -n 's/.*points \([0-9]*\),.*/\1/p' <<< "$stats")"
queries="$(wc -l < p.txt)"
[ "$images" -gt 0 ] && [ "$points" -gt 0 ] && [ "$queries" -gt 0 ] || fail "no map or no poses: $stats, $queries poses"

bash "$here/view_browser_check.sh" "$work/v/index.html" "$points" "$images" "$queries" "$work/shot.png"
echo "view drawn in Chromium: $points points, $images reference cameras, $queries queries"
