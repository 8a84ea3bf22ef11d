#!/usr/bin/env bash
# Rule 3 of docs/formats.md for the commands whose output is a folder they
# resume (synth, map, train, figures, demo), on the tiny preset:
#  - under a full disk (`ulimit -f` at three sizes, SIGXFSZ ignored so that
#    writes fail as on a full disk) a run either succeeds with the files an
#    unlimited run writes, or fails leaving no temporary and no lock; run
#    again without the limit it then ends with what an unlimited run gives
#    (files named the same, and the same content where the command repeats
#    exactly);
#  - with a dangling symlink planted as the folder, and at every name the
#    command writes inside it, nothing is created at a symlink's target.
# The file-output commands are enumerated by output_rules_test.sh.
#   output_rules_folders_test.sh PROCA WORK_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/script_test_setup.sh" "$@"

run synth --preset tiny --reference-frames 8 --train-frames 2 --out d
run train --data d/training --variant full --iters 2 --checkpoint-every 1 --grid-every 1 --out tr

# Each command writes the folder @OUT@; resume[k] (FLAG GLOB) is added to
# a run after a failed one when GLOB matches in the folder (train continues
# from a checkpoint only when asked to).
commands=(
  "synth --preset tiny --reference-frames 8 --train-frames 2 --out @OUT@"
  "map --dataset d --slice 3 --out @OUT@"
  "train --data d/training --variant full --iters 2 --checkpoint-every 1 --grid-every 1 --out @OUT@"
  "figures --dataset d --slice 3 --model tr --places 4 --out @OUT@"
)
resume=("" "" "--resume checkpoints/iter-*.pt" "")

# Files under a folder, one per line, sorted; COLMAP's own work files
# (its database journal, its logs) are not proca's outputs.
listing() { (cd "$1" && find . -mindepth 1 -type f | grep -v -E '^\./colmap/|^\./logs/' | sort); }
# What must never be left: proca's temporaries and locks.
leftovers() { (cd "$1" && find . \( -name '*.tmp.*' -o -name '*.partial*' -o -name '*.lock' \) | sort); }
# Files that are the same after any run of the command (not timings, not
# COLMAP's triangulation, which does not repeat exactly).
comparable() {
  case "$1" in
    synth*) (cd "$2" && find . -type f \( -name '*.jpg' -o -name '*.png' -o -name '*.txt' \) | sort) ;;
    figures*) echo ./similarity.png ;;
    *) ;;
  esac
}

checked=0
for k in "${!commands[@]}"; do
  spec="${commands[$k]}"
  rm -rf whole
  eval "set -- ${spec//@OUT@/whole}"
  "$proca" --log-level warn "$@" > /dev/null 2>> log.txt || fail "unlimited: $spec"
  expected="$(listing whole)"
  for blocks in 1 16 256; do
    rm -rf out
    eval "set -- ${spec//@OUT@/out}"
    status=0
    (trap '' XFSZ; ulimit -f "$blocks"; exec "$proca" --log-level off "$@") > /dev/null 2>&1 || status=$?
    if [ "$status" -eq 0 ]; then
      [ "$(listing out)" = "$expected" ] || fail "$spec (ulimit -f $blocks): succeeded with other files: $(listing out)"
    else
      if [ -e out ]; then
        left="$(leftovers out)"
        [ -z "$left" ] || fail "$spec (ulimit -f $blocks): failed with exit $status and left: $left"
      fi
      extra=()
      if [ -n "${resume[$k]}" ] && compgen -G "out/${resume[$k]#* }" > /dev/null; then extra=("${resume[$k]%% *}"); fi
      "$proca" --log-level warn "$@" "${extra[@]}" > /dev/null 2>> log.txt ||
        fail "$spec: the run after a failed one (ulimit -f $blocks) failed: $(tail -3 log.txt)"
      [ "$(listing out)" = "$expected" ] ||
        fail "$spec: the run after a failed one (ulimit -f $blocks) has other files: $(diff <(echo "$expected") <(listing out) | head -5)"
      for f in $(comparable "$spec" whole); do
        cmp -s "whole/$f" "out/$f" || fail "$spec: $f differs after a failed run (ulimit -f $blocks) was resumed"
      done
    fi
    checked=$((checked + 1))
  done
  # A dangling symlink as the folder itself.
  rm -rf out outside && mkdir outside
  ln -s "$work/outside/target" out
  eval "set -- ${spec//@OUT@/out}"
  "$proca" --log-level off "$@" > /dev/null 2>&1 || true
  [ ! -e outside/target ] || fail "$spec: wrote through a symlink planted as its folder"
  checked=$((checked + 1))
  # A dangling symlink at every name an unlimited run writes, the folders
  # real: a resumed run must not write through any of them.
  rm -rf out outside && mkdir outside
  n=0
  while IFS= read -r f; do
    mkdir -p "out/$(dirname "$f")"
    ln -s "$work/outside/target$n" "out/$f"
    n=$((n + 1))
  done < <(cd whole && find . -type f | sed 's|^\./||')
  "$proca" --log-level off "$@" ${resume[$k]%% *} > /dev/null 2>&1 || true
  [ -z "$(ls outside)" ] || fail "$spec: wrote through symlinks planted in its folder: $(ls outside | head -3)"
  checked=$((checked + 1))
done

# The demo nests those commands; under the limits it fails in a stage, and
# leaves neither a temporary nor a lock in any stage's folder. (Its resume
# is the demo test's.)
for blocks in 1 64 4096; do
  rm -rf demo
  status=0
  (trap '' XFSZ; ulimit -f "$blocks"; exec "$proca" --log-level off demo --preset tiny --iters 2 \
    --colmap-slice none --out demo) > /dev/null 2>&1 || status=$?
  [ "$status" -ne 0 ] || fail "demo (ulimit -f $blocks): succeeded"
  left="$(leftovers demo)"
  [ -z "$left" ] || fail "demo (ulimit -f $blocks): failed with exit $status and left: $left"
  checked=$((checked + 1))
done
rm -rf demo outside && mkdir outside && ln -s "$work/outside/target" demo
"$proca" --log-level off demo --preset tiny --iters 2 --colmap-slice none --out demo > /dev/null 2>&1 || true
[ ! -e outside/target ] || fail "demo: wrote through a symlink planted as its folder"
checked=$((checked + 1))
echo "output rules (folders): $checked cases held"
