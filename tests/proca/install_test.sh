#!/usr/bin/env bash
# proca as a library outside this tree: `cmake --install` into a prefix,
# then examples/ configured on its own against it (find_package(proca),
# proca::proca), built, and run on the tiny preset. The example's pose of
# the slice's seventh query (one the thumbnail index retrieves well: about
# 330 inliers) must equal the one `proca localize` writes for it with the same
# settings, to the last bit.
# The Python module, installed too, must import from the prefix and
# localize that query to the same pose.
#   install_test.sh PROCA WORK_DIR BUILD_DIR SOURCE_DIR [PYTHON]
set -euo pipefail
build="$(cd "$3" && pwd)"
source_dir="$(cd "$4" && pwd)"
source "$(dirname "${BASH_SOURCE[0]}")/../pipeline/script_test_setup.sh" "$1" "$2"

run synth --preset tiny --train-frames 2 --out d
run map --dataset d --slice 3 --out m
run index --map m --retrieval tiny --out idx
run localize --map m --dataset d --slice 3 --retrieval index --index idx --limit 7 --out p.txt

cmake --install "$build" --prefix "$work/prefix" > install.log 2>&1 || fail "cmake --install: $(tail -3 install.log)"
for f in include/proca/proca/proca.h lib/cmake/proca/proca-config.cmake bin/proca; do
  [ -e "prefix/$f" ] || fail "the install has no $f"
done
ls prefix/lib/libproca.so* > /dev/null 2>&1 || fail "the install has no libproca.so"
cmake -S "$source_dir/examples" -B ext -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" \
  > ext.log 2>&1 || fail "configuring examples/ against the install: $(tail -5 ext.log)"
cmake --build ext -j2 >> ext.log 2>&1 || fail "building examples/ against the install: $(tail -5 ext.log)"

ext/localize_one m idx d 3 6 > one.txt 2> one.err || fail "localize_one: $(cat one.err)"
python3 - one.txt p.txt <<'PY' || fail "the example's pose is not proca localize's"
import sys
one = open(sys.argv[1]).read().split("\n")
line = next(l for l in one if l.startswith("world to camera:")).split()
example = [float(v) for v in line[4:8] + line[9:12]]
name = one[0].split(":")[0]
cli = next([float(v) for v in l.split()[1:]] for l in open(sys.argv[2]) if l.split()[0] == name)
print("example:", one[0], example)
print("proca localize:", name, cli)
sys.exit(0 if one[0].startswith(name + ": refined") and example == cli else 1)
PY
grep -q '^error: ' one.txt || fail "no error against the ground truth printed"
cat one.txt

if [ -n "${5:-}" ]; then
  module=$(ls prefix/lib/python3*/dist-packages/proca*.so 2> /dev/null | head -1)
  [ -n "$module" ] || fail "the install has no Python module under lib/python3*/dist-packages"
  # Into a file first: `ldd | grep -q` fails under pipefail when grep's early
  # exit kills ldd with SIGPIPE.
  ldd "$module" > ldd.txt
  grep -q "$work/prefix/lib/.*libproca" ldd.txt || fail "the installed module does not load the install's libproca.so"
  PYTHONPATH="$(dirname "$module")" "$5" - "$work/prefix" p.txt <<'PY' || fail "the installed module's pose is not proca localize's"
import sys
import proca
assert proca.__file__.startswith(sys.argv[1]), proca.__file__  # the install's, not the build tree's
queries = proca.queries_from_cmu_slice("d", 3)
localizer = proca.Localizer(proca.ReferenceMap.load("m"), proca.Retriever.load("idx"))
r = localizer.localize(queries[6])
cli = next([float(v) for v in l.split()[1:]] for l in open(sys.argv[2]) if l.split()[0] == queries[6].name)
print("installed module:", proca.__file__, r.status, list(r.pose.qvec) + list(r.pose.tvec))
sys.exit(0 if r.status == "refined" and list(r.pose.qvec) + list(r.pose.tvec) == cli else 1)
PY
fi
