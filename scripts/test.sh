#!/usr/bin/env bash
# Installs what is missing, builds Relume twice (optimised with gcc, and with clang's
# AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer) and runs every test in both (two
# slow comparisons with Cycles in the optimised build only), then
# every fuzz target for a bounded time (scripts/fuzz.sh). Used verbatim by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)

# run_suite DIR [cmake options...]; ctest's own extra arguments in CTEST_ARGS.
run_suite() {
  local dir=$1; shift
  cmake -S . -B "$dir" -G Ninja "$@" > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
  ninja -C "$dir" -j "$jobs"
  # No display: GL tests run headless through EGL; window tests start their own Xvfb.
  (cd "$dir" && env -u DISPLAY -u WAYLAND_DISPLAY \
      ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
      LSAN_OPTIONS=suppressions="$PWD/../tests/lsan.supp":print_suppressions=0 \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --output-on-failure -j "$jobs" --timeout 600 ${CTEST_ARGS:-})
}

mkdir -p build
echo "== optimised build and tests =="
# -g1: line tables and functions for backtraces, without the full debug info that made linking
# the test executables a large part of CI's time.
run_suite build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
echo "== sanitizer build and tests (ASan + UBSan), at ${SECONDS} s =="
# -O1, as ASan's own documentation advises: its tests ran in 5.4 minutes instead of 8.7 at -O0,
# for 1.3 minutes more compiling; assertions stay on (Debug, no NDEBUG). The two sphere tests
# against Cycles (AugmentBlender) run in the optimised build only: under the sanitizers they took
# 85 s of CI's 30 minutes, mostly the radiometry estimate, while their render passes run there
# in AugmentRendererTest, CliRender and the armchair's test against Cycles.
CTEST_ARGS="-E ^AugmentBlender\.(ADiffuseSphere|TheSphereInTheModelledRoom)" run_suite build-asan -DCMAKE_BUILD_TYPE=Debug -DRELUME_SANITIZE=ON -DRELUME_BUILD_BENCH=OFF \
  -DRELUME_BUILD_TOOLS=OFF -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1
echo "== fuzzing: every reader for a bounded time (scripts/fuzz.sh), at ${SECONDS} s =="
# 8 s a target keeps CI under its 30 minutes on 2 cores; the regressions replay in both suites,
# and longer runs are RELUME_FUZZ_SECONDS=300 bash scripts/test.sh (or scripts/fuzz.sh alone).
bash scripts/fuzz.sh --seconds "${RELUME_FUZZ_SECONDS:-8}" --build build-asan
echo "all tests passed in both builds (${SECONDS} s in all)"
