#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan, -DHCPP_FUZZ=ON) into build-fuzz/
# (HCPP_FUZZ_BUILD_DIR) and runs each for SECONDS (default 60) from its seed corpus.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: map route config geotiff (default: all)
# Prints executions per target; exits non-zero if any target found a crash, a sanitizer report,
# a hang (-timeout) or an exception other than hcpp::InputError (fuzz/fuzz_support.h). The
# failing input is saved as build-fuzz/findings/TARGET-crash-* (or -timeout-, -oom-, -leak-);
# replay one with build-fuzz/fuzz/hcpp_fuzz_TARGET FILE.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(map route config geotiff)
case "$seconds" in '' | *[!0-9]*) echo "usage: scripts/fuzz.sh [SECONDS] [TARGET...]" >&2; exit 1 ;; esac

bash "$root/scripts/install-deps.sh" --sanitizers
build_dir="${HCPP_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${HCPP_JOBS:-$(nproc)}"
start=$(date +%s)
# Tests off: only the fuzz targets and the libraries they link are built (no libtorch code).
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DHCPP_FUZZ=ON -DHCPP_BUILD_TESTS=OFF "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG" \
  >/dev/null
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]/#/hcpp_fuzz_}"
echo "fuzz.sh: built in $(( $(date +%s) - start )) s"

# shellcheck source=scripts/sanitizer-env.sh
source "$root/scripts/sanitizer-env.sh" ""  # "": no log dir (a bare source would pass "$@")
findings="$build_dir/findings"
mkdir -p "$findings"

# Seed corpora: fuzz/seeds/TARGET/ (made from the test data, see fuzz/README.md) plus the sample
# data each reader takes. The working corpus in the build folder keeps what earlier runs found.
seed() {  # seed TARGET FILE...
  local dir="$build_dir/corpus/$1"
  shift
  mkdir -p "$dir"
  cp -f "$@" "$dir/"
}
seed map "$root"/fuzz/seeds/map/* "$root"/sample_data/scenarios/*.map "$root"/fuzz/route_map.map
seed route "$root"/fuzz/seeds/route/*
seed config "$root"/fuzz/seeds/config/*
seed geotiff "$root"/fuzz/seeds/geotiff/*

status=0
summary=()
for t in "${targets[@]}"; do
  exe="$build_dir/fuzz/hcpp_fuzz_$t"
  log="$build_dir/fuzz-$t.log"
  dict=()
  [ -f "$root/fuzz/dict/$t.dict" ] && dict=("-dict=$root/fuzz/dict/$t.dict")
  echo "fuzz.sh: $t for $seconds s (log: $log)"
  # -timeout 10: an input that takes 10 s is a hang. -rss_limit_mb: a reader must refuse a file
  # that asks for gigabytes, not allocate them.
  rc=0
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/$t-" "${dict[@]}" "$build_dir/corpus/$t" >"$log" 2>&1 || rc=$?
  execs=$(awk '/stat::number_of_executed_units/ {print $2}' "$log" | tail -1)
  corpus=$(find "$build_dir/corpus/$t" -type f | wc -l)
  if [ "$rc" -ne 0 ]; then
    status=1
    summary+=("$t: FINDING (exit $rc) after ${execs:-?} executions; see $log and $findings/")
    grep -m 5 -E "ERROR|finding|SUMMARY|Test unit written" "$log" >&2 || tail -n 20 "$log" >&2
  else
    summary+=("$t: ${execs:-?} executions in $seconds s, corpus $corpus inputs, no finding")
  fi
done
printf 'fuzz.sh: %s\n' "${summary[@]}"
exit "$status"
