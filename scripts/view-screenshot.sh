#!/usr/bin/env bash
# A PNG of a proca view (proca view --out DIR, or a demo's report/view/) as
# headless Chromium draws it with software WebGL: the picture in the README.
#   scripts/view-screenshot.sh VIEW_DIR OUT.png [WIDTH,HEIGHT] [FRAGMENT]
# FRAGMENT (e.g. 'slice=slice 20&method=PROCA + refine') ticks only those
# slices and methods (docs/commands/view.md).
set -euo pipefail
view="$(readlink -f "$1")"
out="$(readlink -f "$2")"
size="${3:-1400,860}"
fragment="${4:-}"
[ -f "$view/index.html" ] || { echo "view-screenshot: $view/index.html: not a proca view" >&2; exit 1; }
command -v chromium > /dev/null || { echo "view-screenshot: chromium is not installed (scripts/install-deps.sh)" >&2; exit 1; }
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
chromium --headless --no-sandbox --use-gl=swiftshader --enable-unsafe-swiftshader \
  --disable-background-networking --disable-component-update --disable-sync --no-first-run \
  --user-data-dir="$profile" --window-size="$size" --virtual-time-budget=10000 \
  --screenshot="$out" "file://$view/index.html${fragment:+#${fragment// /%20}}" 2> "$profile/err" ||
  { tail -5 "$profile/err" >&2; exit 1; }
echo "$out"
