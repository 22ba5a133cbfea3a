"""Generates the synthetic radar pre-inspection scan of the built-in `inspection` scenario:
three lattice towers and a shelterbelt (a tree row) standing on the `paper` terrain, seen
by a ground radar at the mission's start, in polar form (range, azimuth, elevation,
strength), plus scattered noise returns and patches of ground clutter (returns from the
ground itself, which `obstacles.ground_filter_m` drops). Deterministic: the same file every
run.

    python3 scenarios/make-inspection-scan.py > crates/agripath-scenario/builtins/inspection-scan.csv
"""

import math
import random

# The `paper` terrain (eq. 8): centre x, centre y, height, spread x, spread y.
MOUNTAINS = [
    (13000, 5000, 2500, 1500, 1500), (13600, 7000, 2500, 1500, 1500),
    (13200, 9000, 2600, 1500, 1500), (15200, 11000, 2600, 1500, 1500),
    (15200, 13000, 2600, 1500, 1500), (13200, 15000, 2600, 1500, 1500),
    (13800, 17000, 2500, 1500, 1300), (10000, 13600, 1100, 1100, 900),
    (7500, 18600, 900, 1000, 1000), (4000, 6000, 1200, 1500, 1500),
    (19800, 9200, 600, 1600, 1600),
]


def ground(x, y):
    return sum(h * math.exp(-((x - cx) / sx) ** 2 - ((y - cy) / sy) ** 2)
               for cx, cy, h, sx, sy in MOUNTAINS)


SENSOR = (1500.0, 10000.0, ground(1500.0, 10000.0) + 30.0)
HEADING = 90.0  # boresight east
# Towers: (x, y, height); lattice masts 6 m square.
TOWERS = [(3600.0, 9740.0, 90.0), (7000.0, 7750.0, 110.0), (6000.0, 12667.0, 80.0)]
# Shelterbelt: from (x0, y0) to (x1, y1), 8 m thick, 18 m tall.
BELT = ((1500.0, 6400.0), (1900.0, 6600.0))


def main():
    rng = random.Random(20261212)
    points = []
    for tx, ty, height in TOWERS:
        base = ground(tx, ty)
        z = 0.0
        while z < height:
            for _ in range(10):
                side = rng.randrange(4)
                u = rng.uniform(-3.0, 3.0)
                dx, dy = [(u, -3.0), (u, 3.0), (-3.0, u), (3.0, u)][side]
                points.append((tx + dx, ty + dy, base + z + rng.uniform(0.0, 1.0), rng.uniform(0.6, 1.0)))
            z += 1.0
    (x0, y0), (x1, y1) = BELT
    length = math.hypot(x1 - x0, y1 - y0)
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    for _ in range(int(length * 12.5)):
        a = rng.uniform(0.0, length)
        b = rng.uniform(-4.0, 4.0)
        x, y = x0 + ux * a - uy * b, y0 + uy * a + ux * b
        points.append((x, y, ground(x, y) + rng.uniform(0.0, 18.0), rng.uniform(0.4, 0.9)))
    for _ in range(400):  # lone returns: clutter and noise
        x, y = rng.uniform(1000.0, 11000.0), rng.uniform(2000.0, 19000.0)
        points.append((x, y, ground(x, y) + rng.uniform(5.0, 150.0), rng.uniform(0.05, 0.5)))
    for _ in range(40):  # ground clutter: strong returns from patches of ground
        cx, cy = rng.uniform(1000.0, 9000.0), rng.uniform(3000.0, 17000.0)
        for _ in range(40):
            x, y = cx + rng.uniform(-6.0, 6.0), cy + rng.uniform(-6.0, 6.0)
            points.append((x, y, ground(x, y) + rng.uniform(-0.5, 1.5), rng.uniform(0.5, 1.0)))
    print("# Synthetic radar pre-inspection scan (scenarios/make-inspection-scan.py):")
    print(f"# ground radar at {SENSOR[0]:.1f}, {SENSOR[1]:.1f}, {SENSOR[2]:.2f}, heading {HEADING} deg")
    print("range_m,azimuth_deg,elevation_deg,strength")
    sx, sy, sz = SENSOR
    for x, y, z, s in points:
        dx, dy, dz = x - sx, y - sy, z - sz
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        az = math.degrees(math.atan2(dx, dy)) - HEADING
        el = math.degrees(math.asin(dz / r))
        print(f"{r:.3f},{az:.5f},{el:.5f},{s:.2f}")


if __name__ == "__main__":
    main()
