#!/usr/bin/env bash
# The demo's localization rows on several worlds, and one table of them:
# for each seed, `proca demo --seed S` (without the COLMAP peer) into
# OUT_DIR/seed-S, its tables kept as OUT_DIR/tables-seed-S.json; then
# OUT_DIR/seeds.md with every row's mean and min–max over the seeds, by
# area and overall, at the three thresholds (scripts/seed-table.py).
#   scripts/bench-seeds.sh OUT_DIR "SEEDS" [PROCA] [-- DEMO_ARGS...]
#     SEEDS      e.g. "101 102 103" (fresh worlds: never used to choose anything)
#     DEMO_ARGS  passed to every `proca demo` (e.g. --preset tiny --iters 40)
# KEEP=1 keeps each seed's demo folder (a small world's is ~1.5 GB);
# otherwise it is removed once its tables are copied. A seed whose tables
# are there is not run again; an interrupted one resumes (the demo does).
set -euo pipefail
out="$1"
seeds="$2"
proca="$(readlink -f "${3:-build/pipeline/proca}")"
shift $(($# < 3 ? $# : 3))
[ "${1:-}" = "--" ] && shift
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
tables=()
for s in $seeds; do
  kept="$out/tables-seed-$s.json"
  if [ ! -f "$kept" ]; then
    echo "seed $s: proca demo --seed $s --colmap-slice none $* --out $out/seed-$s"
    start=$(date +%s)
    "$proca" demo --seed "$s" --colmap-slice none "$@" --out "$out/seed-$s" > "$out/seed-$s.log" 2>&1 ||
      { tail -20 "$out/seed-$s.log" >&2; echo "FAIL: seed $s" >&2; exit 1; }
    cp "$out/seed-$s/report/tables.json" "$kept.partial"
    mv "$kept.partial" "$kept"
    echo "seed $s: $(( $(date +%s) - start )) s"
    [ "${KEEP:-0}" = 1 ] || rm -rf "$out/seed-$s"
  fi
  tables+=("$kept")
done
python3 "$here/seed-table.py" "${tables[@]}" > "$out/seeds.md.partial"
mv "$out/seeds.md.partial" "$out/seeds.md"
cat "$out/seeds.md"
