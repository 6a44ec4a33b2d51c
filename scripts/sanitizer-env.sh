#!/usr/bin/env bash
# Sourced by scripts/test.sh --sanitize and scripts/fuzz.sh: the sanitizer run-time options, and
# hcpp_check_sanitizer_logs, which fails if any process wrote a report.
#   source scripts/sanitizer-env.sh [LOG_DIR]
# With LOG_DIR, reports go to LOG_DIR/<tool>.<pid> rather than stderr: the CLI tests run the hcpp binary as a
# child and read its stderr themselves, so a report there could be swallowed by a test that
# expects a failure; a file cannot. exitcode=86 keeps a sanitizer abort apart from hcpp's own exit
# codes (0-4, 130). Without LOG_DIR (scripts/fuzz.sh) reports go to stderr, where libFuzzer
# expects them.
HCPP_SANITIZER_LOG_DIR="${1:-}"
asan_log="" ubsan_log=""
if [ -n "$HCPP_SANITIZER_LOG_DIR" ]; then
  mkdir -p "$HCPP_SANITIZER_LOG_DIR"
  asan_log=":log_path=$HCPP_SANITIZER_LOG_DIR/asan"
  ubsan_log=":log_path=$HCPP_SANITIZER_LOG_DIR/ubsan"
fi
sanitizer_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/sanitizers"
export ASAN_OPTIONS="halt_on_error=1:exitcode=86:detect_leaks=1:strict_string_checks=1\
:check_initialization_order=1:suppressions=$sanitizer_dir/asan.supp$asan_log"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=86\
:suppressions=$sanitizer_dir/ubsan.supp$ubsan_log"
export LSAN_OPTIONS="suppressions=$sanitizer_dir/lsan.supp:print_suppressions=0"

hcpp_check_sanitizer_logs() {
  local reports
  reports=$(find "$HCPP_SANITIZER_LOG_DIR" -type f 2>/dev/null | sort)
  if [ -n "$reports" ]; then
    echo "sanitizer reports in $HCPP_SANITIZER_LOG_DIR:" >&2
    local f
    for f in $reports; do
      echo "==== $f" >&2
      head -n 60 "$f" >&2
    done
    return 1
  fi
}
