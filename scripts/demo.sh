#!/usr/bin/env bash
# Installs missing dependencies, builds Release, and runs hcpp's main job on sample_data/.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
hcpp="${HCPP_BUILD_DIR:-$root/build}/cli/hcpp"
out="${HCPP_DEMO_OUT:-$root/demo_out}"
mkdir -p "$out"
start=$(date +%s)

echo "== hcpp --version"; "$hcpp" --version
for map in "$root"/sample_data/scenarios/*.map; do
  echo "== hcpp info $map"
  "$hcpp" info "$map"
done

echo "demo.sh: finished in $(( $(date +%s) - start )) s; outputs are in $out"
