#!/usr/bin/env bash
# Rule 3 of docs/formats.md, enumerated on the tiny preset: every command
# that writes files is run
#  - under a full disk (`ulimit -f` at three sizes, SIGXFSZ ignored so that
#    writes fail as on a full disk): it either succeeds with the outputs an
#    unlimited run writes, or fails leaving none of them and no temporary
#    (localize keeps its query log and the COLMAP peer its work folder:
#    they are what a re-run resumes from);
#  - with a dangling symlink planted at each name it writes (OUT, OUT.lock,
#    OUT.jsonl, ...): nothing is ever created at the symlink's target,
#    outside the output.
# The commands whose output is a folder are enumerated by
# output_rules_folders_test.sh.
#   output_rules_test.sh PROCA WORK_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/script_test_setup.sh" "$@"

run synth --preset tiny --reference-frames 8 --train-frames 2 --out d
run map --dataset d --slice 3 --out m
q=(--dataset d --slice 3 --retrieval oracle --query-stride 3)
run localize --map m "${q[@]}" --out p.txt
for i in 0 1; do run localize --map m "${q[@]}" --shard "$i/2" --out "part$i.txt"; done
run train --data d/training --variant full --iters 2 --checkpoint-every 2 --grid-every 0 --out tr
run index --map m --retrieval tiny --out idx

# The commands, each writing under out/ (ARGS with @OUT@ for its output).
commands=(
  "localize --map m ${q[*]} --out @OUT@ --report @OUT@.report.json"
  "merge part0.txt part1.txt --out @OUT@"
  "eval --poses p.txt --dataset d --slices 3 --query-stride 3 --out @OUT@"
  "export --map m --poses p.txt --dataset d --slice 3 --format list --out @OUT@"
  "index --map m --retrieval tiny --out @OUT@"
  "recall --dataset d --slice 3 --retrieval tiny --report @OUT@"
  "map --stats m --export-ply @OUT@"
  "translate --model tr --data d/training --pairs 4 --sheet-rows 2 --sheet @OUT@ --report @OUT@.json"
  "baseline colmap --map m --dataset d --slice 3 --query-stride 3 --visual-words 256 --retrieved-images 4 --out @OUT@ --report @OUT@.json"
  "pairs --map m --index idx --dataset d --slice 3 --top-k 3 --descriptors @OUT@.h5 --out @OUT@"
)
# The names each writes beside @OUT@ (for the planted symlinks).
beside=(
  ".jsonl .jsonl.settings.json .poses.csv .report.json .lock"
  ".jsonl .jsonl.settings.json .poses.csv .lock"
  ".md .csv .json .lock"
  ".partial .lock"
  ".partial .lock"
  ".lock"
  ".lock"
  ".json"
  ".json .colmap"
  ".h5 .lock"
)

# Files under a folder, one per line, sorted (the folder itself excluded).
listing() { (cd "$1" && find . -mindepth 1 | sort); }

checked=0
for k in "${!commands[@]}"; do
  spec="${commands[$k]}"
  # The unlimited run: what a whole output is.
  rm -rf whole && mkdir whole
  eval "set -- ${spec//@OUT@/whole/out}"
  "$proca" --log-level warn "$@" > /dev/null 2>> log.txt || fail "unlimited: $spec"
  expected="$(listing whole)"
  for blocks in 1 8 64; do
    rm -rf out && mkdir out
    eval "set -- ${spec//@OUT@/out/out}"
    status=0
    (trap '' XFSZ; ulimit -f "$blocks"; exec "$proca" --log-level off "$@") > /dev/null 2>&1 || status=$?
    got="$(listing out)"
    if [ "$status" -eq 0 ]; then
      [ "$got" = "$expected" ] || fail "$spec (ulimit -f $blocks): succeeded with other files: $got"
    else
      # Nothing of the output, no temporaries; localize's resume journal and
      # the COLMAP peer's work folder may stay.
      left="$(echo "$got" | grep -v -x -E '\./out\.jsonl(\.settings\.json)?|\./out\.colmap(/.*)?' || true)"
      [ -z "$left" ] || fail "$spec (ulimit -f $blocks): failed with exit $status and left: $left"
    fi
    checked=$((checked + 1))
  done
  # A dangling symlink at each name the command writes.
  for suffix in "" ${beside[$k]}; do
    rm -rf out outside && mkdir out outside
    ln -s "$work/outside/target$suffix" "out/out$suffix"
    eval "set -- ${spec//@OUT@/out/out}"
    "$proca" --log-level off "$@" > /dev/null 2>&1 || true
    [ ! -e "outside/target$suffix" ] || fail "$spec: wrote through a symlink at out$suffix to its target"
    checked=$((checked + 1))
  done
done
# merge onto a folder: refused, and none of its other files appear beside it.
rm -rf out && mkdir -p out/folder
if "$proca" --log-level off merge part0.txt part1.txt --out out/folder > /dev/null 2>&1; then fail "merge onto a folder"; fi
[ "$(listing out)" = "./folder" ] || fail "merge onto a folder left: $(listing out)"
checked=$((checked + 1))
echo "output rules: $checked cases held"
