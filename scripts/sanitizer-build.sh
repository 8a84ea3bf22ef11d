# Sourced by sanitize.sh and fuzz.sh: one Clang build with ASan + UBSan and
# libFuzzer's coverage instrumentation serves both.

# Suites left to the Release run: they build whole maps with COLMAP, run
# the demo, or bundle-adjust whole synthetic traversals with Ceres (the
# GPS adjustment: one of its tests takes 540 s instrumented), and take many
# times longer under the sanitizers.
PROCA_SANITIZE_EXCLUDE='^(DemoTest|CliTest|PlaceCodeTest|mapping_builder_tests|kill_resume|slurm_local_cluster|GpsAdjustment|MapperDrift/GpsAdjustment)'

configure_sanitizer_build() {
  local root="$1" build="$2"
  shift 2
  bash "$root/scripts/install-deps.sh" --sanitizers
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPROCA_SANITIZE=address,undefined -DPROCA_BUILD_FUZZ=ON -DPROCA_BUILD_BENCH=OFF "$@"
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
}
