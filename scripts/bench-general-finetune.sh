#!/usr/bin/env bash
# Fine-tuning the shipped general model on single maps (issues 14 and 15, docs/benchmarks.md
# "General model"): 10 000 steps from models/moe-d3qn-general.pt per map and seed, then the route
# lengths of tsp, the shipped model and the tuned one (greedy and with --search beam:8), all
# --preset paper.
#
# Usage: scripts/bench-general-finetune.sh [OUT_DIR] [MAP...]
#   default maps: both scenario maps and suite maps 1001, 1003, 1004 (ALL=1: the whole suite)
# Environment: HCPP (default build/cli/hcpp), SEEDS (default "0"), EVAL_EVERY (default: the
# fine-tune's own, 500 on these maps; the CSVs in docs/data/general/ up to the eleventh session
# and finetune-unseen-seed0.csv were made with 2000, EVAL_EVERY=2000 reproduces them).
# Prints one line per run and writes OUT_DIR/finetune.csv. A run whose tuned route is already in
# OUT_DIR is not trained again, so an interrupted sweep picks up where it stopped; REPORT=1 trains
# nothing and reports the runs that are there.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
out="${1:-$root/build/bench-general-finetune}"
shift || true
maps=("$@")
s="$root/sample_data/scenarios"
if [ ${#maps[@]} -eq 0 ] && [ "${ALL:-0}" = 1 ]; then
  maps=("$s/two_level.map" "$s/three_level.map" "$s"/suite/*.map)
elif [ ${#maps[@]} -eq 0 ]; then
  maps=("$s/two_level.map" "$s/three_level.map" "$s/suite/map-1001.map" "$s/suite/map-1003.map"
        "$s/suite/map-1004.map")
fi
seeds=(${SEEDS:-0})
eval_args=()
[ -n "${EVAL_EVERY:-}" ] && eval_args=(--eval-every "$EVAL_EVERY")
mkdir -p "$out"
# "path length N" and "status complete|..." of an `hcpp plan` summary, as "N complete".
summary() { awk '/path length/ {n=$3} /^  status/ {st=$2} END {print n, st}'; }
echo "map,seed,tsp,shipped,shipped_status,tuned,tuned_status,train_seconds,beam8,beam8_status" >"$out/finetune.csv"
for map in "${maps[@]}"; do
  name=$(basename "$map" .map)
  tsp=$("$hcpp" plan "$map" --preset paper --algo tsp -o "$out/$name.tsp.json" | summary)
  shipped=$("$hcpp" plan "$map" --preset paper --algo moe-d3qn -o "$out/$name.shipped.json" \
    2>&1 | summary)
  for seed in "${seeds[@]}"; do
    run="$out/$name.seed$seed"
    if [ ! -s "$run.tuned.txt" ] && [ "${REPORT:-0}" = 1 ]; then
      continue
    elif [ ! -s "$run.tuned.txt" ]; then
      start=$(date +%s)
      "$hcpp" train "$map" --init general --steps 10000 --preset paper --seed "$seed" -q \
        "${eval_args[@]}" \
        --set training.eps_max=0.2 training.demo_share=0.25 training.demo_pretrain=500 \
        training.learning_rate=3e-4 -o "$run.pt" >"$run.train.txt" 2>&1
      echo "$(( $(date +%s) - start ))" >"$run.seconds"
      "$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$run.pt" \
        -o "$run.tuned.json" >"$run.tuned.txt" 2>&1 || true
    fi
    # The beam search plans the same model; runs tuned before it was measured get it here too.
    if [ ! -s "$run.beam8.txt" ] && [ -s "$run.pt" ]; then
      "$hcpp" plan "$map" --preset paper --algo moe-d3qn --model "$run.pt" --search beam:8 \
        -o "$run.beam8.json" >"$run.beam8.txt" 2>&1 || true
    fi
    tuned=$(summary <"$run.tuned.txt")
    beam8="- -"
    [ -s "$run.beam8.txt" ] && beam8=$(summary <"$run.beam8.txt")
    echo "$name seed=$seed tsp=${tsp% *} shipped=$shipped tuned=$tuned beam:8=$beam8"
    echo "$name,$seed,${tsp% *},${shipped// /,},${tuned// /,},$(cat "$run.seconds"),${beam8// /,}" \
      >>"$out/finetune.csv"
  done
done
