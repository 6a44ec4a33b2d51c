#!/usr/bin/env bash
# The uav.auto_load table of docs/benchmarks.md ("Loading less than a tank"): each field planned
# with a full tank and with the load search, swath and tsp (swath only on the 2.15 km block),
# physical UAV. Fields: the sample raster's field and parcel at the default cell size, a
# BigEarthNet patch (when ../shared/realdata is there) and 1 km / 2.15 km blocks of the sample
# raster at 5 m (as scripts/bench-swath.sh makes them). About 5 minutes on the 2-core machine.
#
# Usage: scripts/bench-load.sh [OUT_DIR]
# Environment: HCPP (default build/cli/hcpp).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${HCPP:-$root/build/cli/hcpp}"
out="${1:-$root/build/bench-load}"
mkdir -p "$out"
data="$root/sample_data"
sample="$data/changchun_ccc.tif"

"$hcpp" taskmap "$sample" --aoi "$data/field_boundary.geojson" -o "$out/field.tif" >/dev/null
"$hcpp" taskmap "$sample" --aoi "$data/parcel_boundary.geojson" -o "$out/parcel.tif" >/dev/null
maps=(field parcel)
patch="$root/../shared/realdata/bigearthnet_s2l2a_farmland/S2A_MSIL2A_20170617T113321_36_85_DERIVED_stack20m_B02-B12.tif"
if [ -f "$patch" ]; then
  "$hcpp" taskmap "$patch" --index cire --b5 4 --b8a 8 --quantiles -o "$out/patch.tif" >/dev/null
  maps+=(patch)
fi
# Square blocks round the raster's centre, as in scripts/bench-swath.sh.
block() {  # NAME HALF_DEG_LON HALF_DEG_LAT
  python3 "$root/scripts/centre-block.py" "$out/$1.geojson" "$2" "$3"
  "$hcpp" taskmap "$sample" --aoi "$out/$1.geojson" --cell-size 5 -o "$out/$1.tif" >/dev/null
}
block block-1km 0.006225 0.0045
block block-2.15km 0.013385 0.009675
maps+=(block-1km block-2.15km)

echo "| field | planner | full tank | auto_load | chosen load | plans | plan wall |"
echo "|---|---|---|---|---|---|---|"
for name in "${maps[@]}"; do
  algos=(swath tsp)
  [ "$name" = block-2.15km ] && algos=(swath)
  for algo in "${algos[@]}"; do
    "$hcpp" plan "$out/$name.tif" --algo "$algo" -o "$out/$name.$algo.full.json" \
      >/dev/null 2>&1
    start=$(date +%s%N)
    "$hcpp" plan "$out/$name.tif" --algo "$algo" --set uav.auto_load=true \
      -o "$out/$name.$algo.auto.json" >/dev/null 2>"$out/$name.$algo.auto.err"
    wall=$(( ($(date +%s%N) - start) / 1000000 ))  # ms
    plans=$(grep -c "load search: .*:" "$out/$name.$algo.auto.err" || true)
    python3 - "$name" "$algo" "$out/$name.$algo.full.json" "$out/$name.$algo.auto.json" \
      "$plans" "$wall" <<'PY'
import json, sys
name, algo, full_path, auto_path, plans, wall = sys.argv[1:]
full, auto = json.load(open(full_path)), json.load(open(auto_path))
f, a = full["metrics"]["flight_time_s"] / 60, auto["metrics"]["flight_time_s"] / 60
uav = auto["settings"]["uav"]
load = uav["load_l"] if uav["load_l"] > 0 else uav["tank_l"]
print(f"| {name} ({full['metrics']['task_cells']} task cells) | {algo} | {f:.1f} min | "
      f"{a:.1f} min ({100 * (a - f) / f:+.1f} %) | {load:g} L | {plans} | {int(wall) / 1000:.1f} s |")
PY
  done
done
