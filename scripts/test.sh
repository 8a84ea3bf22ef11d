#!/usr/bin/env bash
# The README's test command: installs missing Debian packages, configures a
# Release build, builds with two jobs and runs every test with ctest.
#   BUILD_DIR  build folder (default: build/ in the checkout)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"

bash "$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2
cd "$build"
# Two at a time: most tests keep one core busy (the demo test, which keeps
# both, runs alone); see docs/testing.md.
ctest --output-on-failure -j2
