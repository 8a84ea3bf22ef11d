#!/usr/bin/env bash
# The whole benchmark on W workers, extrapolated from one measured slice:
# the README's scale-out table, with its arithmetic.
#   scripts/scale-estimate.sh OUT_DIR [SLICES] [QUERIES_PER_SLICE] [WORKERS...]
#     OUT_DIR            a folder scripts/bench-full-slice.sh measured
#     SLICES             default 24 (the Extended CMU-Seasons)
#     QUERIES_PER_SLICE  default: the measured slice's query count
#     WORKERS            default 1 8 24; a worker is a machine like the
#                        measured one (its cores go to one task at a time)
# Maps and indexes are one task per slice, so W workers take
# ceil(SLICES / W) rounds of them; localization splits into query parts
# (--shard), so it divides by W; merge and eval run once.
set -euo pipefail
out="$1"
slices="${2:-24}"
queries="${3:-}"
shift $(( $# < 3 ? $# : 3 ))
workers=("$@")
[ ${#workers[@]} -gt 0 ] || workers=(1 8 24)

field() { grep "$2" "$out/stages/$1.time" | sed 's/.*: //'; }
seconds() {
  [ -f "$out/stages/$1.time" ] || { echo 0; return; }
  field "$1" "Elapsed (wall clock)" | awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; print s }'
}
peak_mb() {
  [ -f "$out/stages/$1.time" ] || { echo 0; return; }
  echo $(( $(field "$1" "Maximum resident set size") / 1024 ))
}
slice=$(ls -d "$out"/data/slice* | head -1)
all_queries=$(ls "$slice/query" | wc -l)
[ -n "$queries" ] || queries=$all_queries
logged=$(wc -l < "$out/poses.txt.jsonl")  # every query localize took, posed or not
index_s=$(awk -v a="$(seconds index_densevlad)" -v b="$(seconds index_proca)" 'BEGIN { print a + b }')

awk -v S="$slices" -v Q="$queries" -v map="$(seconds map)" -v idx="$index_s" -v loc="$(seconds localize)" \
    -v nloc="$logged" -v ev="$(seconds eval)" -v mmap="$(peak_mb map)" -v mindex="$(peak_mb index_densevlad)" \
    -v mloc="$(peak_mb localize)" -v workers="${workers[*]}" '
function ceil(x) { return x == int(x) ? x : int(x) + 1 }
function hm(s,  m) { m = int(s / 60 + 0.5); return sprintf("%d h %02d min", int(m / 60), m % 60) }
BEGIN {
  per_query = loc / nloc
  printf "Per slice: map %.0f s, indexes %.0f s, localization %.2f s per query x %d queries = %.0f s\n",
         map, idx, per_query, Q, per_query * Q
  printf "Peak memory per task: map %d MB, index %d MB, localize %d MB\n\n", mmap, mindex, mloc
  print "| workers | maps: ceil(" S " / W) x map | indexes: ceil(" S " / W) x index | localization: " S " x " Q \
        " x t_query / W | eval | wall time | memory per worker |"
  print "|---|---|---|---|---|---|---|"
  n = split(workers, w, " ")
  for (i = 1; i <= n; ++i) {
    W = w[i]; r = ceil(S / W)
    m = r * map; x = r * idx; l = S * Q * per_query / W
    mem = mmap; if (mindex > mem) mem = mindex; if (mloc > mem) mem = mloc
    printf "| %d | %d x %.0f s = %s | %d x %.0f s = %s | %.0f s = %s | %.0f s | **%s** | %d MB |\n",
           W, r, map, hm(m), r, idx, hm(x), l, hm(l), ev, hm(m + x + l + ev), mem
  }
}'
