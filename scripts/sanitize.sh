#!/usr/bin/env bash
# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer:
# installs Clang (install-deps.sh --sanitizers), configures a Clang build
# with -fsanitize=address,undefined (any finding aborts the test that hit
# it) and runs every test except the long end-to-end ones (the demo and
# the suites that drive COLMAP through whole maps), which the Release CI
# run covers. The same build holds the fuzz targets (scripts/fuzz.sh).
#   BUILD_DIR  build folder (default: build-sanitize/ in the checkout)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build-sanitize}"
source "$root/scripts/sanitizer-build.sh"
configure_sanitizer_build "$root" "$build"
cmake --build "$build" -j2
cd "$build"
ctest --output-on-failure -E "$PROCA_SANITIZE_EXCLUDE"
