#!/usr/bin/env bash
# Kill tests: `proca train`, `map`, `index` and `localize` on the tiny
# preset are killed with SIGKILL at a pseudo-random point of their run (a
# share of an uninterrupted run's time, the same points on every run of
# the test), then run again to the end. The result must equal the
# uninterrupted run's, byte for byte, and no process a killed command
# started (COLMAP) may outlive it.
#   kill_resume_test.sh PROCA WORK_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/script_test_setup.sh" "$@"
RANDOM=${KILL_SEED:-30}  # the kill points: pseudo-random, the same on every run
now_ms() { date +%s%3N; }

# timed NAME CMD...: runs CMD to the end; its milliseconds in ms_NAME.
timed() {
  local name="$1" start
  shift
  start=$(now_ms)
  "$@" > "$name.out" 2>&1 || { cat "$name.out" >&2; fail "$name: $*"; }
  eval "ms_$name=$(($(now_ms) - start))"
}

# killed NAME MS CMD...: starts CMD, kills it with SIGKILL after a random
# 10-90 % of MS milliseconds, and checks that every child it had is gone
# within two seconds (children die with their parent).
killed() {
  local name="$1" ms="$2" share pid children left=""
  shift 2
  share=$((10 + RANDOM % 81))
  "$@" > "$name.killed.out" 2>&1 &
  pid=$!
  local deadline=$(($(now_ms) + ms * share / 100))
  children=""
  while [ "$(now_ms)" -lt "$deadline" ] && kill -0 "$pid" 2> /dev/null; do
    children="$children $( (pgrep -P "$pid" || true) | tr '\n' ' ')"
    sleep 0.05
  done
  children="$children $( (pgrep -P "$pid" || true) | tr '\n' ' ')"
  kill -9 "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  sleep 2
  for c in $children; do
    if kill -0 "$c" 2> /dev/null; then left="$left $c"; fi
  done
  if [ -n "$left" ]; then
    ps -o pid,cmd -p $left >&2 || true
    kill -9 $left 2> /dev/null || true
    fail "$name: processes outlived the killed proca:$left"
  fi
  echo "$name: killed at $share % of ${ms} ms ($(echo $children | tr ' ' '\n' | sort -u | grep -c . || true) child processes seen, none left)"
}

same() {
  cmp "$1" "$2" > /dev/null || fail "$1 and $2 differ after the interrupted run was resumed"
}
# The loss log without its wall-clock field.
losses() { sed -E 's/,?"seconds":[0-9.e+-]+//' "$1"; }

"$proca" synth --preset tiny --seed 3 --out data > synth.out 2>&1 || { cat synth.out >&2; fail synth; }
slice=$(ls -d data/slice* | head -1 | sed 's/.*slice//')

# COLMAP's matching and triangulation do not repeat exactly, even on one
# thread (two uninterrupted runs differ by a few points), so a map is
# compared by what it registered and by its points within 3 %.
field() { grep -o "\"$2\": [0-9.e+-]*" "$1" | head -1 | sed 's/.*: //'; }
map_args=(map --dataset data --slice "$slice" --threads 2)
timed map "$proca" "${map_args[@]}" --out map-a
killed map "$ms_map" "$proca" "${map_args[@]}" --out map-b
"$proca" "${map_args[@]}" --out map-b > map.resumed.out 2>&1 || { cat map.resumed.out >&2; fail "map re-run"; }
for f in images registered_images input_images; do
  [ "$(field map-a/report.json $f)" = "$(field map-b/report.json $f)" ] || fail "map: $f differ after the resumed run"
done
[ "$(grep -A3 images_without_points map-a/report.json | tr -d ' \n' | sed 's/\].*//')" = \
  "$(grep -A3 images_without_points map-b/report.json | tr -d ' \n' | sed 's/\].*//')" ] ||
  fail "map: other images without points after the resumed run"
pa=$(field map-a/report.json points)
pb=$(field map-b/report.json points)
[ $((pb * 100)) -ge $((pa * 97)) ] && [ $((pb * 100)) -le $((pa * 103)) ] || fail "map: $pb points after the resumed run, $pa without the kill"

index_args=(index --map map-a --retrieval densevlad)
timed index "$proca" "${index_args[@]}" --out index-a
killed index "$ms_index" "$proca" "${index_args[@]}" --out index-b
"$proca" "${index_args[@]}" --out index-b > index.resumed.out 2>&1 || { cat index.resumed.out >&2; fail "index re-run"; }
same index-a/descriptors.f32 index-b/descriptors.f32
diff -r index-a/descriptor index-b/descriptor > /dev/null || fail "index descriptors differ"

loc_args=(localize --map map-a --dataset data --slice "$slice" --retrieval index --index index-a --threads 2)
timed localize "$proca" "${loc_args[@]}" --out loc-a.txt
killed localize "$ms_localize" "$proca" "${loc_args[@]}" --out loc-b.txt
"$proca" "${loc_args[@]}" --out loc-b.txt > localize.resumed.out 2>&1 || { cat localize.resumed.out >&2; fail "localize re-run"; }
same loc-a.txt loc-b.txt

train_args=(train --data data/training --iters 30 --checkpoint-every 5 --grid-every 0 --threads 2 --seed 1)
timed train "$proca" "${train_args[@]}" --out train-a
killed train "$ms_train" "$proca" "${train_args[@]}" --out train-b
resume=()
if ls train-b/checkpoints/iter-*.pt > /dev/null 2>&1; then resume=(--resume); fi
"$proca" "${train_args[@]}" "${resume[@]}" --out train-b > train.resumed.out 2>&1 || { cat train.resumed.out >&2; fail "train re-run"; }
[ "$(losses train-a/losses.jsonl)" = "$(losses train-b/losses.jsonl)" ] || fail "train: the loss logs differ"
# The checkpoint files themselves differ between processes (libtorch keys
# Adam's state by addresses), so the weights are compared through what
# they compute: the place codes of the map's images, bit for bit.
for run in a b; do
  "$proca" index --map map-a --retrieval proca --model train-$run --out codes-$run > codes-$run.out 2>&1 ||
    { cat codes-$run.out >&2; fail "index of train-$run"; }
done
same codes-a/descriptors.f32 codes-b/descriptors.f32

echo "kill tests passed: map ${ms_map} ms, index ${ms_index} ms, localize ${ms_localize} ms, train ${ms_train} ms uninterrupted"
