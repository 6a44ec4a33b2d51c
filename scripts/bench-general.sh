#!/usr/bin/env bash
# The general model's generalisation table (issue 15, docs/benchmarks.md "General model"):
# plans 20 generated maps it never saw (seeds 600000-600019, the training stream's generator
# options), the two scenario maps and the 14-map suite with tsp, the greedy policy, the beam
# search and the rollout search, all with --preset paper, and prints per-map rows and the medians.
#
# Usage: scripts/bench-general.sh [MODEL] [OUT_DIR]
#   MODEL    default models/moe-d3qn-general.pt
#   OUT_DIR  default build/bench-general (maps, routes, table.csv)
# Environment: HCPP (default build/cli/hcpp), BEAM (default 8), ROLLOUT (the K of
# --search rollout:K, default 4), SET (settings for the learned
# plans, e.g. SET="hierarchy.turn_penalty=0 hierarchy.repeat_penalty=0" for the plain greedy
# policy).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
model="${1:-$root/models/moe-d3qn-general.pt}"
out="${2:-$root/build/bench-general}"
beam="${BEAM:-8}"
rollout="${ROLLOUT:-4}"
read -r -a settings <<<"${SET:-}"
set_args=()
[ ${#settings[@]} -gt 0 ] && set_args=(--set "${settings[@]}")
mkdir -p "$out/unseen" "$out/routes"

# The stream's generator options (scripts/train-general.sh): unseen maps come from the same
# distribution with seeds no training or validation episode used. Some generated maps have
# cells beyond the paper battery's range from every station (no route can be complete); the
# first 20 seeds from 600000 on whose tsp route is complete are the unseen set.
rm -f "$out"/unseen/*.map
seed=600000
while [ "$(ls "$out"/unseen/*.map 2>/dev/null | wc -l)" -lt 20 ]; do
  "$hcpp" generate -o "$out/candidate" --count 1 --seed "$seed" --size 10-24 --levels 2-3 \
    --task-cells 25-100 --stations 1-2 --random-start --obstacles 5 --extra-fields 3 >/dev/null
  if "$hcpp" plan "$out/candidate/map-$seed.map" --preset paper --algo tsp \
    -o "$out/candidate/route.json" >/dev/null 2>&1; then
    mv "$out/candidate/map-$seed.map" "$out/unseen/"
  else
    echo "map-$seed: no complete route with the paper battery, skipped"
  fi
  rm -rf "$out/candidate"
  seed=$((seed + 1))
done

maps=("$out"/unseen/*.map "$root"/sample_data/scenarios/*.map "$root"/sample_data/scenarios/suite/*.map)
csv="$out/table.csv"
echo "set,map,tsp,greedy_complete,greedy,beam_complete,beam,greedy_s,beam_s,rollout_complete,rollout,rollout_s" >"$csv.tmp"
metric() {  # route.json -> "complete path_length planning_seconds" ("0 0 0" when none)
  [ -f "$1" ] || { echo "0 0 0"; return; }
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); m=r["metrics"];
print(int(m["complete"]), m["path_length"], round(r["timing"].get("planning_seconds", 0), 3))' "$1"
}
for map in "${maps[@]}"; do
  name=$(basename "$map" .map)
  rm -f "$out/routes/$name".*.json
  case "$map" in */unseen/*) set=unseen ;; */suite/*) set=suite ;; *) set=scenario ;; esac
  "$hcpp" plan "$map" --preset paper --algo tsp -o "$out/routes/$name.tsp.json" >/dev/null
  "$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$model" "${set_args[@]}" \
    -o "$out/routes/$name.greedy.json" >/dev/null 2>&1 || true
  "$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$model" --search "beam:$beam" \
    "${set_args[@]}" -o "$out/routes/$name.beam.json" >/dev/null 2>&1 || true
  "$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$model" \
    --search "rollout:$rollout" "${set_args[@]}" -o "$out/routes/$name.rollout.json" \
    >/dev/null 2>&1 || true
  read -r _ tsp _ < <(metric "$out/routes/$name.tsp.json")
  read -r gc gl gs < <(metric "$out/routes/$name.greedy.json")
  read -r bc bl bs < <(metric "$out/routes/$name.beam.json")
  read -r rc rl rs < <(metric "$out/routes/$name.rollout.json")
  echo "$set,$name,$tsp,$gc,$gl,$bc,$bl,$gs,$bs,$rc,$rl,$rs" | tee -a "$csv.tmp"
done
mv "$csv.tmp" "$csv"
python3 - "$csv" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def summary(label, rows):
    n = len(rows)
    for kind in ("greedy", "beam", "rollout"):
        done = [r for r in rows if r[kind + "_complete"] == "1"]
        ratios = [int(r[kind]) / int(r["tsp"]) for r in done]
        med = statistics.median(ratios) if ratios else float("nan")
        print(f"{label:10s} {kind:7s}: complete {len(done)}/{n} ({100*len(done)/n:.0f} %), "
              f"median length {med:.3f} x tsp on the complete ones")
for s in ("unseen", "scenario", "suite"):
    summary(s, [r for r in rows if r["set"] == s])
summary("all", rows)
EOF
