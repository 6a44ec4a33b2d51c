#!/usr/bin/env bash
# Installs missing dependencies, builds, and runs the whole test suite. Exits non-zero on failure.
#   scripts/test.sh             Release build in build/ (HCPP_BUILD_DIR), ctest
#   scripts/test.sh --sanitize  clang AddressSanitizer + UndefinedBehaviorSanitizer build in
#                               build-asan/ (HCPP_ASAN_BUILD_DIR), the same ctest suite, and a
#                               check that no sanitizer report was written by any process
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    *) echo "usage: scripts/test.sh [--sanitize]" >&2; exit 1 ;;
  esac
done
start=$(date +%s)
if [ "$sanitize" -eq 1 ]; then
  bash "$root/scripts/install-deps.sh" --sanitizers
else
  bash "$root/scripts/install-deps.sh"
fi
jobs="${HCPP_JOBS:-$(nproc)}"

if [ "$sanitize" -eq 0 ]; then
  bash "$root/scripts/build.sh"
  build_dir="${HCPP_BUILD_DIR:-$root/build}"
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
  echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
  exit 0
fi

build_dir="${HCPP_ASAN_BUILD_DIR:-$root/build-asan}"
# shellcheck source=scripts/sanitizer-env.sh
rm -rf "$build_dir/sanitizer-logs"
source "$root/scripts/sanitizer-env.sh" "$build_dir/sanitizer-logs"
# The environment is set before the build too: gtest_discover_tests runs each test executable
# at build time, and leak checking applies to it as well.
# -O1: the usual optimisation for ASan (readable stacks, much faster to compile than -O3).
HCPP_BUILD_DIR="$build_dir" bash "$root/scripts/build.sh" \
  -DCMAKE_CXX_COMPILER=clang++ -DHCPP_SANITIZE=ON \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG" || {
  hcpp_check_sanitizer_logs
  exit 1
}
built=$(date +%s)
# The tests' scratch folders are named after the test (/tmp/hcpp_SUITE_TEST), so a normal suite
# running beside this one would delete them under it; a temp dir of its own keeps them apart.
export TMPDIR="$build_dir/tmp" TEST_TMPDIR="$build_dir/tmp"
rm -rf "$TMPDIR" && mkdir -p "$TMPDIR"
echo "test.sh: sanitized build done in $(( built - start )) s"
hcpp_check_sanitizer_logs
# One test is left out of the sanitized run: Training.TinyMapLearnsACompleteRouteRandomDoesNot
# trains D3QN for 20 000 steps to check that it *learns* (about 16 s idle in Release, 173 s under
# ASan), time spent in libtorch, which is not instrumented. The same trainer, replay buffer and
# environment code runs sanitized in the other Training.* and LearnedConformance tests (shorter
# trainings), so leaving it out loses little instrumented code, and it still runs in the normal
# suite. docs/benchmarks.md ("Sanitizers") has the timings.
sanitize_exclude='^Training\.TinyMapLearnsACompleteRouteRandomDoesNot$'
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E "$sanitize_exclude" || {
  hcpp_check_sanitizer_logs
  exit 1
}
hcpp_check_sanitizer_logs
echo "test.sh: sanitized suite passed in $(( $(date +%s) - built )) s" \
  "(build included: $(( $(date +%s) - start )) s)"
