#!/usr/bin/env bash
# The Python module's tests (test_proca.py, pytest) on a tiny world made
# here: slice 3's map, a thumbnail index of it, and `proca localize`'s
# submission of the slice with that index, which examples/localize.py must
# reproduce byte for byte.
#   python_test.sh PROCA WORK_DIR PYTHON MODULE_DIR SOURCE_DIR
set -euo pipefail
python="$3"
module_dir="$(cd "$4" && pwd)"
source_dir="$(cd "$5" && pwd)"
source "$source_dir/tests/pipeline/script_test_setup.sh" "$1" "$2"

run synth --preset tiny --train-frames 2 --out d
run map --dataset d --slice 3 --out m
run index --map m --retrieval tiny --out idx
run localize --map m --dataset d --slice 3 --retrieval index --index idx --out cli.txt

# No __pycache__ beside the test in the source tree.
PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$module_dir" PROCA_TEST_WORLD="$work" PROCA_SOURCE_DIR="$source_dir" \
  "$python" -m pytest -q -p no:cacheprovider --basetemp "$work/pytest" "$source_dir/tests/python/test_proca.py"
