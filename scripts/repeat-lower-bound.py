#!/usr/bin/env python3
# A lower bound on a route's repeats (docs/benchmarks.md, "Swath planner", redundancy).
# Usage: gdal_translate -q -of AAIGrid TASKMAP.tif map.asc
#        scripts/repeat-lower-bound.py map.asc ROUTE.json CELLS_PER_TANK
# ROUTE.json gives the home base (its start); CELLS_PER_TANK = tank litres / litres per cell.
# The bound: every sortie of level k starts and ends at home; by the priority order all
# cells of levels < k are sprayed while level k is worked, so reaching a level-k cell c from home and
# coming back crosses at least d_k(c) such cells each way (0-1 BFS, 8-connected, obstacles blocked).
# A sortie sprays at most C cells, so the level's cells sorted by d_k, C to a sortie, farthest first,
# give the least sum of 2 * max d over its sorties. Sorties that span two levels only count their
# way home here (minus 2 * max d per level change, to stay a bound).
import collections
import json
import sys

asc, route, C = sys.argv[1], sys.argv[2], int(sys.argv[3])
lines = open(asc).read().split('\n')
hdr = {}; rows = []
for l in lines:
    p = l.split()
    if not p: continue
    if p[0].isalpha(): hdr[p[0]] = p[1]
    else: rows.append([int(float(x)) for x in p])
R, Cc = len(rows), len(rows[0])
r = json.load(open(route)); home = tuple(r['start'])
K = max(v for row in rows for v in row if v < 200)
total = 0
for k in range(1, K + 1):
    INF = 10**9; d = [[INF]*Cc for _ in range(R)]
    d[home[0]][home[1]] = 0; dq = collections.deque([home])
    while dq:
        a, b = dq.popleft()
        for da in (-1,0,1):
            for db in (-1,0,1):
                if da == db == 0: continue
                x, y = a+da, b+db
                if not (0 <= x < R and 0 <= y < Cc) or rows[x][y] >= 200: continue
                w = 1 if 1 <= rows[x][y] < k else 0
                if d[a][b] + w < d[x][y]:
                    d[x][y] = d[a][b] + w
                    (dq.appendleft if w == 0 else dq.append)((x, y))
    ds = sorted((d[x][y] for x in range(R) for y in range(Cc) if rows[x][y] == k), reverse=True)
    lb = sum(2 * ds[j] for j in range(0, len(ds), C))
    lb -= 2 * (ds[0] if ds else 0) if k > 1 else 0
    print(f"level {k}: {len(ds)} cells, max d {ds[0] if ds else 0}, bound {lb}")
    total += max(lb, 0)
print("repeat lower bound", total)
