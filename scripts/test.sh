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
# The tests' scratch folders are unique to each test process (tests/scratch_dir.h), so a normal
# suite beside this one cannot touch them; a temp dir of its own still keeps whatever a killed
# test leaves out of /tmp and in the build folder, where rm -rf above clears it.
export TMPDIR="$build_dir/tmp" TEST_TMPDIR="$build_dir/tmp"
rm -rf "$TMPDIR" && mkdir -p "$TMPDIR"
echo "test.sh: sanitized build done in $(( built - start )) s"
hcpp_check_sanitizer_logs
# Tests left out of the sanitized run, to keep CI under its 30 minutes on 2 cores
# (docs/benchmarks.md, "Sanitizers", has the timings). Each spends its time in libtorch, which is
# not instrumented, or kills processes with SIGKILL, which no sanitizer outlives to report, and
# the instrumented code it runs also runs sanitized in faster tests. All of them still run in the
# normal suite.
# - Training.TinyMapLearnsACompleteRouteRandomDoesNot: 20 000 D3QN steps to check that it
#   *learns* (173 s sanitized); the trainer, replay buffer and environment run sanitized in the
#   other Training.* and LearnedConformance tests.
# - SignalCli.InterruptedTrainingResumesToTheSameRun: three CLI trainings (181 s sanitized);
#   resuming is Training.ResumeContinuesCountersAndSchedules (in process, sanitized), the signal
#   handling SignalCli.InterruptedTaskmapWritesNothing.
# - SignalCli.InterruptedCompareTrainingGoesOnFromItsCheckpoint: four CLI trainings; resuming
#   is sanitized as above, the command's interrupt handling in
#   SignalCli.InterruptedRunTrainingExitsAsAnInterrupt.
# - SensitivityCli.VariantsAroundTheDefaultAndResume: nine trainings (164 s sanitized); the
#   command's code runs sanitized in BadInputConformance/*.*/sensitivity and
#   SensitivityCli.BadArguments.
# - Training.CheckpointsByTimeDoNotChangeTheTraining: two trainings in process (93 s sanitized)
#   that differ only in when a checkpoint is triggered; writing and reading checkpoints runs
#   sanitized in Training.ResumeContinuesCountersAndSchedules.
# - SignalCli.Killed*: SIGKILL tests of atomic writes; a killed child writes no sanitizer
#   report, and the writes themselves run sanitized in every test that writes a file.
excluded=(
  'Training\.TinyMapLearnsACompleteRouteRandomDoesNot'
  'SignalCli\.InterruptedTrainingResumesToTheSameRun'
  'SignalCli\.InterruptedCompareTrainingGoesOnFromItsCheckpoint'
  'SensitivityCli\.VariantsAroundTheDefaultAndResume'
  'Training\.CheckpointsByTimeDoNotChangeTheTraining'
  'SignalCli\.Killed.*'
)
sanitize_exclude="^($(IFS='|'; echo "${excluded[*]}"))\$"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E "$sanitize_exclude" || {
  hcpp_check_sanitizer_logs
  exit 1
}
hcpp_check_sanitizer_logs
echo "test.sh: sanitized suite passed in $(( $(date +%s) - built )) s" \
  "(build included: $(( $(date +%s) - start )) s)"
