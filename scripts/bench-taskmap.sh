#!/usr/bin/env bash
# Benchmark of `hcpp taskmap` (docs/benchmarks.md, "taskmap (geo)"): a synthetic 10000 x 10000
# Float32 CCC raster in EPSG:4326 (~20 m pixels) to a 20 m UTM task map, timed side by side with
# the warp alone, `gdalwarp -t_srs EPSG:32651 -tr 20 20 -r average`, the lower bound of what
# taskmap must do. Reports wall time and peak RSS from /usr/bin/time -v.
#
#   scripts/bench-taskmap.sh [N]      (N x N pixels, default 10000; HCPP_BUILD_DIR picks the build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${HCPP_BUILD_DIR:-$root/build}"
n="${1:-10000}"
work="${HCPP_BENCH_DIR:-$(mktemp -d /tmp/hcpp-bench-taskmap.XXXXXX)}"
mkdir -p "$work"
trap 'rm -rf "$work"' EXIT

hcpp="$build_dir/cli/hcpp"
maker="$build_dir/geo/hcpp_make_sample_data"
for exe in "$hcpp" "$maker"; do
  [ -x "$exe" ] || { echo "bench-taskmap: $exe not built; run scripts/build.sh" >&2; exit 1; }
done
[ -x /usr/bin/time ] || { echo "bench-taskmap: /usr/bin/time missing (apt-get install time)" >&2; exit 1; }

echo "bench-taskmap: writing a ${n}x${n} Float32 EPSG:4326 raster to $work/ccc.tif"
"$maker" --bench-raster "$work/ccc.tif" "$n"

# Runs a command under /usr/bin/time -v and prints "label: wall S s, peak RSS M MiB".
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
  printf '%-28s wall %8.2f s   peak RSS %6s MiB\n' "$label" "$wall" "$rss"
}

run_all() {
  local tag="$1"
  measure "gdalwarp$tag" gdalwarp -q -overwrite -t_srs EPSG:32651 -tr 20 20 -r average \
    "$work/ccc.tif" "$work/warp.tif"
  measure "gdalwarp-threads$tag" gdalwarp -q -overwrite -multi -wo NUM_THREADS=ALL_CPUS \
    -t_srs EPSG:32651 -tr 20 20 -r average "$work/ccc.tif" "$work/warp2.tif"
  measure "hcpp-taskmap$tag" "$hcpp" taskmap "$work/ccc.tif" -o "$work/taskmap.tif" \
    --crs EPSG:32651 --cell-size 20 --no-qml
}
sync
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
run_all ""
# Much of both tools' system time is first-touch page faults on their buffers (taskmap: the byte
# grids, GDAL's block cache and the writer's copy, ~800 MB); transparent huge pages for malloc
# (glibc >= 2.35) remove most of them. Measured for both tools alike.
export GLIBC_TUNABLES=glibc.malloc.hugetlb=1
run_all "+thp"
unset GLIBC_TUNABLES
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
cat "$work/hcpp-taskmap.out"
echo "bench-taskmap: $(nproc) CPUs, GDAL $(gdal-config --version)"
