#!/usr/bin/env bash
# Runs fuzz targets for FUZZ_RUNS executions each, over their seed corpus
# and every regression input kept in the repository (fuzz/corpus/NAME).
# New inputs that reach new code go to BUILD/corpus/NAME (the repository's
# corpus stays as committed); a crash is written to BUILD/crashes/NAME/ and
# fails the run. One line per target: executions, seconds, crashes.
#   run_fuzzers.sh BUILD_FUZZ_DIR NAME...
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$1"; shift
runs="${FUZZ_RUNS:-1000000}"
failed=0
summary="$build/fuzz-summary.txt"
: > "$summary"
for name in "$@"; do
  work="$build/corpus/$name"; crashes="$build/crashes/$name"
  mkdir -p "$work" "$crashes"
  start=$(date +%s)
  stamp="$build/.start-$name"
  touch "$stamp"
  # -rss_limit_mb: a parser that allocates what a length field claims
  # instead of what the file holds is a finding, not a slow run.
  "$build/${name}_fuzzer" -runs="$runs" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$crashes/" -print_final_stats=1 "$work" "$here/corpus/$name" \
      > "$build/$name.log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/$name.log" | grep -o '[0-9]*$' | tail -1)
  # This run's crash inputs only (earlier ones stay until kept and removed).
  found=$(find "$crashes" -type f -newer "$stamp" | wc -l)
  rm -f "$stamp"
  line="$name: ${execs:-0} executions in ${secs} s, exit $rc, $found crash inputs"
  echo "$line" | tee -a "$summary"
  if [ $rc -ne 0 ] || [ "$found" -ne 0 ]; then failed=1; tail -30 "$build/$name.log"; fi
done
exit $failed
