#!/usr/bin/env bash
# Configures and builds hcpp (Release) into build/. Extra arguments go to the CMake configure step.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${HCPP_BUILD_DIR:-$root/build}"
jobs="${HCPP_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j "$jobs"
