#!/usr/bin/env bash
# The shipped general model at field scale (issue 15, docs/benchmarks.md "General model"): the
# sample raster at the default cell size and a BigEarthNet patch (when ../shared/realdata is
# there), planned with swath, tsp and moe-d3qn (window by window), physical UAV.
#
# Usage: scripts/bench-general-field.sh [OUT_DIR] [MODEL]
# Environment: HCPP (default build/cli/hcpp).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
out="${1:-$root/build/bench-general-field}"
model=("${2:+--model}" "${2:-}")
[ -n "${2:-}" ] || model=()
mkdir -p "$out"
data="$root/sample_data"
"$hcpp" taskmap "$data/changchun_ccc.tif" --aoi "$data/field_boundary.geojson" \
  -o "$out/field.tif" >/dev/null
maps=("$out/field.tif")
patch="$root/../shared/realdata/bigearthnet_s2l2a_farmland/S2A_MSIL2A_20170617T113321_36_85_DERIVED_stack20m_B02-B12.tif"
if [ -f "$patch" ]; then
  "$hcpp" taskmap "$patch" --index cire --b5 4 --b8a 8 --quantiles -o "$out/patch.tif" >/dev/null
  maps+=("$out/patch.tif")
fi
for map in "${maps[@]}"; do
  for algo in swath tsp moe-d3qn; do
    extra=()
    [ "$algo" = moe-d3qn ] && extra=("${model[@]}")
    echo "== $(basename "$map") $algo"
    "$hcpp" plan "$map" --algo "$algo" "${extra[@]}" -o "$out/$(basename "$map" .tif).$algo.json" \
      2>/dev/null | grep -E "status|sorties|flight time|planning time"
  done
done
