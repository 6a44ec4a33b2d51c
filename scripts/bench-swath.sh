#!/usr/bin/env bash
# The "Swath planner" tables of docs/benchmarks.md: `hcpp plan --algo swath` against `--algo tsp`
# on real fields (the BigEarthNet L2A patches of ../shared/realdata, the sample raster with its
# field boundary, the hand-drawn parcel), on the paper's scenario maps (--preset paper), and at
# field scale (1 km and 2.15 km blocks of the sample raster at 5 m, synthetic 1400 x 1400, 2000 x 2000,
# 3162 x 3162 (the largest `hcpp plan` takes) and 3200 x 3200 maps).
# Each row: wall time and peak RSS from /usr/bin/time, the rest from the route's metrics.
# Usage: scripts/bench-swath.sh [hcpp] [--scale-only|--no-scale]
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${1:-$root/build/cli/hcpp}"
mode="${2:-all}"
out="${TMPDIR:-/tmp}/hcpp-bench-swath"
mkdir -p "$out"

header() {
  echo "| map | planner | exit | task cells | complete | steps | turns (U-turn once) | heading changes | passes | flight time | sorties | sortie ends mid-pass | repeats (redundancy) | transit over sprayed | priority violations | plan wall | peak RSS |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
}

plan_row() {  # NAME MAP ALGO [ARGS...]: hcpp plan MAP --algo ALGO ARGS, one markdown row
  local name="$1" map="$2" algo="$3"
  shift 3
  local route="$out/$name.$algo.json"
  rm -f "$route"
  /usr/bin/time -f "%e %M" -o "$out/$name.$algo.time" \
    "$hcpp" plan "$map" --algo "$algo" "$@" -o "$route" >"$out/$name.$algo.log" 2>&1
  local rc=$?
  python3 - "$route" "$name" "$algo" "$rc" "$out/$name.$algo.time" <<'PY'
import json, os, sys
route, name, algo, rc, timing = sys.argv[1:]
wall, rss_kb = open(timing).read().split()[-2:]
rss = f"{int(rss_kb) / 1024:.0f} MB"
if not os.path.exists(route):
    print(f"| {name} | {algo} | {rc} | - | no route | - | - | - | - | - | - | - | - | - | - | {float(wall):.2f} s | {rss} |")
    sys.exit()
# Read a step at a time (route.json of a field-scale map is gigabytes): hcpp writes one key per
# line, the steps two levels in, so the steps' event, move and cell are read off their lines and
# the rest is loaded as JSON with the steps left out.
def read_route(path, on_step):
    head, in_steps, step, cell = [], False, {}, None
    with open(path) as f:
        for line in f:
            if not in_steps:
                if line.startswith(' "steps": [') and not line.startswith(' "steps": []'):
                    in_steps = True
                else:
                    head.append(line)
            elif line.startswith(" ]"):
                in_steps = False
                head.append(' "steps": []' + ("," if line.rstrip().endswith(",") else "") + "\n")
            elif cell is not None:
                if line.startswith("   ]"):
                    step["cell"], cell = cell, None
                else:
                    cell.append(int(line.strip().rstrip(",")))
            elif line.startswith('   "cell": ['):
                cell = []
            elif line.startswith('   "event": ') or line.startswith('   "move": '):
                key, value = line.strip().rstrip(",").split(": ")
                step[key.strip('"')] = value.strip('"')
            elif line.startswith("  }"):
                on_step(step)
                step = {}
    return json.loads("".join(head))
# A sortie that ends mid-pass: the next sortie's first sprayed cell continues the line of the
# last one sprayed before the trip home (the next cell along the last spraying move).
deltas = {"N": (-1, 0), "S": (1, 0), "E": (0, 1), "W": (0, -1), "NE": (-1, 1), "SE": (1, 1),
          "SW": (1, -1), "NW": (-1, -1)}
state = {"mid": 0, "last_cover": None, "resume": False}
def count_mid_pass(s):
    if s["event"] == "recharge":
        state["resume"] = state["last_cover"] is not None
    elif s["event"] == "cover":
        if state["resume"]:
            last = state["last_cover"]
            d, c = deltas[last["move"]], last["cell"]
            state["mid"] += s["cell"] == [c[0] + d[0], c[1] + d[1]]
            state["resume"] = False
        state["last_cover"] = s
r = read_route(route, count_mid_pass)
m = r["metrics"]
mid = state["mid"]
print(f"| {name} | {algo} | {rc} | {m['task_cells']} | {'yes' if m['complete'] else 'no'} "
      f"| {m['path_length']} | {m.get('manoeuvres', '-')} | {m['turns']} | {m['passes']} | {m['flight_time_s'] / 60:.1f} min "
      f"| {m['sorties']} | {mid} | {m['repeats']} ({100 * m['redundancy_rate']:.2f} %) "
      f"| {100 * m['transit_over_sprayed']:.2f} % | {m['priority_violations']} "
      f"| {float(wall):.2f} s | {rss} |")
PY
}

taskmap() {  # OUT.tif ARGS...: hcpp taskmap ARGS -o OUT.tif (kept between runs)
  local tif="$1"
  shift
  [ -f "$tif" ] || "$hcpp" taskmap "$@" -o "$tif" >"$tif.log" 2>&1
}

# The best single-heading boustrophedon of each region (8-connected same-level cells): the fewer
# of its row runs and its column runs, summed; the yardstick for a route's turns.
boustrophedon() {  # MAP(.tif|.map) ROUTE.json NAME
  local grid="$1"
  if [ "${1%.tif}" != "$1" ]; then
    grid="$out/$(basename "$1" .tif).asc"
    gdal_translate -q -of AAIGrid "$1" "$grid"
  fi
  python3 - "$grid" "$2" "$3" <<'PY'
import json, sys
path, route, name = sys.argv[1:]
lines = open(path).read().split("\n")
if path.endswith(".asc"):
    rows = [[int(v) for v in l.split()] for l in lines[5:] if l.strip()]
else:  # .map: digits are levels
    rows = [[int(ch) if ch.isdigit() else 0 for ch in l] for l in lines[1:] if l]
h, w = len(rows), len(rows[0])
seen = [[False] * w for _ in range(h)]
regions = passes = 0
for r0 in range(h):
    for c0 in range(w):
        k = rows[r0][c0]
        if not 1 <= k <= 5 or seen[r0][c0]:
            continue
        regions += 1
        cells, stack = [], [(r0, c0)]
        seen[r0][c0] = True
        while stack:
            r, c = stack.pop()
            cells.append((r, c))
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < h and 0 <= cc < w and not seen[rr][cc] and rows[rr][cc] == k:
                        seen[rr][cc] = True
                        stack.append((rr, cc))
        inside = set(cells)
        row_runs = sum((r, c - 1) not in inside for r, c in cells)
        col_runs = sum((r - 1, c) not in inside for r, c in cells)
        passes += min(row_runs, col_runs)
m = json.load(open(route))["metrics"]
# What no route flying each region in straight passes can go below: the U-turns inside the
# regions plus one manoeuvre per link between them (passes - 1 in all), and two per trip home
# between sorties (off the pass line towards home, onto the next pass after the take-off).
bound = passes - 1 + 2 * (m["sorties"] - 1)
turns = m["manoeuvres"]
print(f"| {name} | {regions} | {passes} | {m['sorties']} | {bound} | {m['passes']} | {turns} | "
      f"{turns / max(passes, 1):.2f} | {turns / max(bound, 1):.2f} |")
PY
}

sample="$root/sample_data/changchun_ccc.tif"
if [ "$mode" != "--scale-only" ]; then
  echo "### Real fields"
  echo
  header
  maps=()
  for f in "$root"/../shared/realdata/bigearthnet_s2l2a_farmland/*_DERIVED_stack20m_B02-B12.tif; do
    [ -e "$f" ] || { echo "(no ../shared/realdata: patches skipped)"; break; }
    name="$(basename "$f" _DERIVED_stack20m_B02-B12.tif)"
    taskmap "$out/$name.tif" "$f" --index cire --b5 4 --b8a 8 --quantiles
    maps+=("$name")
  done
  taskmap "$out/sample-11m.tif" "$sample" --aoi "$root/sample_data/field_boundary.geojson"
  taskmap "$out/parcel-11m.tif" "$sample" --aoi "$root/sample_data/parcel_boundary.geojson"
  maps+=(sample-11m parcel-11m)
  for name in "${maps[@]}"; do
    for algo in tsp swath; do plan_row "$name" "$out/$name.tif" "$algo"; done
  done
  # The parcel in one sortie: a battery and tank big enough that no trip home is needed.
  for algo in tsp swath; do
    plan_row "parcel-11m, one sortie" "$out/parcel-11m.tif" "$algo" --set uav.battery_wh=20000 \
      --set uav.tank_l=200
  done
  echo
  echo "Turns (a U-turn once) against the best single-heading boustrophedon of each region and"
  echo "against the bound that adds two per trip home (swath routes):"
  echo
  echo "| map | regions | boustrophedon passes B | sorties S | bound B - 1 + 2 (S - 1) | route passes | route turns | turns / B | turns / bound |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for name in "${maps[@]}"; do boustrophedon "$out/$name.tif" "$out/$name.swath.json" "$name"; done
  echo
  echo "### Scenario maps (--preset paper)"
  echo
  header
  for map in "$root"/sample_data/scenarios/*.map; do
    for algo in tsp swath; do plan_row "$(basename "$map" .map)" "$map" "$algo" --preset paper; done
  done
fi

if [ "$mode" != "--no-scale" ]; then
  echo
  echo "### Field scale"
  echo
  # Square blocks of the sample raster round its centre (125.40 E, 43.8092 N): 1 km and 2.15 km
  # (the size that gives about 150 000 task cells at 5 m).
  block() {  # NAME HALF_DEG_LON HALF_DEG_LAT
    python3 "$root/scripts/centre-block.py" "$out/$1.geojson" "$2" "$3"
  }
  block block-1km 0.006225 0.0045
  block block-2.15km 0.013385 0.009675
  taskmap "$out/block-1km-5m.tif" "$sample" --aoi "$out/block-1km.geojson" --cell-size 5
  taskmap "$out/block-2.15km-5m.tif" "$sample" --aoi "$out/block-2.15km.geojson" --cell-size 5
  # N x N cells of 5 m, three levels in 50-cell bands, the start in a non-task corner and a
  # station every 200 cells (1 km), as a sprayer on so large a block needs.
  synthetic() {  # N
    [ -f "$out/synthetic-$1.map" ] || python3 - "$out/synthetic-$1.map" "$1" <<'PY'
import sys
n = int(sys.argv[2])
with open(sys.argv[1], "w") as f:
    f.write("cell_size 5\n")
    for r in range(n):
        row = ["123"[((r // 50) + (c // 50)) % 3] for c in range(n)]
        if r < 15:
            row[:15] = "." * 15
        for c in range(100, n, 200):
            if r % 200 == 100:
                row[c] = "C"
        if r == 0:
            row[0] = "S"
        f.write("".join(row) + "\n")
PY
  }
  synthetic 1400
  synthetic 2000
  synthetic 3162
  synthetic 3200
  header
  # A 5 m swath, so that the block's missions may be written (hcpp export refuses missions whose
  # passes, one cell apart, would over- or under-spray); the routes do not depend on it.
  plan_row block-1km-5m "$out/block-1km-5m.tif" tsp --set uav.swath_m=5
  plan_row block-1km-5m "$out/block-1km-5m.tif" swath --set uav.swath_m=5
  # Mission size: one QGroundControl mission per sortie; the largest item count of each (printed
  # after the table).
  rm -f "$out/missions.txt"
  for algo in tsp swath; do
    mkdir -p "$out/missions-$algo" && rm -f "$out/missions-$algo"/*.plan
    "$hcpp" export "$out/block-1km-5m.$algo.json" -o "$out/missions-$algo/m.plan" >/dev/null 2>&1
    python3 - "$out/missions-$algo" "$algo" <<'PY'
import glob, json, sys
items = [len(json.load(open(p))["mission"]["items"]) for p in glob.glob(sys.argv[1] + "/*.plan")]
print(f"(block-1km-5m {sys.argv[2]}: {len(items)} missions, at most {max(items)} items, "
      f"{sum(items)} in all)")
PY
  done >>"$out/missions.txt"
  plan_row block-2.15km-5m "$out/block-2.15km-5m.tif" swath
  # tsp on the large block (the issue measured 6 min 13 s and 8.4 GB on its 2 km block).
  plan_row block-2.15km-5m "$out/block-2.15km-5m.tif" tsp
  plan_row synthetic-1400-limit5 "$out/synthetic-1400.map" swath --time-limit 5 --allow-incomplete
  plan_row synthetic-1400 "$out/synthetic-1400.map" swath
  plan_row synthetic-2000 "$out/synthetic-2000.map" swath
  # hcpp plan's limit is 10 000 000 task cells: the largest map it takes, and one just above
  # (refused at once, with the reason). The route of the first is about 3 GB.
  plan_row synthetic-3162 "$out/synthetic-3162.map" swath
  rm -f "$out/synthetic-3162.swath.json"
  plan_row synthetic-3200 "$out/synthetic-3200.map" swath
  echo
  tail -n 1 "$out/synthetic-3200.swath.log"
  cat "$out/missions.txt"
fi
