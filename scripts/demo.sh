#!/usr/bin/env bash
# Installs missing dependencies, builds Release, and runs hcpp's main job on sample_data/:
# CCC raster -> task map -> route -> picture and GeoJSON / KML / QGroundControl mission.
# The learned planner (MoE-D3QN) is not built yet, so the route comes from `tsp`, our strongest
# classical planner.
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

# 150 m cells give a paper-scale grid (15 x 15) of the sample fields.
step "$hcpp" taskmap "$data/changchun_ccc.tif" --cell-size 150 \
  --aoi "$data/field_boundary.geojson" --obstacles "$data/obstacles.geojson" \
  --stations "$data/stations.geojson" --preview "$out/taskmap.png" -o "$out/taskmap.tif"
step "$hcpp" info "$out/taskmap.tif"
step "$hcpp" plan "$out/taskmap.tif" --algo tsp -o "$out/route.json"
step "$hcpp" render "$out/taskmap.tif" --route "$out/route.json" -o "$out/route.png"
for format in geojson kml plan; do
  step "$hcpp" export "$out/route.json" -o "$out/route.$format"
done
for map in "$data"/scenarios/*.map; do
  name=$(basename "$map" .map)
  step "$hcpp" plan "$map" --algo tsp -o "$out/$name.route.json"
  step "$hcpp" render "$map" --route "$out/$name.route.json" -o "$out/$name.png"
done

echo
echo "demo.sh: finished in $(( $(date +%s) - start )) s. Outputs in $out:"
echo "  task map        $out/taskmap.tif (+ .qml style, preview taskmap.png)"
echo "  route           $out/route.json, picture route.png"
echo "  for QGIS        $out/route.geojson, $out/route.kml (+ route.qml)"
echo "  for the UAV     $out/route.plan (QGroundControl)"
echo "  scenario maps   $out/two_level.png, $out/three_level.png"
