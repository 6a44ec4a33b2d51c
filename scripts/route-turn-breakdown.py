#!/usr/bin/env python3
"""Where a route's turns and passes come from (docs/benchmarks.md, "Swath planner").

Usage: scripts/route-turn-breakdown.py ROUTE.json

Counts manoeuvres (the `manoeuvres` metric's rule: a U-turn's two same-side halves one move
apart count once) inside sorties' spraying spans and on the ways out and home, and passes that
continue an earlier same-level pass on their own line (a pass split by a transit that sprayed
part of it) or that are a single cell.
"""
import json
import sys

ORDER = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"]
DELTA = {"N": (-1, 0), "NE": (-1, 1), "E": (0, 1), "SE": (1, 1), "S": (1, 0), "SW": (1, -1),
         "W": (0, -1), "NW": (-1, -1)}


def signed_turn(a, b):
    d = (ORDER.index(b) - ORDER.index(a)) % 8
    return d if d <= 4 else d - 8


def main(path):
    route = json.load(open(path))
    steps = route["steps"]
    # Spraying span of each sortie: from its first to its last covering move.
    inside = [False] * len(steps)
    start = 0
    for end in [i for i, s in enumerate(steps) if s["event"] == "recharge"] + [len(steps)]:
        covers = [i for i in range(start, end) if steps[i]["event"] == "cover"]
        if covers:
            for i in range(covers[0] + 1, covers[-1] + 1):
                inside[i] = True
        start = end + 1
    heading, last = None, None  # last: (side, degrees, step, merged)
    spraying = away = 0
    for i, s in enumerate(steps):
        move = s["move"]
        if heading is not None and move != heading:
            t = signed_turn(heading, move)
            side = 0 if t in (0, 4, -4) else (1 if t > 0 else -1)
            if (last and not last[3] and last[2] == i - 1 and side != 0 and side == last[0]
                    and abs(last[1]) + abs(t) <= 4):
                last = (side, t, i, True)
            else:
                last = (side, t, i, side == 0)
                if inside[i]:
                    spraying += 1
                else:
                    away += 1
        heading = None if s["event"] == "recharge" else move
    # Passes, as the metric defines them.
    passes, current = [], None
    for i, s in enumerate(steps):
        if s["event"] != "cover":
            current = None
            continue
        if current and (len(current["cells"]) == 1 or s["move"] == current["move"]):
            if len(current["cells"]) == 1:
                current["move"] = s["move"]
            current["cells"].append(tuple(s["cell"]))
        else:
            current = {"move": None, "cells": [tuple(s["cell"])], "first": i, "level": s["level"]}
            passes.append(current)
    level = {tuple(s["cell"]): s["level"] for s in steps if s["event"] == "cover"}
    when = {tuple(s["cell"]): i for i, s in enumerate(steps) if s["event"] == "cover"}
    split = single = 0
    for p in passes:
        if p["move"] is None:
            single += 1
            continue
        dr, dc = DELTA[p["move"]]
        before = (p["cells"][0][0] - dr, p["cells"][0][1] - dc)
        split += level.get(before) == p["level"] and when[before] < p["first"]
    m = route["metrics"]
    # This script repeats planner/metrics.cpp's rules to split the counts; refuse to report if
    # the two disagree on the totals.
    if m.get("manoeuvres", -1) >= 0 and spraying + away != m["manoeuvres"]:
        sys.exit(f"{path}: counted {spraying + away} turns, route.json says {m['manoeuvres']}; "
                 "this script no longer matches planner/metrics.cpp")
    if m.get("passes", -1) >= 0 and len(passes) != m["passes"]:
        sys.exit(f"{path}: counted {len(passes)} passes, route.json says {m['passes']}; "
                 "this script no longer matches planner/metrics.cpp")
    sorties = m.get("sorties", 0)
    print(f"{path}: {m.get('manoeuvres')} turns ({spraying} while spraying, {away} on the ways "
          f"out and home: {away / max(sorties, 1):.1f} per sortie over {sorties} sorties); "
          f"{len(passes)} passes, {split} continue an earlier same-level pass on their line, "
          f"{single} are one cell")


if __name__ == "__main__":
    main(sys.argv[1])
