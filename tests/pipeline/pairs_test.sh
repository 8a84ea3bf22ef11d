#!/usr/bin/env bash
# hloc's retrieval files in and out, on the tiny preset: `proca pairs`
# writes a tiny index's top 5 per query as hloc's pairs file and every
# code as hloc's HDF5 global descriptors (hloc's `query/`, `db/` names);
# h5py reads the HDF5 back, and hloc's own rule (inner products of the
# descriptors, best first) must give the same pairs. `proca localize
# --retrieval pairs` on that file must write the submission `--retrieval
# index --top-k 5` writes, byte for byte. A malformed line is refused
# with its file and line.
#   pairs_test.sh PROCA WORK_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/script_test_setup.sh" "$@"

run synth --preset tiny --reference-frames 8 --train-frames 2 --out d
run map --dataset d --slice 3 --out m
run index --map m --retrieval tiny --out idx
run pairs --map m --index idx --dataset d --slice 3 --top-k 5 --query-prefix query/ --reference-prefix db/ \
  --descriptors g.h5 --out pairs.txt

queries="$(grep -c . d/slice3/test-images-slice3.txt || true)"
[ "$queries" -gt 0 ] || fail "no query list in the tiny dataset"
[ "$(wc -l < pairs.txt)" -eq $((queries * 5)) ] || fail "$(wc -l < pairs.txt) pairs for $queries queries, not 5 each"

# Debian's Python, where python3-h5py is installed (a python3 earlier on
# PATH, such as pyenv's, does not see Debian's packages).
python=/usr/bin/python3
[ -x "$python" ] || python=python3
"$python" - g.h5 pairs.txt <<'PY' || fail "the HDF5 descriptors do not give the pairs"
import sys
import h5py
import numpy as np
names = []
with h5py.File(sys.argv[1], "r") as f:
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Group) and "global_descriptor" in obj else None)
    codes = {n: np.asarray(f[n]["global_descriptor"]) for n in names}
q = sorted(n for n in names if n.startswith("query/"))
db = sorted(n for n in names if n.startswith("db/"))
assert q and db, (len(q), len(db))
for n, c in codes.items():
    assert c.dtype == np.float32 and c.ndim == 1, (n, c.dtype, c.shape)
    assert abs(np.linalg.norm(c) - 1) < 1e-4, (n, np.linalg.norm(c))
listed = {}
for line in open(sys.argv[2]):
    a, b = line.split()
    listed.setdefault(a, []).append(b)
assert sorted(listed) == q, "pairs for other queries than the HDF5's"
D = np.stack([codes[n] for n in db])
for name, refs in listed.items():
    scores = D @ codes[name]
    best = [db[i] for i in np.argsort(-scores, kind="stable")[:5]]
    # Equal scores may come in either order; the scores must agree.
    assert np.allclose(sorted(scores[[db.index(r) for r in refs]], reverse=True), scores[[db.index(b) for b in best]], atol=1e-6), (name, refs, best)
print(f"h5py: {len(q)} query and {len(db)} reference descriptors, the pairs their top 5")
PY

run localize --map m --dataset d --slice 3 --retrieval pairs --pairs pairs.txt --out from-pairs.txt
run localize --map m --dataset d --slice 3 --retrieval index --index idx --top-k 5 --out from-index.txt
cmp -s from-pairs.txt from-index.txt || fail "--retrieval pairs wrote another submission than --retrieval index"

printf 'query/a.jpg db/b.jpg extra\n' > bad.txt
if "$proca" localize --map m --dataset d --slice 3 --retrieval pairs --pairs bad.txt --out bad-poses.txt 2> err.txt; then
  fail "a malformed pairs file was accepted"
fi
grep -q 'bad.txt:1:' err.txt || fail "the error does not name bad.txt:1: $(cat err.txt)"
[ ! -e bad-poses.txt ] || fail "a refused run wrote its output"
# Two outputs in one place: refused before anything is written.
if "$proca" pairs --map m --index idx --dataset d --slice 3 --descriptors same.txt --out same.txt 2> err.txt; then
  fail "--descriptors and --out naming one file was accepted"
fi
grep -q -- '--descriptors and --out name the same file\|--out and --descriptors name the same file' err.txt ||
  fail "the refusal does not name both options: $(cat err.txt)"
[ ! -e same.txt ] || fail "a refused run wrote its output"
echo "pairs: $(wc -l < pairs.txt) pairs; localize from them equals localize from the index"
