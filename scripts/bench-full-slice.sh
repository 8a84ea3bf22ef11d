#!/usr/bin/env bash
# One slice of the `full` preset (1024x768, the Extended CMU-Seasons' size)
# through every stage, each under /usr/bin/time -v: seconds, peak resident
# memory, disk. The numbers behind the README's scale-out table.
#   scripts/bench-full-slice.sh OUT_DIR [PROCA] [SLICE] [QUERY_STRIDE] [PROCA_RUN]
#     SLICE         default 4 (urban)
#     QUERY_STRIDE  localize and eval every Nth query (default 1: all)
#     PROCA_RUN     a trained run to also index with (train is reused, not rerun)
# Writes OUT_DIR/full-slice.json, prints one line per stage and then the
# whole benchmark extrapolated to 1, 8 and 24 workers (scale-estimate.sh). Stages that
# finished earlier are skipped (each command resumes), their numbers kept.
set -euo pipefail
out="$1"
proca="$(readlink -f "${2:-build/pipeline/proca}")"
slice="${3:-4}"
stride="${4:-1}"
run="${5:-}"
mkdir -p "$out/stages"
out="$(cd "$out" && pwd)"

# stage NAME CMD...: runs CMD under /usr/bin/time -v unless NAME finished
# before; the report is in stages/NAME.time.
stage() {
  local name="$1"
  shift
  if [ -f "$out/stages/$name.done" ]; then echo "$name: done earlier"; return; fi
  echo "$name: $*"
  /usr/bin/time -v -o "$out/stages/$name.time" "$@" > "$out/stages/$name.out" 2>&1 ||
    { tail -20 "$out/stages/$name.out" >&2; echo "FAIL: $name" >&2; exit 1; }
  touch "$out/stages/$name.done"
}
field() { grep "$2" "$out/stages/$1.time" | sed 's/.*: //'; }
seconds() {  # wall clock "h:mm:ss" or "m:ss.ss" as seconds
  field "$1" "Elapsed (wall clock)" | awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; print s }'
}

stage synth "$proca" synth --preset full --slices "$slice" --train-frames 2 --seed 1 --threads 2 --out "$out/data"
stage map "$proca" map --dataset "$out/data" --slice "$slice" --threads 2 --out "$out/map"
stage map_load "$proca" map --stats "$out/map"
stage index_densevlad "$proca" index --map "$out/map" --retrieval densevlad --out "$out/index-densevlad"
if [ -n "$run" ]; then
  stage index_proca "$proca" index --map "$out/map" --retrieval proca --model "$run" --out "$out/index-proca"
fi
stage localize "$proca" localize --map "$out/map" --dataset "$out/data" --slice "$slice" --retrieval index \
  --index "$out/index-densevlad" --mode refine --top-k 10 --query-stride "$stride" --threads 2 \
  --out "$out/poses.txt" --report "$out/localize.json"
stage eval "$proca" eval --dataset "$out/data" --slices "$slice" --query-stride "$stride" --poses "$out/poses.txt" \
  --label "DenseVLAD + refine" --out "$out/tables"

refs=$(ls "$out/data/slice$slice/database" | wc -l)
all_queries=$(ls "$out/data/slice$slice/query" | wc -l)
queries=$(( (all_queries + stride - 1) / stride ))
kb() { du -sk "$1" | cut -f1; }
{
  echo "{"
  echo "  \"slice\": $slice, \"reference_images\": $refs, \"query_images\": $all_queries, \"localized_queries\": $queries,"
  echo "  \"disk_kb\": {\"slice_images\": $(kb "$out/data/slice$slice"), \"map_folder\": $(kb "$out/map"),"
  echo "              \"map_store\": $(( $(stat -c %s "$out/map/map.proca") / 1024 )), \"index_densevlad\": $(kb "$out/index-densevlad")},"
  echo "  \"stages\": {"
  first=1
  for f in "$out"/stages/*.time; do
    name="$(basename "$f" .time)"
    [ $first -eq 1 ] || echo ","
    first=0
    printf '    "%s": {"seconds": %s, "peak_rss_mb": %s}' "$name" "$(seconds "$name")" \
      "$(( $(field "$name" "Maximum resident set size") / 1024 ))"
  done
  echo ""
  echo "  }"
  echo "}"
} > "$out/full-slice.json"
cat "$out/full-slice.json"
echo
bash "$(dirname "$0")/scale-estimate.sh" "$out"
