#!/usr/bin/env bash
# Opens a proca view (index.html) in headless Chromium with software WebGL
# and checks what it drew: <body>'s data-points, data-cameras and
# data-queries must equal the given counts, and a screenshot's 3D canvas
# (right of the 300 px panel) must not be blank. Exit 77 without Chromium.
#   view_browser_check.sh INDEX_HTML POINTS CAMERAS QUERIES SCREENSHOT_PNG
set -euo pipefail
html="$(readlink -f "$1")"
want_points="$2" want_cameras="$3" want_queries="$4" shot="$5"
command -v chromium > /dev/null || { echo "SKIP: chromium is not installed"; exit 77; }

profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
# As root Chromium needs --no-sandbox; the closed network needs the
# background services off, or each start waits on refused connections.
browser() {
  timeout 120 chromium --headless --no-sandbox --use-gl=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run \
    --disable-default-apps --user-data-dir="$profile" --window-size=1200,800 \
    --virtual-time-budget=10000 "$@" "file://$html" 2> "$profile/chromium.err"
}
dom="$(browser --dump-dom)" || { tail -5 "$profile/chromium.err" >&2; echo "FAIL: chromium --dump-dom" >&2; exit 1; }
attr() { sed -n "s/.*<body[^>]* $1=\"\([^\"]*\)\".*/\1/p" <<< "$dom" | head -1; }
error="$(attr data-error)"
[ -z "$error" ] || { echo "FAIL: the page reports: $error" >&2; exit 1; }
points="$(attr data-points)" cameras="$(attr data-cameras)" queries="$(attr data-queries)"
[ -n "$points" ] || { echo "FAIL: the page never drew (no data-points on <body>)" >&2; exit 1; }
[ "$points" = "$want_points" ] || { echo "FAIL: data-points $points, the map has $want_points" >&2; exit 1; }
[ "$cameras" = "$want_cameras" ] || { echo "FAIL: data-cameras $cameras, the map has $want_cameras images" >&2; exit 1; }
[ "$queries" = "$want_queries" ] || { echo "FAIL: data-queries $queries, the submission has $want_queries" >&2; exit 1; }

browser --screenshot="$shot" > /dev/null || { tail -5 "$profile/chromium.err" >&2; echo "FAIL: chromium --screenshot" >&2; exit 1; }
python3 "$(dirname "${BASH_SOURCE[0]}")/canvas_not_blank.py" "$shot" 300
