#!/usr/bin/env bash
# Every variant the swath planner flies on a small map (heading x detour x tour order), plus a
# detour of 0.5 that it does not fly, each planned alone, one line each: heading,
# sprayed_detour, tour_order, flight time (min), repeats, turns (a U-turn once), sorties. What
# the variant rule chooses from (docs/algorithms.md, swath step 7; docs/benchmarks.md
# "Twenty-sixth session").
# Usage: scripts/swath-variants.sh HCPP TASKMAP [--set KEY=VALUE ...]   (one core, ~2 s a plan)
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 HCPP TASKMAP [--set KEY=VALUE ...]" >&2
  exit 2
fi
hcpp=$1
map=$2
shift 2
extra=()
if [ $# -gt 0 ]; then
  [ "$1" = "--set" ] || { echo "$0: after TASKMAP only --set KEY=VALUE ..." >&2; exit 2; }
  shift
  extra=("$@")
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "heading detour order flight_min repeats turns sorties"
for heading in auto rows columns; do
  for detour in 0.2 0.25 0.5 1.0; do
    for order in near_first reversed far_first; do
      route="$work/r.json"
      rm -f "$route"
      if ! "$hcpp" plan "$map" -o "$route" --set swath.heading=$heading \
          swath.sprayed_detour=$detour swath.tour_order=$order swath.variant_limit=0 \
          "${extra[@]}" >/dev/null 2>"$work/err"; then
        echo "$heading $detour $order failed: $(tail -1 "$work/err")"
        continue
      fi
      python3 - "$route" "$heading $detour $order" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["metrics"]
print(sys.argv[2], round(m["flight_time_s"] / 60, 1), m["repeats"], m["manoeuvres"], m["sorties"])
PY
    done
  done
done
