#!/usr/bin/env bash
# Benchmark of `--index ccc` (docs/benchmarks.md, "CCC from L2A bands (issue 18)"):
#   1. the 5 BigEarthNet L2A patches of ../shared/realdata: CCC value range, share of invalid
#      pixels and the agreement of the CCC task map's levels with the CIred-edge task map's of
#      the same patch (both by quantiles, 20 m cells = the 20 m pixels). The patches carry no
#      angle metadata: the sun angles are computed from each product's acquisition time and the
#      patch centre (NOAA solar-position formulas below), the view angles are a near-nadir
#      assumption (zenith 5, azimuth 105 degrees), all given with --sun-*/--view-* options.
#   2. speed and peak RSS on a synthetic full 20 m tile, 5490 x 5490 pixels x 8 bands (UInt16),
#      tiled from the five patches' stacks, under /usr/bin/time -v.
#
#   scripts/bench-ccc.sh [SL2P_DIR] [all|real|speed|jp2]
#     SL2P_DIR default ../shared/snap-biophysical/3_0; HCPP_BUILD_DIR picks the build,
#     HCPP_BENCH_DIR keeps the work folder.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${HCPP_BUILD_DIR:-$root/build}"
sl2p="${1:-$root/../shared/snap-biophysical/3_0}"
part="${2:-all}"
real="$root/../shared/realdata/bigearthnet_s2l2a_farmland"
hcpp="$build_dir/cli/hcpp"
[ -x "$hcpp" ] || { echo "bench-ccc: $hcpp not built; run scripts/build.sh" >&2; exit 1; }
[ -d "$sl2p" ] || { echo "bench-ccc: no SL2P coefficients at $sl2p" >&2; exit 1; }
[ -d "$real" ] || { echo "bench-ccc: no BigEarthNet patches at $real" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "bench-ccc: /usr/bin/time missing (apt-get install time)" >&2; exit 1; }
work="${HCPP_BENCH_DIR:-$(mktemp -d /tmp/hcpp-bench-ccc.XXXXXX)}"
mkdir -p "$work"
[ -n "${HCPP_BENCH_DIR:-}" ] || trap 'rm -rf "$work"' EXIT
view_zenith=5
view_azimuth=105

# Sun zenith and azimuth (degrees) at a UTC time and place: NOAA's solar-position formulas
# (the fractional-year series for declination and the equation of time).
sun_angles() {  # YYYYMMDDTHHMMSS LON LAT
  python3 - "$@" <<'PY'
import math, sys
t, lon, lat = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
import datetime as dt
when = dt.datetime.strptime(t, "%Y%m%dT%H%M%S")
doy = when.timetuple().tm_yday
hour = when.hour + when.minute / 60 + when.second / 3600
g = 2 * math.pi / 365 * (doy - 1 + (hour - 12) / 24)
eqtime = 229.18 * (0.000075 + 0.001868 * math.cos(g) - 0.032077 * math.sin(g)
                   - 0.014615 * math.cos(2 * g) - 0.040849 * math.sin(2 * g))
decl = (0.006918 - 0.399912 * math.cos(g) + 0.070257 * math.sin(g) - 0.006758 * math.cos(2 * g)
        + 0.000907 * math.sin(2 * g) - 0.002697 * math.cos(3 * g) + 0.00148 * math.sin(3 * g))
tst = hour * 60 + eqtime + 4 * lon
ha = math.radians(tst / 4 - 180)
phi = math.radians(lat)
cosz = math.sin(phi) * math.sin(decl) + math.cos(phi) * math.cos(decl) * math.cos(ha)
zen = math.acos(max(-1, min(1, cosz)))
az = math.degrees(math.atan2(math.sin(ha), math.cos(ha) * math.sin(phi) - math.tan(decl) * math.cos(phi))) + 180
print(f"{math.degrees(zen):.2f} {az % 360:.2f}")
PY
}

# Cell codes of a task-map GeoTIFF as text rows (AAIGrid), for the comparison below.
codes() { gdal_translate -q -of AAIGrid "$1" "$2"; }

if [ "$part" != speed ]; then
echo "== 1. BigEarthNet L2A patches (20 m cells; view zenith $view_zenith, azimuth $view_azimuth assumed)"
printf '| patch | sun zenith / azimuth | CCC range, ug/cm^2 (mean) | invalid pixels | CCC levels (1/2/3) | CIre levels | same level | within one level | keep: range (mean) | keep: same level | keep: within one |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|\n'
for stack in "$real"/*_DERIVED_stack20m_B02-B12.tif; do
  name=$(basename "$stack" _DERIVED_stack20m_B02-B12.tif)
  when=$(echo "$name" | sed -E 's/^S2[AB]_MSIL2A_([0-9]{8}T[0-9]{6})_.*/\1/')
  read -r lon lat < <(gdalinfo -json "$stack" | python3 -c '
import json, sys
c = json.load(sys.stdin)["wgs84Extent"]["coordinates"][0]
print(sum(p[0] for p in c[:4]) / 4, sum(p[1] for p in c[:4]) / 4)')
  read -r sz sa < <(sun_angles "$when" "$lon" "$lat")
  "$hcpp" taskmap "$stack" --index ccc --sl2p "$sl2p" --sun-zenith "$sz" --sun-azimuth "$sa" \
    --view-zenith $view_zenith --view-azimuth $view_azimuth --cell-size 20 --no-qml \
    -o "$work/$name-ccc.tif" >"$work/$name-ccc.log"
  "$hcpp" taskmap "$stack" --index ccc --sl2p "$sl2p" --sun-zenith "$sz" --sun-azimuth "$sa" \
    --view-zenith $view_zenith --view-azimuth $view_azimuth --cell-size 20 --no-qml \
    --ccc-domain keep -o "$work/$name-keep.tif" >"$work/$name-keep.log"
  "$hcpp" taskmap "$stack" --index cire --b5 4 --b8a 8 --quantiles --cell-size 20 --no-qml \
    -o "$work/$name-cire.tif" >"$work/$name-cire.log"
  codes "$work/$name-keep.tif" "$work/$name-keep.asc"
  gdalinfo -json -mdd HCPP_METADATA "$work/$name-keep.tif" >"$work/$name-keep.json"
  codes "$work/$name-ccc.tif" "$work/$name-ccc.asc"
  codes "$work/$name-cire.tif" "$work/$name-cire.asc"
  gdalinfo -json -mdd HCPP_METADATA "$work/$name-ccc.tif" >"$work/$name-ccc.json"
  python3 - "$work/$name" "$sz" "$sa" <<'PY'
import json, sys
base, sz, sa = sys.argv[1], sys.argv[2], sys.argv[3]
def grid(path):
    lines = open(path).read().split("\n")
    head = {}
    rows = []
    for line in lines:
        parts = line.split()
        if not parts:
            continue
        if parts[0].isalpha():
            head[parts[0].lower()] = float(parts[1])
        else:
            rows.append([int(float(v)) for v in parts])
    return head, rows
hb, b = grid(base + "-cire.asc")
levels = lambda rows: [sum(v == k for r in rows for v in r) for k in (1, 2, 3)]
def agreement(which):
  ha, a = grid(base + "-" + which + ".asc")
  # The two maps may be trimmed differently (invalid CCC pixels at an edge): align by origin.
  dx = round((ha["xllcorner"] - hb["xllcorner"]) / ha["cellsize"])
  dy = round((hb["yllcorner"] + hb["nrows"] * hb["cellsize"] - ha["yllcorner"] - ha["nrows"] * ha["cellsize"]) / ha["cellsize"])
  same = near = both = 0
  for r, row in enumerate(a):
      for c, va in enumerate(row):
          rb, cb = r + dy, c + dx
          if not (0 <= rb < len(b) and 0 <= cb < len(b[0])):
              continue
          vb = b[rb][cb]
          if 1 <= va <= 3 and 1 <= vb <= 3:
              both += 1
              same += va == vb
              near += abs(va - vb) <= 1
  return a, same, near, both
pct = lambda n, both: f"{100 * n / both:.1f} %" if both else "-"
a, same, near, both = agreement("ccc")
k, ksame, knear, kboth = agreement("keep")
meta = json.load(open(base + "-ccc.json"))["metadata"]["HCPP_METADATA"]
kmeta = json.load(open(base + "-keep.json"))["metadata"]["HCPP_METADATA"]
la, lb = levels(a), levels(b)
inv = f'{meta["ccc_invalid_pixels"]} of {meta["ccc_pixels"]} ({100 * float(meta["ccc_invalid_share"]):.1f} %)'
name = base.rsplit("/", 1)[1]
print(f'| {name} | {sz} / {sa} | {float(meta["ccc_min"]):.1f}-{float(meta["ccc_max"]):.1f} ({float(meta["ccc_mean"]):.1f}) | {inv} | {"/".join(map(str, la))} | {"/".join(map(str, lb))} | {pct(same, both)} | {pct(near, both)} | {float(kmeta["ccc_min"]):.1f}-{float(kmeta["ccc_max"]):.1f} ({float(kmeta["ccc_mean"]):.1f}) | {pct(ksame, kboth)} | {pct(knear, kboth)} |')
print(f'  {name}: thresholds {meta["thresholds"]}; invalid: {meta["ccc_invalid_out_of_range"]} out of range, {meta["ccc_invalid_outside_hull"]} outside the hull, {meta["ccc_invalid_output_too_low"]}/{meta["ccc_invalid_output_too_high"]} too low/high, {meta["ccc_invalid_nodata"]} no data', file=sys.stderr)
PY
done

fi
[ "$part" = real ] && exit 0
if [ "$part" != jp2 ] || [ ! -f "$work/tile.tif" ]; then
echo
echo "== 2. Speed: synthetic 5490 x 5490 x 8-band UInt16 tile"
# 92 x 92 copies of the five patches (60 x 60 pixels each) in one VRT, cut to 5490 x 5490.
python3 - "$real" "$work/tile.vrt" <<'PY'
import glob, sys
real, out = sys.argv[1], sys.argv[2]
stacks = sorted(glob.glob(real + "/*_DERIVED_stack20m_B02-B12.tif"))
bands = [2, 3, 4, 5, 6, 8, 9, 10]  # B03 B04 B05 B06 B07 B8A B11 B12 of the B02-B12 stacks
names = ["B03", "B04", "B05", "B06", "B07", "B8A", "B11", "B12"]
n, side = 92, 60
size = 5490
x = []
x.append(f'<VRTDataset rasterXSize="{size}" rasterYSize="{size}">')
x.append('<SRS>EPSG:32629</SRS><GeoTransform>500000, 20, 0, 5900000, 0, -20</GeoTransform>')
for i, (band, name) in enumerate(zip(bands, names)):
    x.append(f'<VRTRasterBand dataType="UInt16" band="{i + 1}"><Description>{name}</Description>')
    for r in range(n):
        for c in range(n):
            s = stacks[(r * 7 + c * 3) % len(stacks)]
            x.append(f'<SimpleSource><SourceFilename>{s}</SourceFilename><SourceBand>{band}</SourceBand>'
                     f'<SrcRect xOff="0" yOff="0" xSize="{side}" ySize="{side}"/>'
                     f'<DstRect xOff="{c * side}" yOff="{r * side}" xSize="{side}" ySize="{side}"/></SimpleSource>')
    x.append('</VRTRasterBand>')
x.append('</VRTDataset>')
open(out, "w").write("\n".join(x))
PY
gdal_translate -q -co TILED=YES -co INTERLEAVE=BAND "$work/tile.vrt" "$work/tile.tif"
rm -f "$work/tile.vrt"
fi

measure() {
  local label="$1"
  shift
  /usr/bin/time -v "$@" >"$work/$label.out" 2>"$work/$label.time" || {
    cat "$work/$label.out" "$work/$label.time" >&2
    exit 1
  }
  local wall rss
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/$label.time" |
    awk -F: '{ if (NF == 3) print $1*3600 + $2*60 + $3; else print $1*60 + $2 }')
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$work/$label.time")
  user=$(awk -F': ' '/User time/ {print $2}' "$work/$label.time")
  printf '%-30s wall %7.2f s   user %7.2f s   peak RSS %6s MiB\n' "$label" "$wall" "$user" "$rss"
}
sync
ccc_args=(--index ccc --sl2p "$sl2p" --satellite S2A --sun-zenith 35 --sun-azimuth 160
  --view-zenith $view_zenith --view-azimuth $view_azimuth --no-qml)
if [ "$part" != jp2 ]; then
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
measure "ccc taskmap, 20 m cells" "$hcpp" taskmap "$work/tile.tif" "${ccc_args[@]}" \
  --cell-size 20 -o "$work/tile-ccc20.tif"
# Coarse cells: the warp is cheap, so this is mostly the CCC itself (reading 8 bands, the network).
measure "ccc taskmap, 100 m cells" "$hcpp" taskmap "$work/tile.tif" "${ccc_args[@]}" \
  --cell-size 100 -o "$work/tile-ccc100.tif"
measure "ccc taskmap, 11 m cells" "$hcpp" taskmap "$work/tile.tif" "${ccc_args[@]}" \
  -o "$work/tile-ccc11.tif"
measure "cire taskmap, 20 m cells" "$hcpp" taskmap "$work/tile.tif" --index cire --b5 3 \
  --b8a 6 --quantiles --cell-size 20 --no-qml -o "$work/tile-cire20.tif"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
sed -n '1,4p' "$work/ccc taskmap, 20 m cells.out"
fi

# 3. The same tile as eight lossless JPEG2000 band files (what a SAFE's R20m folder holds):
# the JPEG2000 decoding is then most of the work.
if [ "$part" = all ] || [ "$part" = jp2 ]; then
  echo
  echo "== 3. The tile as eight lossless JPEG2000 files"
  jp2_args=()
  i=1
  for b in B03:b3 B04:b4 B05:b5 B06:b6 B07:b7 B8A:b8a B11:b11 B12:b12; do
    file="$work/T29XXX_20170617T113321_${b%%:*}_20m.jp2"
    [ -f "$file" ] || gdal_translate -q -b $i -of JP2OpenJPEG -co REVERSIBLE=YES -co QUALITY=100 \
      "$work/tile.tif" "$file"
    jp2_args+=("--${b#*:}" "$file")
    i=$((i + 1))
  done
  echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  measure "ccc taskmap, jp2, 20 m cells" "$hcpp" taskmap "${jp2_args[@]}" "${ccc_args[@]}" \
    --cell-size 20 -o "$work/tile-jp2-ccc20.tif"
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
fi
