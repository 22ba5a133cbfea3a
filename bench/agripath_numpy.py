"""A NumPy port of agripath's cost function (agripath's own cost model, Cartesian control
points), for driving Python optimizers on exactly the same problem.

It reads the resolved scenario (`agripath scenario show NAME --format json`) and follows
crates/agripath/src/{path.rs, world/terrain.rs, world/threat.rs, cost.rs} step by step: the
chord-length natural cubic spline, the arc-length sampling, the f32 height field with its
error bound, the radar and cylinder terms, the constraint penalties and the weights.
Scenarios with an elevation model are not supported (the benchmark uses analytic terrain).
`bench/run.sh` asserts that it agrees with `agripath evaluate` on fixed vectors.
"""

import math

import numpy as np

ARC_CHORDS = 8
MIN_CHORD = 1e-3
CULL_M = 1e-6
REF_DEPTH_M = 100.0
F32_EPS = float(np.finfo(np.float32).eps)
F64_EPS = float(np.finfo(np.float64).eps)


class HeightField:
    """Terrain heights on a regular grid (f32), read by bilinear interpolation."""

    def __init__(self, terrain, space_x, space_y, spacing):
        base = terrain["base_m"]
        mountains = terrain.get("mountains", [])
        x0, y0 = space_x[0], space_y[0]
        nx = int(max(math.ceil((space_x[1] - space_x[0]) / spacing), 1.0)) + 1
        ny = int(max(math.ceil((space_y[1] - space_y[0]) / spacing), 1.0)) + 1
        dx = (space_x[1] - space_x[0]) / (nx - 1)
        dy = (space_y[1] - space_y[0]) / (ny - 1)
        xs = x0 + np.arange(nx, dtype=np.float64) * dx
        ys = y0 + np.arange(ny, dtype=np.float64) * dy
        mixed = np.zeros((ny, nx))
        for m in mountains:
            ratio = abs(m["height_m"]) / CULL_M
            if ratio <= 1.0:
                continue
            reach = math.sqrt(math.log(ratio))
            ix0, ix1 = _index_range(m["center"][0], reach * m["spread_m"][0], x0, dx, nx)
            iy0, iy1 = _index_range(m["center"][1], reach * m["spread_m"][1], y0, dy, ny)
            if ix1 < ix0 or iy1 < iy0:
                continue
            u = (xs[ix0 : ix1 + 1] - m["center"][0]) / m["spread_m"][0]
            v = (ys[iy0 : iy1 + 1] - m["center"][1]) / m["spread_m"][1]
            mixed[iy0 : iy1 + 1, ix0 : ix1 + 1] += m["height_m"] * np.exp(
                -(u * u)[None, :] - (v * v)[:, None]
            )
        h = base + mixed
        max_abs = max(abs(base), float(np.abs(h).max()))
        self.data = h.astype(np.float32).astype(np.float64)
        self.x0, self.y0 = x0, y0
        self.inv_dx, self.inv_dy = 1.0 / dx, 1.0 / dy
        self.nx, self.ny = nx, ny
        self.max_fx = (nx - 1) * (1.0 - F64_EPS) - 1e-9
        self.max_fy = (ny - 1) * (1.0 - F64_EPS) - 1e-9
        kxx = sum(2.0 * abs(m["height_m"]) / m["spread_m"][0] ** 2 for m in mountains)
        kyy = sum(2.0 * abs(m["height_m"]) / m["spread_m"][1] ** 2 for m in mountains)
        interp = (dx * dx * kxx + dy * dy * kyy) / 8.0
        self.error_bound = interp + CULL_M * len(mountains) + max_abs * F32_EPS
        self.curvature = sum(
            2.0 * abs(m["height_m"]) / min(m["spread_m"]) ** 2 for m in mountains
        )

    def height(self, x, y):
        fx = np.minimum(np.maximum((x - self.x0) * self.inv_dx, 0.0), self.max_fx)
        fy = np.minimum(np.maximum((y - self.y0) * self.inv_dy, 0.0), self.max_fy)
        ix = fx.astype(np.int64)
        iy = fy.astype(np.int64)
        tx = fx - ix
        ty = fy - iy
        d = self.data
        z00, z10 = d[iy, ix], d[iy, ix + 1]
        z01, z11 = d[iy + 1, ix], d[iy + 1, ix + 1]
        a = z00 + (z10 - z00) * tx
        b = z01 + (z11 - z01) * tx
        return a + (b - a) * ty


def _index_range(center, reach, origin, step, n):
    lo = max(math.floor((center - reach - origin) / step), 0.0)
    hi = min(math.ceil((center + reach - origin) / step), float(n - 1))
    if hi < lo:
        return 1, 0
    return int(lo), int(hi)


def spline_samples(knots, spacing):
    """Samples of the natural cubic spline through `knots` (k x 3), at most `spacing` apart."""
    n = len(knots)
    chords = np.maximum(np.sqrt(np.sum(np.diff(knots, axis=0) ** 2, axis=1)), MIN_CHORD)
    t = np.concatenate(([0.0], np.cumsum(chords)))
    # Sequential cumulative sum, as agripath adds the chords one by one.
    for i in range(1, n):
        t[i] = t[i - 1] + chords[i - 1]
    m = np.zeros((n, 3))
    if n >= 3:
        c = np.zeros(n)
        d = np.zeros((n, 3))
        for i in range(1, n - 1):
            h0 = t[i] - t[i - 1]
            h1 = t[i + 1] - t[i]
            denom = 2.0 * (h0 + h1) - h0 * c[i - 1]
            c[i] = h1 / denom
            rhs = 6.0 * ((knots[i + 1] - knots[i]) / h1 - (knots[i] - knots[i - 1]) / h0)
            d[i] = (rhs - h0 * d[i - 1]) / denom
        for i in range(n - 2, 0, -1):
            m[i] = d[i] - c[i] * m[i + 1]
    out = [knots[0:1]]
    kb = np.arange(1, ARC_CHORDS + 1) / ARC_CHORDS
    for i in range(n - 1):
        h = t[i + 1] - t[i]
        k = h * h / 6.0
        p0, p1 = knots[i], knots[i + 1]
        m0, m1 = m[i] * k, m[i + 1] * k
        coef = np.stack([p0, p1 - p0 - 2.0 * m0 - m1, 3.0 * m0, -m0 + m1])  # 4 x 3

        def at(b):
            b = b[:, None]
            return coef[0] + b * (coef[1] + b * (coef[2] + b * coef[3]))

        pts = np.vstack([p0[None, :], at(kb)])
        lens = np.sqrt(np.sum(np.diff(pts, axis=0) ** 2, axis=1))
        cum = np.zeros(ARC_CHORDS + 1)
        for j in range(1, ARC_CHORDS + 1):
            cum[j] = cum[j - 1] + lens[j - 1]
        slope = np.zeros(ARC_CHORDS + 1)
        nz = lens > 0.0
        slope[1:][nz] = 1.0 / (lens[nz] * ARC_CHORDS)
        arc = cum[ARC_CHORDS]
        count = max(int(math.ceil(arc * 1.04 / spacing)), 1)
        while True:
            step = arc / count
            targets = step * np.arange(1, count, dtype=np.float64)
            seg = 1 + np.searchsorted(cum[1:ARC_CHORDS], targets, side="left")
            b0 = (seg - 1) / ARC_CHORDS
            inner = at(b0 + (targets - cum[seg - 1]) * slope[seg])
            piece = np.vstack([inner, p1[None, :]])
            prev = np.vstack([p0[None, :], piece[:-1]])
            longest = float(np.max(np.sum((piece - prev) ** 2, axis=1)))
            if longest <= spacing * spacing or count > 1_000_000:
                break
            grow = int(math.ceil(count * (math.sqrt(longest) / spacing) * 1.01))
            count = max(grow, count + 1)
        out.append(piece)
    return np.vstack(out)


class CostModel:
    """agripath's cost model over one scenario (no elevation model)."""

    def __init__(self, scenario):
        if scenario["terrain"].get("dem") is not None:
            raise ValueError("the NumPy port covers analytic terrain only")
        sp = scenario["space"]
        self.space = sp
        self.start = np.array(scenario["start"]["position"], dtype=np.float64)
        self.goal = np.array(scenario["goal"]["position"], dtype=np.float64)
        self.uav = scenario["uav"]
        self.w = scenario["weights"]
        self.planner = scenario["planner"]
        self.spacing = self.planner["sample_spacing_m"]
        self.field = HeightField(scenario["terrain"], sp["x"], sp["y"], scenario["terrain"]["grid_m"])
        self.straight = max(float(np.sqrt(np.sum((self.goal - self.start) ** 2))), 1.0)
        self.tan_pitch = math.tan(math.radians(self.uav["max_pitch_deg"]))
        threats = scenario.get("threats", {})
        self.radars = threats.get("radars", [])
        self.cylinders = threats.get("cylinders", [])
        n = self.planner["control_points"]
        z_hi = min(sp["z"][1], self.uav["max_alt_m"])
        self.lo = np.tile([sp["x"][0], sp["y"][0], sp["z"][0]], n).astype(np.float64)
        self.hi = np.tile([sp["x"][1], sp["y"][1], z_hi], n).astype(np.float64)

    def path(self, x):
        knots = np.vstack([self.start[None, :], np.asarray(x, dtype=np.float64).reshape(-1, 3), self.goal[None, :]])
        return spline_samples(knots, self.spacing)

    def breakdown(self, x):
        """The weighted terms and their total for one decision vector."""
        p = self.path(x)
        f = self.field
        uav = self.uav
        min_agl = uav["min_agl_m"]
        max_agl = uav.get("max_agl_m")
        max_agl = math.inf if max_agl is None else max_agl
        ceiling = uav["max_alt_m"]
        agl = p[:, 2] - f.height(p[:, 0], p[:, 1])
        a, b = p[:-1], p[1:]
        dx, dy, dz = (b - a).T
        h2 = dx * dx + dy * dy
        seg_len = np.sqrt(h2 + dz * dz)
        agl_a, agl_b = agl[:-1], agl[1:]
        bend = f.curvature * h2 / 8.0 + f.error_bound
        clr = np.minimum(agl_a, agl_b) - bend
        agl_hi = np.maximum(agl_a, agl_b) + bend
        top = np.maximum(a[:, 2], b[:, 2])
        over = dz * dz > self.tan_pitch * self.tan_pitch * h2
        climb_excess = np.where(over, np.abs(dz) - self.tan_pitch * np.sqrt(h2), 0.0)
        length = float(np.sum(seg_len))
        collision = float(np.sum(seg_len * np.maximum(-clr, 0.0)))
        clearance_def = float(np.sum(seg_len * np.maximum(min_agl - np.maximum(clr, 0.0), 0.0)))
        agl_excess = float(np.sum(seg_len * np.maximum(agl_hi - max_agl, 0.0)))
        ceiling_excess = float(np.sum(seg_len * np.maximum(top - ceiling, 0.0)))
        pitch_excess = float(np.sum(climb_excess))
        elevation = float(
            np.sum(seg_len * 0.5 * (np.maximum(agl_a - min_agl, 0.0) + np.maximum(agl_b - min_agl, 0.0)))
        )
        threat = 0.0
        if self.radars:
            exposure = np.zeros(len(p))
            for r in self.radars:
                exposure += _exposure(r, p)
            threat = float(np.sum(seg_len * 0.5 * (exposure[:-1] + exposure[1:])))
        for c in self.cylinders:
            d = _segment_penetration(c, a, b)
            collision += float(np.sum(seg_len * d))
        sp = self.space
        out = np.maximum(_outside(sp, a), _outside(sp, b))
        outside = float(np.sum(seg_len * out))

        length_excess = 0.0
        if length > uav["max_path_m"]:
            length_excess = (length - uav["max_path_m"]) / uav["max_path_m"]
        l0 = self.straight
        depth_norm = l0 * REF_DEPTH_M
        z_extent = max(sp["z"][1] - sp["z"][0], 1.0)
        raw_collision = collision / depth_norm
        violation = (
            clearance_def / depth_norm
            + agl_excess / depth_norm
            + ceiling_excess / depth_norm
            + outside / depth_norm
            + pitch_excess / REF_DEPTH_M
            + length_excess
        )
        infeasible = raw_collision > 0.0 or violation > 0.0
        w = self.w
        terms = {
            "length": w["length"] * (length / l0),
            "collision": w["collision"] * raw_collision,
            "threat": w["threat"] * (threat / l0),
            "elevation": w["elevation"] * (elevation / (l0 * z_extent)),
            "penalty": w["penalty"] * violation + (w["infeasible"] if infeasible else 0.0),
        }
        terms["total"] = (
            terms["length"] + terms["collision"] + terms["threat"] + terms["elevation"] + terms["penalty"]
        )
        return terms

    def cost(self, x):
        c = self.breakdown(x)["total"]
        return c if math.isfinite(c) else 1e300

    def swarm_cost(self, xs):
        """Costs of a swarm, one decision vector per row (the form pyswarms calls)."""
        return np.array([self.cost(x) for x in xs])


def _exposure(r, p):
    dx = p[:, 0] - r["center"][0]
    dy = p[:, 1] - r["center"][1]
    rng = r["range_m"]
    peak = r["k_h"] * rng * rng
    d2 = dx * dx + dy * dy
    dome = r["k_h"] * (rng * rng - d2)
    inside = (p[:, 2] < peak) & (np.abs(dx) < rng) & (np.abs(dy) < rng) & (d2 < rng * rng) & (p[:, 2] < dome)
    return np.where(inside, (dome - p[:, 2]) / peak, 0.0)


def _segment_penetration(c, a, b):
    r = c["radius_m"]
    cx, cy = c["center"]
    t0 = np.zeros(len(a))
    t1 = np.ones(len(a))
    alive = ~(
        (np.minimum(a[:, 0], b[:, 0]) > cx + r)
        | (np.maximum(a[:, 0], b[:, 0]) < cx - r)
        | (np.minimum(a[:, 1], b[:, 1]) > cy + r)
        | (np.maximum(a[:, 1], b[:, 1]) < cy - r)
    )
    top = c.get("top_m")
    if top is not None:
        dz = b[:, 2] - a[:, 2]
        flat = np.abs(dz) < 1e-12
        alive &= ~(flat & (a[:, 2] > top))
        with np.errstate(divide="ignore", invalid="ignore"):
            t_top = np.where(flat, 0.0, (top - a[:, 2]) / np.where(flat, 1.0, dz))
        rising = ~flat & (dz > 0.0)
        falling = ~flat & (dz <= 0.0)
        t1 = np.where(rising, np.minimum(t1, t_top), t1)
        t0 = np.where(falling, np.maximum(t0, t_top), t0)
        alive &= ~(t0 > t1)
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    fx, fy = cx - a[:, 0], cy - a[:, 1]
    len2 = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(len2 > 0.0, np.minimum(np.maximum((fx * ex + fy * ey) / np.where(len2 > 0.0, len2, 1.0), t0), t1), t0)
    px, py = a[:, 0] + t * ex - cx, a[:, 1] + t * ey - cy
    d = np.maximum(r - np.sqrt(px * px + py * py), 0.0)
    return np.where(alive, d, 0.0)


def _outside(sp, q):
    ox = np.maximum(np.maximum(sp["x"][0] - q[:, 0], q[:, 0] - sp["x"][1]), 0.0)
    oy = np.maximum(np.maximum(sp["y"][0] - q[:, 1], q[:, 1] - sp["y"][1]), 0.0)
    oz = np.maximum(np.maximum(sp["z"][0] - q[:, 2], q[:, 2] - sp["z"][1]), 0.0)
    return np.maximum(np.maximum(ox, oy), oz)
