#!/usr/bin/env bash
# The retrieval index at N entries (default 1,000,000 clustered 256-float
# descriptors): every PlaceIndex type in a process of its own, then IVF-PQ
# with FAISS's on-disk inverted lists, built and then searched
# memory-mapped. One JSON line per run in OUT (default index-scale.jsonl).
#   scripts/bench-index-scale.sh [BUILD_DIR] [N] [OUT]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
n="${2:-1000000}"
out="${3:-index-scale.jsonl}"
cmake --build "$build" -j2 --target proca_index_scale > /dev/null
tool="$build/bench/proca_index_scale"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
: > "$out"
for type in flat flat16 hnsw ivfpq; do
  echo "index-scale: $type, $n entries" >&2
  "$tool" "$n" "$type" | tee -a "$out"
done
echo "index-scale: IVF-PQ on disk, $n entries" >&2
"$tool" "$n" ondisk-build "$work/ondisk" | tee -a "$out"
# A fresh process: the lists are paged in from the file, not left in memory.
"$tool" "$n" ondisk-search "$work/ondisk" | tee -a "$out"
