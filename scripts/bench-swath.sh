#!/usr/bin/env bash
# The "Swath planner" tables of docs/benchmarks.md: `hcpp plan --algo swath` against `--algo tsp`
# on real fields (the BigEarthNet L2A patches of ../shared/realdata, the sample raster with its
# field boundary, the hand-drawn parcel), on the paper's scenario maps (--preset paper), and at
# field scale (1 km and 2 km blocks of the sample raster at 5 m, a synthetic 2000 x 2000 map).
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
  # Square blocks of the sample raster round its centre (125.40 E, 43.8092 N): 1 km and 2 km.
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
  block block-2km 0.01245 0.009
  taskmap "$out/block-1km-5m.tif" "$sample" --aoi "$out/block-1km.geojson" --cell-size 5
  taskmap "$out/block-2km-5m.tif" "$sample" --aoi "$out/block-2km.geojson" --cell-size 5
  # 2000 x 2000 cells, three levels in 50-cell bands, a start and home base in the corner.
  [ -f "$out/synthetic-2000.map" ] || python3 - "$out/synthetic-2000.map" <<'PY'
import sys
n = 2000
with open(sys.argv[1], "w") as f:
    f.write("cell_size 5\n")
    for r in range(n):
        row = "".join("123"[((r // 50) + (c // 50)) % 3] for c in range(n))
        if r < 15:
            row = "." * 15 + row[15:]  # a non-task corner for the home base
        if r == 0:
            row = "B" + row[1:]
        f.write(row + "\n")
PY
  header
  plan_row block-1km-5m "$out/block-1km-5m.tif" tsp
  plan_row block-1km-5m "$out/block-1km-5m.tif" swath
  plan_row block-2km-5m "$out/block-2km-5m.tif" swath
  # tsp on the 2 km block: the issue measured 6 min 13 s and 8.4 GB; bounded here by a limit.
  plan_row block-2km-5m "$out/block-2km-5m.tif" tsp --time-limit 60 --allow-incomplete
  plan_row synthetic-2000-limit5 "$out/synthetic-2000.map" swath --time-limit 5 --allow-incomplete
  if [ "${HCPP_BENCH_FULL_2000:-0}" = 1 ]; then
    plan_row synthetic-2000 "$out/synthetic-2000.map" swath
  fi
fi
