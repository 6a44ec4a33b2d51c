#!/usr/bin/env python3
"""A square block round the sample raster's centre (125.40 E, 43.8092 N) as a GeoJSON AOI.

Usage: scripts/centre-block.py OUT.geojson HALF_DEG_LON HALF_DEG_LAT
(the field-scale blocks of scripts/bench-swath.sh and scripts/bench-load.sh)."""
import json
import sys

path, dx, dy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
x, y = 125.40, 43.8092
ring = [[x - dx, y - dy], [x + dx, y - dy], [x + dx, y + dy], [x - dx, y + dy], [x - dx, y - dy]]
json.dump({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
           "geometry": {"type": "Polygon", "coordinates": [ring]}}]}, open(path, "w"))
