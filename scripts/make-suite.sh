#!/usr/bin/env bash
# The fixed benchmark suite of paper-like maps (issue 14): 12 maps from `hcpp generate` (seeds
# 1000-1011, the defaults: 10-16 cells a side, 2-3 levels, 25-60 task cells, one station in a
# corner), with each map's coverage bound and tsp route length (paper preset) in its README.
# Usage: scripts/make-suite.sh [hcpp] [out-dir]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${1:-$root/build/cli/hcpp}"
out="${2:-$root/sample_data/scenarios/suite}"
rm -rf "$out.tmp" && mkdir -p "$out.tmp"
"$hcpp" generate -o "$out.tmp" --count 12 --seed 1000 >/dev/null
{
  echo "# Benchmark suite: 12 paper-like maps"
  echo
  echo "Made by \`scripts/make-suite.sh\` (\`hcpp generate --count 12 --seed 1000\`: 10-16 cells a"
  echo "side, 2-3 levels, 25-60 task cells in blob fields, obstacle walls, one station in a corner"
  echo "where the UAV starts). \"bound\" is the fewest moves any complete route needs (\`hcpp info\`,"
  echo "recharges not counted), \"tsp\" the length of \`hcpp plan MAP --preset paper --algo tsp\`"
  echo "(the paper's per-cell energy model), so tsp / bound is how far the classical planner is from"
  echo "the optimum at most."
  echo
  echo "| map | size | levels | task cells | fields | obstacle cells | bound (moves) | max efficiency | tsp (steps) | tsp efficiency | tsp / bound |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for map in "$out.tmp"/map-*.map; do
    name=$(basename "$map")
    "$hcpp" info "$map" --json > "$out.tmp/info.json"
    "$hcpp" plan "$map" --preset paper --algo tsp -o "$out.tmp/route.json" >/dev/null
    python3 - "$name" "$out.tmp/info.json" "$out.tmp/route.json" <<'PY'
import json, sys
name, info, route = sys.argv[1], json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
b, m = info["coverage_bound"], route["metrics"]
assert route["status"] == "complete", name
levels = len(info["levels"])
task = sum(l["cells"] for l in info["levels"])
print(f"| {name} | {info['rows']} x {info['cols']} | {levels} | {task} | {b['fields']} | "
      f"{info['obstacle_cells']} | {b['min_moves']} | {b['max_coverage_efficiency']:.4f} | "
      f"{m['path_length']} | {m['coverage_efficiency']:.4f} | {m['path_length'] / b['min_moves']:.3f} |")
PY
  done
} > "$out.tmp/README.md"
rm -f "$out.tmp/info.json" "$out.tmp/route.json"
rm -rf "$out" && mv "$out.tmp" "$out"
cat "$out/README.md"
