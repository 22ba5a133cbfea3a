"""Measures a coverage plan independently of the planner's own report, the way the
comparison fields' README describes (the same code for every planner):

- covered: a 1 m raster of the outline less holes and cut-outs (keep-out cylinders with
  the field's margin); a cell is covered when its centre lies within swath/2 of a
  spray-on segment;
- overspray: sprayed cells outside the field (holes and cut-outs included), over the
  field's cells;
- outside: length of the in-field path more than 0.5 m outside the outline;
- turns: connections between spray runs whose heading changes by more than 45 degrees
  (from where one run ends to where the next starts: its last move's and the next one's
  first move's directions, a straight swath's both its chord's);
- in-field length: horizontal length from the first swath's start to the last swath's
  end (turns, fly-overs and connections included, transits to and from the start
  excluded).

Input: the scenario TOML (one field) and `agripath plan --format json` of it.
Usage: python measure.py SCENARIO.toml PLAN.json   (one JSON object)
       python measure.py --table LABEL=FOLDER... [--out FILE]  (every comparison field's
       plan in each FOLDER, as a Markdown table under LABEL beside Fields2Cover's figures)
"""
import json
import math
import os
import sys
import tomllib

import numpy as np


def inside(poly, xs, ys):
    """Even-odd point-in-polygon for arrays of points."""
    res = np.zeros(xs.shape, dtype=bool)
    n = len(poly)
    for k in range(n):
        x1, y1 = poly[k]
        x2, y2 = poly[(k + 1) % n]
        if y1 == y2:
            continue
        crosses = (ys >= min(y1, y2)) & (ys < max(y1, y2))
        xint = x1 + (ys - y1) * (x2 - x1) / (y2 - y1)
        res ^= crosses & (xs < xint)
    return res


def distance_outside(poly, p):
    """Distance from point p to polygon `poly` when outside it, else 0."""
    xs, ys = np.array([p[0]]), np.array([p[1]])
    if inside(poly, xs, ys)[0]:
        return 0.0
    best = math.inf
    n = len(poly)
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        l2 = dx * dx + dy * dy
        t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2))
        best = min(best, math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1]))
    return best


def measure(scenario, plan):
    field = scenario["fields"][0]
    outline = field["polygon"]
    holes = field.get("holes", [])
    swath = field["swath_m"]
    margin = field.get("margin_m", 5.0)  # the planner's default margin
    cylinders = scenario.get("threats", {}).get("cylinders", [])
    path = plan["path"]
    runs = plan["coverage"]["fields"][0]["spray_segments"]
    half = swath / 2
    # Raster over the outline and everything the boom reaches, 1 m cells.
    pts = np.array(outline + [p[:2] for p in path[runs[0][0]: runs[-1][1] + 1]])
    x0, y0 = np.floor(pts.min(axis=0) - half - 1)
    x1, y1 = np.ceil(pts.max(axis=0) + half + 1)
    xs, ys = np.meshgrid(np.arange(x0, x1) + 0.5, np.arange(y0, y1) + 0.5)
    in_field = inside(outline, xs, ys)
    for h in holes:
        in_field &= ~inside(h, xs, ys)
    for c in cylinders:
        cx, cy = c["center"]
        in_field &= np.hypot(xs - cx, ys - cy) > c["radius_m"] + margin
    sprayed = np.zeros(xs.shape, dtype=bool)
    # How many spray runs (stretches between the sprayer's on and off) reach each cell.
    times = np.zeros(xs.shape, dtype=np.int32)
    for i, j in runs:
        this = np.zeros(xs.shape, dtype=bool)
        for k in range(i, j):
            a, b = path[k], path[k + 1]
            lo_x = int(max(0, math.floor(min(a[0], b[0]) - half - x0)))
            hi_x = int(min(xs.shape[1], math.ceil(max(a[0], b[0]) + half - x0) + 1))
            lo_y = int(max(0, math.floor(min(a[1], b[1]) - half - y0)))
            hi_y = int(min(xs.shape[0], math.ceil(max(a[1], b[1]) + half - y0) + 1))
            wx, wy = xs[lo_y:hi_y, lo_x:hi_x], ys[lo_y:hi_y, lo_x:hi_x]
            dx, dy = b[0] - a[0], b[1] - a[1]
            l2 = dx * dx + dy * dy
            t = np.zeros(wx.shape) if l2 == 0 else np.clip(((wx - a[0]) * dx + (wy - a[1]) * dy) / l2, 0, 1)
            d = np.hypot(a[0] + t * dx - wx, a[1] + t * dy - wy)
            this[lo_y:hi_y, lo_x:hi_x] |= d <= half
        sprayed |= this
        times += this
    field_cells = int(in_field.sum())
    covered = float((sprayed & in_field).sum()) / field_cells
    overspray = float((sprayed & ~in_field).sum()) / field_cells
    twice = float(((times >= 2) & in_field).sum()) / field_cells
    # The in-field path: first swath's start to last swath's end.
    leg = path[runs[0][0]: runs[-1][1] + 1]
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(leg, leg[1:]))
    outside = 0.0
    for a, b in zip(leg, leg[1:]):
        seg = math.hypot(b[0] - a[0], b[1] - a[1])
        steps = max(1, math.ceil(seg / 0.5))
        for s in range(steps):
            t = (s + 0.5) / steps
            p = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            if distance_outside(outline, p) > 0.5:
                outside += seg / steps
    # A run's heading where it starts and where it ends (its first and last moves; a
    # straight swath's both its chord's, a headland ring's its first and last edges').
    def heading(a, b):
        return math.atan2(b[1] - a[1], b[0] - a[0])

    def moves(i, j):
        return [(path[k], path[k + 1]) for k in range(i, j)
                if math.hypot(path[k + 1][0] - path[k][0], path[k + 1][1] - path[k][1]) > 1e-9]

    turns = 0
    ends = []
    for i, j in runs:
        m = moves(i, j)
        ends.append((heading(*m[0]), heading(*m[-1])) if m else (0.0, 0.0))
    for (_, h1), (h2, _) in zip(ends, ends[1:]):
        change = abs((math.degrees(h2 - h1) + 180) % 360 - 180)
        if change > 45:
            turns += 1
    return {
        "turns": turns,
        "in_field_m": round(length, 1),
        "covered_pct": round(100 * covered, 2),
        "overspray_pct": round(100 * overspray, 2),
        "outside_m": round(outside, 1),
        "twice_pct": round(100 * twice, 2),
        "field_cells": field_cells,
    }


# Fields2Cover 2.1.0 on the same fields (brute-force angle search at 1 degree, fewest swaths;
# boustrophedon decomposition, OR-tools route, Dubins turns, lines 10.8 m apart, no
# headland; measured by this file's rules): turns, in-field m, covered %, overspray %,
# outside m; and its shortest in-field m (another objective).
FIELDS2COVER = {
    "north": (18, 6845, 100.0, 6.48, 0, 6736),
    "east": (47, 17159, 98.08, 3.59, 0, 16606),
    "ee_field_130": (19, 2469, 99.32, 15.57, 5, 2278),
    "nl_gaos": (37, 16372, 99.38, 3.53, 0, 16372),
    "nl_parcel": (15, 3500, 98.67, 5.76, 0, 3497),
    "us_field1": (35, 13977, 99.91, 4.72, 9, 13977),
    "us_field2": (53, 22958, 99.95, 3.14, 0, 22958),
}


# Fields beyond the comparison seven (bench/coverage/extra/), measured so that nothing is
# tuned to those: no Fields2Cover figures for them.
EXTRA = ["l-pond", "u", "comb", "star", "ponds", "pylon", "trapezoid"]


def measured(kind, folder, name):
    """The measurement of plan `folder/NAME.json` of the scenario bench/coverage/KIND/NAME.toml,
    and the plan."""
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, kind, f"{name}.toml"), "rb") as f:
        scenario = tomllib.load(f)
    with open(os.path.join(folder, f"{name}.json")) as f:
        plan = json.load(f)
    return measure(scenario, plan), plan


def extra_table(folder):
    """The Markdown table of every extra field's plan in `folder` (NAME.json beside the
    scenario bench/coverage/extra/NAME.toml)."""
    rows = [
        "| field | turns | in-field m | covered % | overspray % | outside m | twice % | plan s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in EXTRA:
        m, plan = measured("extra", folder, name)
        rows.append(
            f"| {name} | {m['turns']} | {m['in_field_m']:,.0f} | {m['covered_pct']:.2f} | "
            f"{m['overspray_pct']:.2f} | {m['outside_m']:,.0f} | {m['twice_pct']:.1f} | "
            f"{plan['time_s']:.2f} |"
        )
    return "\n".join(rows)


def table(folder):
    """The Markdown table of every field's plan in `folder` (NAME.json beside the field
    scenario bench/coverage/fields/NAME.toml) against Fields2Cover's figures."""
    rows = [
        "| field | agripath turns / in-field m / covered % / overspray % / outside m / twice % "
        "| plan s | Fields2Cover (fewest swaths) | Fields2Cover shortest m |",
        "|---|---|---|---|---|",
    ]
    for name, f2c in FIELDS2COVER.items():
        m, plan = measured("fields", folder, name)
        rows.append(
            f"| {name} | {m['turns']} / {m['in_field_m']:,.0f} / {m['covered_pct']:.2f} / "
            f"{m['overspray_pct']:.2f} / {m['outside_m']:,.0f} / {m['twice_pct']:.1f} | {plan['time_s']:.2f} | "
            f"{f2c[0]} / {f2c[1]:,} / {f2c[2]:.2f} / {f2c[3]:.2f} / {f2c[4]:,} | {f2c[5]:,} |"
        )
    return "\n".join(rows)


def main():
    args = sys.argv[1:]
    if args and args[0] == "--table":
        # --table LABEL=FOLDER [LABEL=FOLDER ...] [--out FILE]
        out = None
        if "--out" in args:
            k = args.index("--out")
            out = args[k + 1]
            args = args[:k] + args[k + 2:]
        parts = []
        for spec in args[1:]:
            label, folder = spec.rsplit("=", 1)
            if label.startswith("extra:"):
                parts.append(f"## {label[6:]}\n\n" + extra_table(folder) + "\n")
            else:
                parts.append(f"## {label}\n\n" + table(folder) + "\n")
        text = "\n".join(parts)
        print(text)
        if out:
            tmp = out + ".tmp"
            with open(tmp, "w") as f:
                f.write("# Coverage against Fields2Cover (bench/coverage/run.sh)\n\n")
                f.write("Measured by bench/coverage/measure.py from each plan's path and spray "
                        "segments; plan s is the whole plan's time (pattern, transits, "
                        "terrain following). Fields2Cover's figures are without a headland. "
                        "Written by bench/coverage/measure.py.\n\n")
                f.write(text)
            os.replace(tmp, out)
        return
    with open(args[0], "rb") as f:
        scenario = tomllib.load(f)
    with open(args[1]) as f:
        plan = json.load(f)
    print(json.dumps(measure(scenario, plan)))


if __name__ == "__main__":
    main()
