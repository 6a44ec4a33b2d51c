#!/usr/bin/env python3
"""What a mission sprays, against the ground it should spray (docs/benchmarks.md, "Footprint").

Usage: scripts/mission-footprint.py TASKMAP.tif SWATH_M PLAN [PLAN ...]
       (PLAN: QGroundControl .plan files of `hcpp export ROUTE -o m/m.plan`, --set
       export.spray_command=sprayer, one file for the whole route or one per sortie)

The boom is modelled as a bar SWATH_M wide, square to the heading, carried along every stretch
flown with the sprayer on (flat ends: the valve opens and closes on the line); where the flight
bends with the sprayer on, the bar pivots round the waypoint, so the outer wedge of the bend is
sprayed once and the inner side twice. The ground is sampled SUB x SUB times per cell (SUB 10,
HCPP_FOOTPRINT_SUB to change). The target is every task cell, cut to the task map's field
boundary (its `aoi_wkt` metadata) where it records one. Prints the target area, the shares of it
left unsprayed and sprayed two or more times, and the area sprayed outside it.

Only the GDAL command-line tools are needed (gdalinfo, gdal_translate, gdaltransform), no Python
GDAL bindings: the rasterising is by hand, a few lines of geometry per stretch.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

SUB = int(os.environ.get("HCPP_FOOTPRINT_SUB", "10"))


def run(args, stdin=None):
    return subprocess.run(args, input=stdin, capture_output=True, text=True, check=True).stdout


def task_cells(taskmap):
    with tempfile.TemporaryDirectory() as tmp:
        asc = os.path.join(tmp, "map.asc")
        run(["gdal_translate", "-q", "-of", "AAIGrid", taskmap, asc])
        rows = []
        for line in open(asc):
            parts = line.split()
            if parts and not parts[0][0].isalpha():
                rows.append([int(float(v)) for v in parts])
    return rows


def boundary_rings(wkt, gt):
    """The boundary's rings in pixel coordinates (col, row); even-odd filling of all of them
    gives the polygon, holes included."""
    rings = []
    for ring in re.findall(r"\(([^()]+)\)", wkt):
        pts = []
        for pair in ring.split(","):
            x, y = map(float, pair.split()[:2])
            pts.append(((x - gt[0]) / gt[1], (y - gt[3]) / gt[5]))
        rings.append(pts)
    return rings


def inside_spans(rings, y):
    """Sorted x where the horizontal line at y crosses the rings (even-odd)."""
    xs = []
    for ring in rings:
        for (x0, y0), (x1, y1) in zip(ring, ring[1:] + ring[:1]):
            if (y0 <= y) != (y1 <= y):
                xs.append(x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    xs.sort()
    return list(zip(xs[0::2], xs[1::2]))


def spray_lines(plans):
    """Spray-on polylines, in lon/lat, from the missions' items in order."""
    lines = []
    for path in plans:
        items = json.load(open(path))["mission"]["items"]
        spraying = False
        last = None
        for item in items:
            cmd = item.get("command")
            if cmd == 216:
                on = item["params"][0] > 0.5
                if on and not spraying:
                    lines.append([last] if last else [])
                spraying = on
            elif cmd in (16, 21, 22):
                lat, lon = item["params"][4], item["params"][5]
                last = (lon, lat)
                if spraying:
                    lines[-1].append(last)
            elif cmd in (183, 187):
                sys.exit(f"{path}: export with --set export.spray_command=sprayer to measure it")
    return [l for l in lines if len(l) >= 2]


def main(taskmap, swath_m, plans):
    info = json.loads(run(["gdalinfo", "-json", taskmap]))
    gt = info["geoTransform"]
    cell_m = abs(gt[1])
    half = swath_m / cell_m / 2 * SUB  # the bar's half-width in samples
    grid = task_cells(taskmap)
    rows, cols = len(grid), len(grid[0])
    W, H = cols * SUB, rows * SUB
    target = bytearray(W * H)
    for r in range(rows):
        for c in range(cols):
            if 1 <= grid[r][c] < 250:
                for sr in range(r * SUB, (r + 1) * SUB):
                    target[sr * W + c * SUB:sr * W + (c + 1) * SUB] = b"\x01" * SUB
    wkt = (info.get("metadata", {}).get("", {}) or {}).get("aoi_wkt")
    if wkt:
        rings = boundary_rings(wkt, gt)
        for sr in range(H):
            y = (sr + 0.5) / SUB
            keep = bytearray(W)
            for x0, x1 in inside_spans(rings, y):
                a = max(0, math.ceil(x0 * SUB - 0.5))
                b = min(W, math.floor(x1 * SUB - 0.5) + 1)
                if b > a:
                    keep[a:b] = b"\x01" * (b - a)
            row = target[sr * W:(sr + 1) * W]
            target[sr * W:(sr + 1) * W] = bytes(t & k for t, k in zip(row, keep))

    lines = spray_lines(plans)
    if not lines:
        sys.exit("mission-footprint.py: the missions switch the sprayer on nowhere (exported with "
                 "--set export.spray_command=sprayer?)")
    srs = info["coordinateSystem"]["wkt"]
    with tempfile.NamedTemporaryFile("w", suffix=".wkt", delete=False) as f:
        f.write(srs)
        srs_file = f.name
    flat = [p for l in lines for p in l]
    out = run(["gdaltransform", "-s_srs", "+proj=longlat +datum=WGS84 +no_defs", "-t_srs", srs_file,
               "-output_xy"], "\n".join(f"{lon!r} {lat!r}" for lon, lat in flat) + "\n")
    os.unlink(srs_file)
    xy = [tuple(map(float, l.split()[:2])) for l in out.strip().split("\n")]
    # Samples, in units of samples: sample (i, j) has its centre at (i + 0.5, j + 0.5).
    px = [((x - gt[0]) / gt[1] * SUB, (y - gt[3]) / gt[5] * SUB) for x, y in xy]
    dose = bytearray(W * H)

    def stamp(mask_of, x0, x1, y0, y1):
        for sy in range(max(0, int(y0)), min(H, int(math.ceil(y1)))):
            for sx in range(max(0, int(x0)), min(W, int(math.ceil(x1)))):
                if mask_of(sx + 0.5, sy + 0.5) and dose[sy * W + sx] < 255:
                    dose[sy * W + sx] += 1

    def in_bar(a, b):
        dx, dy = b[0] - a[0], b[1] - a[1]
        length2 = dx * dx + dy * dy

        def inside(x, y):
            t = ((x - a[0]) * dx + (y - a[1]) * dy) / length2
            return 0 <= t < 1 and abs((x - a[0]) * dy - (y - a[1]) * dx) <= half * math.sqrt(length2)
        return inside

    k = 0
    for line in lines:
        pts = px[k:k + len(line)]
        k += len(line)
        pts = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
        bars = [in_bar(a, b) for a, b in zip(pts, pts[1:])]
        for (a, b), inside in zip(zip(pts, pts[1:]), bars):
            stamp(inside, min(a[0], b[0]) - half, max(a[0], b[0]) + half,
                  min(a[1], b[1]) - half, max(a[1], b[1]) + half)
        # The pivot at each bend: the disc round the waypoint that neither bar covers.
        for i in range(1, len(pts) - 1):
            v, before, after = pts[i], bars[i - 1], bars[i]
            stamp(lambda x, y: (x - v[0]) ** 2 + (y - v[1]) ** 2 <= half * half
                  and not before(x, y) and not after(x, y),
                  v[0] - half, v[0] + half, v[1] - half, v[1] + half)

    area = (cell_m / SUB) ** 2
    n_target = sum(target)
    if n_target == 0:
        sys.exit(f"mission-footprint.py: {taskmap} has no task cell (inside its boundary)")
    unsprayed = sum(1 for t, d in zip(target, dose) if t and d == 0)
    twice = sum(1 for t, d in zip(target, dose) if t and d >= 2)
    outside = sum(1 for t, d in zip(target, dose) if not t and d)
    print(f"target {n_target * area / 1e4:.2f} ha, unsprayed {100 * unsprayed / n_target:.2f} %, "
          f"sprayed twice or more {100 * twice / n_target:.2f} %, sprayed outside "
          f"{outside * area / 1e4:.3f} ha ({len(lines)} spray-on stretches)")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], float(sys.argv[2]), sys.argv[3:])
