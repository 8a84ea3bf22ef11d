#!/usr/bin/env bash
# The README's main command. It installs what is missing, builds proca and
# runs `proca demo`. Until the demo stage exists it shows what proca offers.
#   BUILD_DIR  build folder (default: build/ in the checkout)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"

bash "$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2 --target proca
"$build/pipeline/proca" --version
"$build/pipeline/proca" --help
