#!/usr/bin/env bash
# Issue 14's diagnosis runs: MoE-D3QN variants against D3QN on one map, each trained with
# --diagnostics, then planned greedy and with beam:8; prints one Markdown table of outcomes and
# one of diagnostics (start / middle / end of training). docs/benchmarks.md ("MoE-D3QN against
# D3QN: diagnosis") has the results.
#   scripts/bench-rl-diagnose.sh [MAP] [OUT] [SEED] [STEPS] [VARIANT...]
# VARIANT is NAME=ALGO[:KEY=VALUE,...], e.g. moe-ffb=moe-d3qn:network.full_first_block=true.
# Runs are kept: a variant whose route files exist is not trained again (delete OUT to redo).
# Two cores: run two of these at once with different variants, then once more with all
# variants to print the tables from the kept runs.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
map="${1:-$root/sample_data/scenarios/suite/map-1002.map}"
out="${2:-$root/out/rl-diagnose}"
seed="${3:-0}"
steps="${4:-60000}"
shift $(( $# < 4 ? $# : 4 ))
variants=("$@")
if [ ${#variants[@]} -eq 0 ]; then
  variants=(d3qn=d3qn moe=moe-d3qn
            moe-ffb=moe-d3qn:network.full_first_block=true
            moe-ffb-wide=moe-d3qn:network.full_first_block=true,network.frame_channels=32,network.frame_features=128)
fi
mkdir -p "$out"
common=(--preset paper --seed "$seed" --steps "$steps" -q --set training.checkpoint_every=0
        --set training.stop_at_bound=0)
for v in "${variants[@]}"; do
  name="${v%%=*}"; spec="${v#*=}"; algo="${spec%%:*}"; sets=()
  if [ "$spec" != "$algo" ]; then
    IFS=',' read -r -a kv <<< "${spec#*:}"
    for pair in "${kv[@]}"; do sets+=(--set "$pair"); done
  fi
  base="$out/$name"
  if [ ! -f "$base.beam8.json" ]; then
    /usr/bin/time -f "%e" -o "$base.seconds" "$hcpp" train "$map" --algo "$algo" "${common[@]}" \
      "${sets[@]}" -o "$base.pt" --log "$base.csv" --diagnostics "$base.diag.csv" > "$base.out"
    "$hcpp" plan "$map" --algo "$algo" --model "$base.pt" --preset paper -o "$base.greedy.json" \
      --allow-incomplete > /dev/null 2>&1 || true
    "$hcpp" plan "$map" --algo "$algo" --model "$base.pt" --preset paper --search beam:8 \
      -o "$base.beam8.json" --allow-incomplete > /dev/null 2>&1 || true
  fi
done
python3 - "$out" "${variants[@]}" <<'EOF'
import csv, json, sys
out, variants = sys.argv[1], sys.argv[2:]
def route(path):
    try:
        r = json.load(open(path))
    except OSError:
        return "-"
    m = r["metrics"]
    return ("complete" if r["status"] == "complete" else "incomplete") + \
        f", {m['path_length']} steps, {m['covered']}/{m['task_cells']} cells"
print("| variant | greedy route | beam:8 route | training time (s) |")
print("|---|---|---|---|")
for v in variants:
    name = v.split("=")[0]
    base = f"{out}/{name}"
    try:
        seconds = open(base + ".seconds").read().split()[-1]
    except OSError:
        seconds = "-"
    print(f"| {name} | {route(base + '.greedy.json')} | {route(base + '.beam8.json')} | {seconds} |")
print()
cols = ["q_mean", "q_abs_max", "target_mean", "td_abs", "grad_norm", "gate_entropy", "jump_share"]
print("| variant | step | " + " | ".join(cols) + " | expert usage | largest gradient groups |")
print("|---|---|" + "---|" * len(cols) + "---|---|")
for v in variants:
    name = v.split("=")[0]
    try:
        rows = list(csv.DictReader(open(f"{out}/{name}.diag.csv")))
    except OSError:
        continue
    if not rows:
        continue
    for row in (rows[0], rows[len(rows) // 2], rows[-1]):
        usage = [k for k in row if k.startswith("usage_")]
        grads = sorted(((float(row[k]), k[5:]) for k in row if k.startswith("grad_") and k != "grad_norm"), reverse=True)[:3]
        print(f"| {name} | {row['step']} | " + " | ".join(f"{float(row[c]):.3g}" for c in cols) +
              " | " + (" / ".join(f"{float(row[k]):.2f}" for k in usage) or "-") +
              " | " + ", ".join(f"{g} {n:.2g}" for n, g in grads) + " |")
EOF
