#!/usr/bin/env bash
# Installs missing dependencies, builds, and runs the whole test suite. Exits non-zero on failure.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
start=$(date +%s)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
build_dir="${HCPP_BUILD_DIR:-$root/build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${HCPP_JOBS:-$(nproc)}"
echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
