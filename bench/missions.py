"""Writes an inspection mission of N random points over the whole built-in `inspection`
world (terrain, keep-out cylinders, the scanned obstacles and every other table kept; only
its points replaced):

    python3 bench/missions.py SHOWN_TOML N SEED > MISSION_TOML

SHOWN_TOML is `agripath scenario show inspection` (its scan file copied beside it). The
points are uniform at least 500 m inside the space, 120 m above the ground, at least 200 m
from every cylinder's edge and with their height at least 150 m below the ceiling; the
ground is the scenario's Gaussian mountains over its base (the world has no elevation
model; a scenario with one is refused).
"""

import math
import random
import re
import sys
import tomllib


def main():
    path, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    text = open(path).read()
    s = tomllib.loads(text)
    if s["terrain"].get("dem"):
        sys.exit(f"{path}: an elevation model; this generator reads Gaussian mountains only")
    base = s["terrain"].get("base_m", 0.0)
    hills = s["terrain"].get("mountains", [])
    cylinders = s.get("threats", {}).get("cylinders", [])
    ceiling = s["uav"]["max_alt_m"]
    (x0, x1), (y0, y1) = s["space"]["x"], s["space"]["y"]

    def ground(x, y):
        return base + sum(m["height_m"] * math.exp(-((x - m["center"][0]) / m["spread_m"][0]) ** 2
                                                   - ((y - m["center"][1]) / m["spread_m"][1]) ** 2)
                          for m in hills)

    rng = random.Random(seed)
    points = []
    while len(points) < n:
        x, y = rng.uniform(x0 + 500, x1 - 500), rng.uniform(y0 + 500, y1 - 500)
        if any(math.dist((x, y), c["center"]) < c["radius_m"] + 200 for c in cylinders):
            continue
        if ground(x, y) + 120 > ceiling - 150:
            continue
        points.append((x, y))
    # The built-in's own points out (each block from its header to the next header).
    kept = re.sub(r"\[\[inspection_points\]\]\n(?:(?!\[).*\n|\n)*", "", text)
    out = [kept.rstrip("\n"), ""]
    for i, (x, y) in enumerate(points):
        out.append(f'[[inspection_points]]\nname = "p{i}"\nposition = [{x:.1f}, {y:.1f}]\nagl_m = 120.0\n')
    print("\n".join(out))


if __name__ == "__main__":
    main()
