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

# What a user runs: the raster and the field boundary, nothing else. Cells are the UAV's swath
# (11 m), the home base is picked on the field, the default planner (swath) flies straight passes
# per field, and each sortie of the physical UAV (a 40 L class sprayer, uav.* settings) gets its
# own mission.
step "$hcpp" run "$data/changchun_ccc.tif" --aoi "$data/field_boundary.geojson" -o "$out/field"

# The paper's method on a paper-scale grid (15 x 15 cells of 150 m) with the paper's per-cell
# energy model (--preset paper): the shipped general MoE-D3QN model (models/, trained once on
# generated maps: docs/benchmarks.md) plans it without a training run (the route says which
# steps are whose: the policy's, or the environment's station trips), with the rollout search
# (the four moves of highest Q tried at every decision, the policy finishing each): 152 moves
# against tsp's 140, where the policy's greedy flight takes 168. HCPP_DEMO_STEPS=N trains
# a model of this field from nothing for N steps instead, with demonstrations from tsp (DQfD)
# and the settings docs/benchmarks.md measured them with: 20000 steps plan it in 150 moves
# greedy, in 7 minutes with other jobs on the 2 cores.
train_args=()
if [ -n "${HCPP_DEMO_STEPS:-}" ]; then
  train_args=(--steps "$HCPP_DEMO_STEPS" --set training.demo_share=0.25
              network.full_first_block=true network.history_gradient=false
              network.shared_expert=true)
fi
step "$hcpp" run "$data/changchun_ccc.tif" --cell-size 150 --preset paper \
  --aoi "$data/field_boundary.geojson" --obstacles "$data/obstacles.geojson" \
  --stations "$data/stations.geojson" --algo moe-d3qn --search rollout:4 "${train_args[@]}" \
  -o "$out"
step "$hcpp" info "$out/route.json"
for map in "$data"/scenarios/*.map; do
  name=$(basename "$map" .map)
  step "$hcpp" plan "$map" --preset paper --algo tsp -o "$out/$name.route.json"
  step "$hcpp" render "$map" --route "$out/$name.route.json" -o "$out/$name.png"
done

echo
echo "demo.sh: finished in $(( $(date +%s) - start )) s. Outputs in $out:"
echo "  the field       $out/field/summary.md: sorties, flight time, litres; one"
echo "                  QGroundControl mission per sortie ($out/field/route.sortie-NN.plan)"
echo "  summary         $out/summary.md (the paper's method, --preset paper)"
echo "  task map        $out/taskmap.tif (+ .qml style, preview taskmap.png)"
echo "  model           $out/model.pt (training curve train.png)"
echo "  route           $out/route.json, picture route.png"
echo "  for QGIS        $out/route.geojson, $out/route.kml (+ route.qml)"
echo "  for the UAV     $out/route.sortie-NN.plan (QGroundControl, one per sortie)"
echo "  scenario maps   $out/two_level.png, $out/three_level.png"
