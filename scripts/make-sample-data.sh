#!/usr/bin/env bash
# Regenerates sample_data/ (the CCC GeoTIFF and the GeoJSON layers) with the seeded generator
# geo/tools/make_sample_data.cpp; see sample_data/README.md. Usage: make-sample-data.sh [DIR] [SEED]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${HCPP_BUILD_DIR:-$root/build}"
out="${1:-$root/sample_data}"
seed="${2:-20250704}"
if [ ! -x "$build_dir/geo/hcpp_make_sample_data" ]; then
  cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" --target hcpp_make_sample_data -j "${HCPP_JOBS:-$(nproc)}"
fi
mkdir -p "$out"
"$build_dir/geo/hcpp_make_sample_data" "$out" "$seed"
