#!/usr/bin/env bash
# Installs missing dependencies, builds Release, and runs hcpp's main job on sample_data/:
# CCC raster -> task map -> trained MoE-D3QN -> route -> GeoJSON / KML / QGroundControl mission
# and a picture, then the scenario maps with tsp.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
hcpp="${HCPP_BUILD_DIR:-$root/build}/cli/hcpp"
data="$root/sample_data"
out="${HCPP_DEMO_OUT:-$root/demo_out}"
mkdir -p "$out"
start=$(date +%s)

step() { echo; echo "== $*"; "$@"; }

# The whole job in one command: 150 m cells give a paper-scale grid (15 x 15) of the sample
# fields; MoE-D3QN trains for a short budget (HCPP_DEMO_STEPS) so the demo stays within minutes,
# and whatever its greedy route leaves is finished by tsp (the route says which steps are whose).
step "$hcpp" run "$data/changchun_ccc.tif" --cell-size 150 \
  --aoi "$data/field_boundary.geojson" --obstacles "$data/obstacles.geojson" \
  --stations "$data/stations.geojson" --algo moe-d3qn --steps "${HCPP_DEMO_STEPS:-4000}" \
  -o "$out"
step "$hcpp" info "$out/route.json"
for map in "$data"/scenarios/*.map; do
  name=$(basename "$map" .map)
  step "$hcpp" plan "$map" --algo tsp -o "$out/$name.route.json"
  step "$hcpp" render "$map" --route "$out/$name.route.json" -o "$out/$name.png"
done

echo
echo "demo.sh: finished in $(( $(date +%s) - start )) s. Outputs in $out:"
echo "  summary         $out/summary.md"
echo "  task map        $out/taskmap.tif (+ .qml style, preview taskmap.png)"
echo "  model           $out/model.pt (training curve train.png)"
echo "  route           $out/route.json, picture route.png"
echo "  for QGIS        $out/route.geojson, $out/route.kml (+ route.qml)"
echo "  for the UAV     $out/route.plan (QGroundControl)"
echo "  scenario maps   $out/two_level.png, $out/three_level.png"
