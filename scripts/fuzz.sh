#!/usr/bin/env bash
# Fuzzes every parser of user input with libFuzzer (fuzz/): builds the
# Clang ASan + UBSan build that scripts/sanitize.sh uses and runs each
# target for FUZZ_RUNS executions (default 1,000,000) over its committed
# corpus. Summary: BUILD/fuzz/fuzz-summary.txt; a crash input lands in
# BUILD/fuzz/crashes/NAME/ — fix it and keep it in fuzz/corpus/NAME/.
#   fuzz.sh [NAME...]   only these targets (default: all)
#   BUILD_DIR  build folder (default: build-sanitize/ in the checkout)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build-sanitize}"
source "$root/scripts/sanitizer-build.sh"
configure_sanitizer_build "$root" "$build" -DPROCA_FUZZ_RUNS="${FUZZ_RUNS:-1000000}"
if [ $# -eq 0 ]; then
  cmake --build "$build" -j2 --target fuzz
else
  cmake --build "$build" -j2 --target $(printf '%s_fuzzer ' "$@")
  FUZZ_RUNS="${FUZZ_RUNS:-1000000}" bash "$root/fuzz/run_fuzzers.sh" "$build/fuzz" "$@"
fi
