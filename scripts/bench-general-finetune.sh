#!/usr/bin/env bash
# Fine-tuning the shipped general model on single maps (issue 15, docs/benchmarks.md "General
# model"): 10 000 steps from models/moe-d3qn-general.pt per map, then the route lengths of tsp,
# the shipped model and the tuned one, all --preset paper.
#
# Usage: scripts/bench-general-finetune.sh [OUT_DIR] [MAP...]
#   default maps: both scenario maps and suite maps 1001, 1003, 1004
# Environment: HCPP (default build/cli/hcpp).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
out="${1:-$root/build/bench-general-finetune}"
shift || true
maps=("$@")
if [ ${#maps[@]} -eq 0 ]; then
  s="$root/sample_data/scenarios"
  maps=("$s/two_level.map" "$s/three_level.map" "$s/suite/map-1001.map" "$s/suite/map-1003.map"
        "$s/suite/map-1004.map")
fi
mkdir -p "$out"
length() { grep "path length" | awk '{print $3}'; }
for map in "${maps[@]}"; do
  name=$(basename "$map" .map)
  "$hcpp" train "$map" --init general --steps 10000 --preset paper -q \
    --set training.eps_max=0.2 training.demo_share=0.25 training.demo_pretrain=500 \
    training.learning_rate=3e-4 -o "$out/$name.pt" >"$out/$name.train.txt" 2>&1
  tsp=$("$hcpp" plan "$map" --preset paper --algo tsp -o "$out/$name.tsp.json" | length)
  shipped=$("$hcpp" plan "$map" --preset paper --algo moe-d3qn -o "$out/$name.shipped.json" 2>&1 |
    length)
  tuned=$("$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$out/$name.pt" \
    -o "$out/$name.tuned.json" 2>&1 | length)
  echo "$name tsp=$tsp shipped=$shipped tuned=$tuned"
done
