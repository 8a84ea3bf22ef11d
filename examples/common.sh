# Shared by the examples: where proca is, where the work goes, and a helper
# that prints each command before running it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PROCA="${PROCA:-${BUILD_DIR:-$root/build}/pipeline/proca}"
if [[ ! -x "$PROCA" ]]; then
  echo "examples: no proca at $PROCA; build first (cmake -S . -B build && cmake --build build -j2 --target proca)" >&2
  exit 1
fi
WORK="${WORK:-$(mktemp -d -t proca-example.XXXXXX)}"
mkdir -p "$WORK"
echo "examples: working in $WORK"
run() {
  echo "+ proca $*"
  "$PROCA" "$@"
}
# The tiny benchmark, rendered once and shared by the examples.
synth_tiny() {
  [[ -f "$WORK/data/synth-manifest.json" ]] && grep -q '"complete": true' "$WORK/data/synth-manifest.json" && return
  run synth --preset tiny --seed 1 --out "$WORK/data"
}
