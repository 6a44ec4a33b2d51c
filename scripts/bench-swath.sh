#!/usr/bin/env bash
# The "Swath planner" tables of docs/benchmarks.md: `hcpp plan --algo swath` against `--algo tsp`
# on real fields (the BigEarthNet L2A patches of ../shared/realdata, the sample raster with its
# field boundary, the hand-drawn parcel), on the paper's scenario maps (--preset paper), and at
# field scale (1 km and 2.15 km blocks of the sample raster at 5 m, synthetic 1400 x 1400 and
# 2000 x 2000 maps).
# Each row: wall time and peak RSS from /usr/bin/time, the rest from the route's metrics.
# Usage: scripts/bench-swath.sh [hcpp] [--scale-only|--no-scale]
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${1:-$root/build/cli/hcpp}"
mode="${2:-all}"
out="${TMPDIR:-/tmp}/hcpp-bench-swath"
mkdir -p "$out"

header() {
  echo "| map | planner | exit | task cells | complete | steps | turns | passes | flight time | sorties | repeats (redundancy) | transit over sprayed | priority violations | plan wall | peak RSS |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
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
    print(f"| {name} | {algo} | {rc} | - | no route | - | - | - | - | - | - | - | - | {float(wall):.2f} s | {rss} |")
    sys.exit()
m = json.load(open(route))["metrics"]
print(f"| {name} | {algo} | {rc} | {m['task_cells']} | {'yes' if m['complete'] else 'no'} "
      f"| {m['path_length']} | {m['turns']} | {m['passes']} | {m['flight_time_s'] / 60:.1f} min "
      f"| {m['sorties']} | {m['repeats']} ({100 * m['redundancy_rate']:.2f} %) "
      f"| {100 * m['transit_over_sprayed']:.2f} % | {m['priority_violations']} "
      f"| {float(wall):.2f} s | {rss} |")
PY
}

taskmap() {  # OUT.tif ARGS...: hcpp taskmap ARGS -o OUT.tif (kept between runs)
  local tif="$1"
  shift
  [ -f "$tif" ] || "$hcpp" taskmap "$@" -o "$tif" >"$tif.log" 2>&1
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
    python3 - "$out/$1.geojson" "$2" "$3" <<'PY'
import json, sys
path, dx, dy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
x, y = 125.40, 43.8092
ring = [[x - dx, y - dy], [x + dx, y - dy], [x + dx, y + dy], [x - dx, y + dy], [x - dx, y - dy]]
json.dump({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
           "geometry": {"type": "Polygon", "coordinates": [ring]}}]}, open(path, "w"))
PY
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
  header
  plan_row block-1km-5m "$out/block-1km-5m.tif" tsp
  plan_row block-1km-5m "$out/block-1km-5m.tif" swath
  plan_row block-2.15km-5m "$out/block-2.15km-5m.tif" swath
  # tsp on the large block (the issue measured 6 min 13 s and 8.4 GB on its 2 km block).
  plan_row block-2.15km-5m "$out/block-2.15km-5m.tif" tsp
  plan_row synthetic-1400-limit5 "$out/synthetic-1400.map" swath --time-limit 5 --allow-incomplete
  plan_row synthetic-1400 "$out/synthetic-1400.map" swath
  # Above hcpp plan's limit (2 000 000 task cells): refused at once, with the reason.
  plan_row synthetic-2000 "$out/synthetic-2000.map" swath
  tail -n 1 "$out/synthetic-2000.swath.log"
fi
