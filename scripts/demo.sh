#!/usr/bin/env bash
# The README's main command: installs what is missing, builds proca and runs
# `proca demo` (the whole pipeline on the synthetic `small` preset) into
# DEMO_DIR. Extra arguments go to `proca demo` (e.g. `--preset tiny --iters 40
# --query-stride 1`, two minutes). A re-run reuses the
# stages that finished.
#   BUILD_DIR  build folder (default: build/ in the checkout)
#   DEMO_DIR   demo folder (default: proca-demo/ in the checkout)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
demo="${DEMO_DIR:-$root/proca-demo}"

bash "$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2 --target proca
"$build/pipeline/proca" --version
"$build/pipeline/proca" demo --out "$demo" "$@"
