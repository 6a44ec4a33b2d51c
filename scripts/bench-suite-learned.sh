#!/usr/bin/env bash
# Issue 14's learned rows on the suite and both scenario maps (docs/benchmarks.md, "Ablation"
# and "Seventeenth and eighteenth sessions"), one training of 60 000 steps per map and row, in
# the paper's units. Resumable: a map whose result exists is skipped, and an interrupted
# training resumes from its checkpoint, so the 14 x rows trainings (15-25 minutes each on this
# machine) can be run over several sessions, one process per core.
#
# Usage: scripts/bench-suite-learned.sh ROW [OUT_DIR] [MAP...]
#   ROW   no-lstm | one-expert | no-anneal   the DQfD row (MoE-D3QN + demonstrations) without
#                                            its Bi-LSTM, with one expert, without gate annealing
#         ALGO-seed1 | ALGO-seed2            ALGO (dqn, ddqn, dueling or d3qn) from nothing with
#                                            that seed, the settings of the seed-0 rows
#   OUT_DIR  default build/bench-suite-learned
#   MAP...   default: two_level, three_level and the 14 suite maps, in that order
# Environment: HCPP (default build/cli/hcpp).
# Prints one line per map: ROW MAP steps covered/task_cells complete.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
row="${1:?ROW: no-lstm | one-expert | no-anneal | ALGO-seed1 | ALGO-seed2}"
out="${2:-$root/build/bench-suite-learned}"
shift $(($# >= 2 ? 2 : 1))
maps=("$@")
if [ ${#maps[@]} -eq 0 ]; then
  maps=("$root/sample_data/scenarios/two_level.map" "$root/sample_data/scenarios/three_level.map")
  for m in "$root"/sample_data/scenarios/suite/map-10*.map; do maps+=("$m"); done
fi
# The DQfD row's settings (docs/benchmarks.md, "MoE-D3QN from nothing with demonstrations").
dqfd=(training.parallel_target=false network.full_first_block=true network.history_gradient=false
  network.shared_expert=true training.demo_share=0.25)
case "$row" in
  no-lstm) algo=moe-d3qn seed=0 settings=("${dqfd[@]}" network.use_lstm=false) ;;
  one-expert) algo=moe-d3qn seed=0 settings=("${dqfd[@]}" network.experts=1) ;;
  no-anneal) algo=moe-d3qn seed=0 settings=("${dqfd[@]}" training.tau_start=0.5) ;;
  dqn-seed[12] | ddqn-seed[12] | dueling-seed[12] | d3qn-seed[12])
    algo="${row%-seed*}" seed="${row##*-seed}" settings=(training.parallel_target=false) ;;
  *) echo "bench-suite-learned.sh: unknown ROW '$row'" >&2; exit 1 ;;
esac
for map in "${maps[@]}"; do
  name="$(basename "$map" .map)"
  dir="$out/$row/$name"
  mkdir -p "$dir"
  if [ ! -f "$dir/route.json" ]; then
    resume=()
    [ -f "$dir/model.pt.ckpt" ] && resume=(--resume "$dir/model.pt.ckpt")
    "$hcpp" train "$map" --algo "$algo" --preset paper --seed "$seed" -q --set "${settings[@]}" \
      "${resume[@]}" -o "$dir/model.pt" >"$dir/train.log" 2>&1
    "$hcpp" plan "$map" --preset paper --algo "$algo" --model "$dir/model.pt" \
      -o "$dir/route.json" >"$dir/plan.log" 2>&1 || true
  fi
  python3 - "$dir/route.json" "$row" "$name" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["metrics"]
print(sys.argv[2], sys.argv[3], m["path_length"], f'{m["covered"]}/{m["task_cells"]}', m["complete"])
PY
done
