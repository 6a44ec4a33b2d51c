#!/usr/bin/env bash
# The "Real units" table of docs/benchmarks.md: `hcpp run --algo tsp` with the physical UAV on the
# BigEarthNet L2A patches of ../shared/realdata and on the sample raster with its field boundary
# (default cell size and 40 m), one markdown row each. Usage: scripts/bench-real-units.sh [hcpp]
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
hcpp="${1:-$root/build/cli/hcpp}"
out="${TMPDIR:-/tmp}/hcpp-bench-real-units"
rm -rf "$out" && mkdir -p "$out"
row() {  # NAME ARGS...: runs hcpp run ARGS -o $out/NAME and prints the row
  local name="$1"; shift
  local start end rc
  start=$(date +%s.%N)
  "$hcpp" run "$@" --algo tsp -o "$out/$name" >"$out/$name.log" 2>&1
  rc=$?
  end=$(date +%s.%N)
  # Sprayed length outside the field boundary, in metres (SpatiaLite through GDAL's SQLite
  # dialect), for the runs that have one.
  local outside="-"
  local aoi=""
  for ((i = 1; i <= $#; i++)); do [ "${!i}" = "--aoi" ] && { j=$((i + 1)); aoi="${!j}"; }; done
  if [ -n "$aoi" ] && [ -f "$out/$name/route.geojson" ]; then
    local crs
    crs=$(gdalsrsinfo -o epsg "$out/$name/taskmap.tif" 2>/dev/null | grep -m1 EPSG)
    ogr2ogr -f GPKG "$out/$name.gpkg" "$out/$name/route.geojson" -nln route -t_srs "$crs" \
      -where "spray=1" 2>/dev/null
    ogr2ogr -f GPKG -update "$out/$name.gpkg" "$aoi" -nln aoi -t_srs "$crs" 2>/dev/null
    outside=$(ogrinfo "$out/$name.gpkg" -dialect sqlite -sql "select sum(ST_Length(ST_Difference(r.geom, (select ST_Union(geom) from aoi)))) as m from route r" 2>/dev/null | awk -F'= ' '/ m \(Real\)/ {printf "%.1f m", $2}')
  fi
  python3 - "$out/$name" "$name" "$rc" "$(echo "$end - $start" | bc)" "$outside" <<'PY'
import glob, json, os, sys
d, name, rc, wall, outside = sys.argv[1:]
r = json.load(open(os.path.join(d, "route.json")))
m = r["metrics"]
plans = glob.glob(os.path.join(d, "*sortie*.plan"))
items = max((len(json.load(open(p))["mission"]["items"]) for p in plans), default=0)
low = min((s["battery"] for s in r["steps"]), default=0)
print(f"| {name} | {rc} | {m['task_cells']} | {'yes' if m['complete'] else 'no'} | {m['sorties']} "
      f"| {m['flight_time_s'] / 60:.1f} min | {m['sprayed_l']:.1f} L | {m['path_length']} "
      f"| {items} ({len(plans)} files) | {low:.1f} Wh | {outside} | {float(wall):.2f} s |")
PY
}
echo "| input | exit | task cells | complete | sorties | flight time | sprayed | path length (steps) | max items per sortie mission (files) | lowest battery | sprayed outside the AOI | wall |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for f in "$root"/../shared/realdata/bigearthnet_s2l2a_farmland/*_DERIVED_stack20m_B02-B12.tif; do
  [ -e "$f" ] || { echo "(no ../shared/realdata: patches skipped)"; break; }
  row "$(basename "$f" _DERIVED_stack20m_B02-B12.tif)" "$f" --index cire --b5 4 --b8a 8 --quantiles
done
row "sample, 11 m" "$root/sample_data/changchun_ccc.tif" --aoi "$root/sample_data/field_boundary.geojson"
# (hcpp run refuses cells off the swath: a UAV with a 40 m swath.)
row "sample, 40 m" "$root/sample_data/changchun_ccc.tif" --aoi "$root/sample_data/field_boundary.geojson" --cell-size 40 --set uav.swath_m=40
row "parcel, 11 m" "$root/sample_data/changchun_ccc.tif" --aoi "$root/sample_data/parcel_boundary.geojson"
