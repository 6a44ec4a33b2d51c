#!/usr/bin/env bash
# Trains the general MoE-D3QN model shipped as models/moe-d3qn-general.pt (issue 15;
# docs/benchmarks.md "General model" has the wall times, curves and the tables it gives).
#
#   Stage 1: paper-like generated maps (10-24 cells a side, 2-3 levels, 25-100 task cells, 1-2
#            stations, random start), the paper's per-cell energy model; DQfD pre-training on
#            the tsp tours of 1000 stream maps, then 40 000 steps with a quarter of every batch
#            from them. Its tau and epsilon schedules are those of a 300 000-step run (the run
#            the shipped policy comes from was stopped after its step-40 000 evaluation, which
#            stayed the best), and it is evaluated once, at the end, so the file is that policy.
#   Stage 2, the shipped model: from stage 1, every other map a patch of a field (generate
#            --solid: every cell a task cell but a headland strip) flown with the physical UAV
#            (--field-like); 92 600 steps with the tau schedule of a 200 000-step run, and the
#            *last* policy is the model (--eval-every 0): the validation metric mixes both kinds of
#            map and never rated a later policy above stage 1's, while the last one plans the
#            field patches far better at the same length on the paper-like maps
#            (docs/benchmarks.md, "General model").
#
# Usage: scripts/train-general.sh [OUT_DIR]   (default build/train-general; resumable: run the
# same command again after an interruption and each stage continues from its checkpoint)
# Environment: HCPP (default build/cli/hcpp), STAGES (1 or 2, default 2).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
out="${1:-$root/build/train-general}"
stages="${STAGES:-2}"
mkdir -p "$out"

maps=(--generated --size 10-24 --levels 2-3 --task-cells 25-100 --stations 1-2 --random-start
      --obstacles 5 --extra-fields 3 --validation-maps 16 --demo-maps 1000 --preset paper)
network=(observation.mode=general observation.local_size=11 observation.global_size=11
         observation.global_block=5 network.shared_expert=true network.full_first_block=true
         network.history_gradient=false training.demo_share=0.25 training.replay_capacity=100000
         training.n_max=40)

# Runs one stage: resumes its checkpoint when one is there, else starts it.
stage() {
  local name="$1"; shift
  if [ -f "$out/$name.pt" ]; then echo "$name: $out/$name.pt exists, skipped"; return; fi
  local resume=()
  [ -f "$out/$name.ckpt" ] && resume=(--resume "$out/$name.ckpt")
  "$hcpp" train "$@" "${resume[@]}" --checkpoint "$out/$name.ckpt" --log "$out/$name.csv" \
    -o "$out/$name.pt"
}

stage stage1 "${maps[@]}" --algo moe-d3qn --seed 0 --steps 40000 --eval-every 40000 \
  --set "${network[@]}" training.demo_pretrain=20000 training.learning_rate=5e-4 \
  training.eps_max=0.5 training.tau_anneal_steps=240000

if [ "$stages" -ge 2 ]; then
  init=()
  [ -f "$out/stage2.ckpt" ] || init=(--init "$out/stage1.pt")
  stage stage2 "${maps[@]}" --field-like --algo moe-d3qn --seed 2 --steps 92600 \
    --eval-every 0 "${init[@]}" \
    --set "${network[@]}" training.demo_pretrain=5000 training.learning_rate=3e-4 \
    training.eps_max=0.3 training.tau_anneal_steps=160000
fi
echo "train-general.sh: models in $out (the last stage's .pt is models/moe-d3qn-general.pt)"
