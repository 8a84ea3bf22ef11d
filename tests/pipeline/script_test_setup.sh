# Sourced by this folder's shell tests with their arguments, PROCA (the
# executable) and WORK_DIR (emptied, then made the current folder).
proca="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cd "$work"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# run ARGS...: `proca ARGS`, its messages appended to log.txt; a failure
# fails the test with the last of them.
run() { "$proca" --log-level warn "$@" > /dev/null 2>> log.txt || fail "$*: $(tail -3 log.txt)"; }
