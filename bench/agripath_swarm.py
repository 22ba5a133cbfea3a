"""The strongest Python peers a researcher would write for agripath's cost: the whole swarm in
one NumPy pass, and the same cost compiled with Numba (JIT, parallel over particles).

Both follow agripath_numpy.py (itself a step-by-step port of crates/agripath/src) and are
asserted equal to `agripath evaluate` by bench/peers.py before anything is timed. Analytic
terrain only, as the port.

- `SwarmNumpy.costs(X)`: X is (particles, 3 * control points). The ragged sampling (each
  path has its own number of samples per spline piece) is done for all particles at once
  with flat arrays, repeat/reduceat bookkeeping, and a retry loop only over the pieces whose
  longest gap is too long; the cost terms are one vectorised pass over every segment of
  every particle, summed per particle with bincount.
- `SwarmNumba.costs(X)`: the scalar loops of agripath's hot path, `@njit(parallel=True)`,
  one particle per `prange` iteration.
"""

import math

import numpy as np

import agripath_numpy as port

ARC = port.ARC_CHORDS


class SwarmNumpy:
    """agripath's cost for a whole swarm per call, vectorised across particles."""

    def __init__(self, model):
        self.m = model

    def _samples(self, X):
        """Flat samples of every particle's path: (points (N, 3), particle of each point)."""
        m = self.m
        P = X.shape[0]
        knots = np.concatenate(
            [np.broadcast_to(m.start, (P, 1, 3)), X.reshape(P, -1, 3), np.broadcast_to(m.goal, (P, 1, 3))],
            axis=1,
        )
        K = knots.shape[1]
        chords = np.maximum(np.sqrt(np.sum(np.diff(knots, axis=1) ** 2, axis=2)), port.MIN_CHORD)
        t = np.zeros((P, K))
        for i in range(1, K):
            t[:, i] = t[:, i - 1] + chords[:, i - 1]
        mm = np.zeros((P, K, 3))
        if K >= 3:
            c = np.zeros((P, K))
            d = np.zeros((P, K, 3))
            for i in range(1, K - 1):
                h0 = t[:, i] - t[:, i - 1]
                h1 = t[:, i + 1] - t[:, i]
                denom = 2.0 * (h0 + h1) - h0 * c[:, i - 1]
                c[:, i] = h1 / denom
                rhs = 6.0 * ((knots[:, i + 1] - knots[:, i]) / h1[:, None] - (knots[:, i] - knots[:, i - 1]) / h0[:, None])
                d[:, i] = (rhs - h0[:, None] * d[:, i - 1]) / denom[:, None]
            for i in range(K - 2, 0, -1):
                mm[:, i] = d[:, i] - c[:, i, None] * mm[:, i + 1]
        kb = np.arange(1, ARC + 1) / ARC
        pieces = []  # per piece: (flat points, particle ids, counts)
        for i in range(K - 1):
            h = t[:, i + 1] - t[:, i]
            k = (h * h / 6.0)[:, None]
            p0, p1 = knots[:, i], knots[:, i + 1]
            m0, m1 = mm[:, i] * k, mm[:, i + 1] * k
            coef = np.stack([p0, p1 - p0 - 2.0 * m0 - m1, 3.0 * m0, -m0 + m1], axis=1)  # P x 4 x 3

            def at(b, who):
                cc = coef[who]
                b = b[:, None]
                return cc[:, 0] + b * (cc[:, 1] + b * (cc[:, 2] + b * cc[:, 3]))

            chord_pts = coef[:, None, 0] + kb[None, :, None] * (
                coef[:, None, 1] + kb[None, :, None] * (coef[:, None, 2] + kb[None, :, None] * coef[:, None, 3])
            )
            pts = np.concatenate([p0[:, None], chord_pts], axis=1)
            lens = np.sqrt(np.sum(np.diff(pts, axis=1) ** 2, axis=2))
            cum = np.zeros((P, ARC + 1))
            for j in range(1, ARC + 1):
                cum[:, j] = cum[:, j - 1] + lens[:, j - 1]
            slope = np.zeros((P, ARC + 1))
            nz = lens > 0.0
            slope[:, 1:][nz] = 1.0 / (lens[nz] * ARC)
            arc = cum[:, ARC]
            count = np.maximum(np.ceil(arc * 1.04 / m.spacing), 1).astype(np.int64)
            todo = np.arange(P)
            out_pts = [None] * P
            while len(todo):
                cnt = count[todo]
                who = np.repeat(todo, cnt)
                first = np.cumsum(cnt) - cnt
                j = np.arange(cnt.sum()) - np.repeat(first, cnt) + 1
                step = arc[todo] / cnt
                target = np.repeat(step, cnt) * j
                seg = 1 + np.sum(cum[who, 1:ARC] < target[:, None], axis=1)
                b0 = (seg - 1) / ARC
                b = b0 + (target - cum[who, seg - 1]) * slope[who, seg]
                q = at(b, who)
                last = j == np.repeat(cnt, cnt)
                q[last] = p1[who[last]]
                prev = np.empty_like(q)
                prev[1:] = q[:-1]
                prev[first] = p0[todo]
                gap = np.sum((q - prev) ** 2, axis=1)
                longest = np.maximum.reduceat(gap, first)
                ok = (longest <= m.spacing * m.spacing) | (cnt > 1_000_000)
                for r, (a, n_r) in enumerate(zip(first, cnt)):
                    if ok[r]:
                        out_pts[todo[r]] = q[a : a + n_r]
                grow = np.ceil(cnt * (np.sqrt(longest) / m.spacing) * 1.01).astype(np.int64)
                count[todo] = np.where(ok, cnt, np.maximum(grow, cnt + 1))
                todo = todo[~ok]
            pieces.append(out_pts)
        per = [np.concatenate([knots[p, :1]] + [pieces[i][p] for i in range(K - 1)]) for p in range(P)]
        sizes = np.array([len(a) for a in per])
        return np.concatenate(per), np.repeat(np.arange(P), sizes), sizes

    def terms(self, X):
        """Weighted terms and total per particle, as a dict of arrays."""
        m = self.m
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        P = X.shape[0]
        p, pid, sizes = self._samples(X)
        f = m.field
        uav = m.uav
        min_agl = uav["min_agl_m"]
        max_agl = uav.get("max_agl_m")
        max_agl = math.inf if max_agl is None else max_agl
        ceiling = uav["max_alt_m"]
        agl = p[:, 2] - f.height(p[:, 0], p[:, 1])
        same = pid[:-1] == pid[1:]  # segments join samples of one particle
        a, b = p[:-1][same], p[1:][same]
        sid = pid[:-1][same]
        agl_a, agl_b = agl[:-1][same], agl[1:][same]
        dx, dy, dz = (b - a).T
        h2 = dx * dx + dy * dy
        seg_len = np.sqrt(h2 + dz * dz)
        bend = f.curvature * h2 / 8.0 + f.error_bound
        clr = np.minimum(agl_a, agl_b) - bend
        agl_hi = np.maximum(agl_a, agl_b) + bend
        top = np.maximum(a[:, 2], b[:, 2])
        over = dz * dz > m.tan_pitch * m.tan_pitch * h2
        climb = np.where(over, np.abs(dz) - m.tan_pitch * np.sqrt(h2), 0.0)

        def per(w):
            return np.bincount(sid, weights=w, minlength=P)

        length = per(seg_len)
        collision = per(seg_len * np.maximum(-clr, 0.0))
        clearance_def = per(seg_len * np.maximum(min_agl - np.maximum(clr, 0.0), 0.0))
        agl_excess = per(seg_len * np.maximum(agl_hi - max_agl, 0.0))
        ceiling_excess = per(seg_len * np.maximum(top - ceiling, 0.0))
        pitch_excess = per(climb)
        elevation = per(seg_len * 0.5 * (np.maximum(agl_a - min_agl, 0.0) + np.maximum(agl_b - min_agl, 0.0)))
        threat = np.zeros(P)
        if m.radars:
            e = np.zeros(len(p))
            for r in m.radars:
                e += port._exposure(r, p)
            threat = per(seg_len * 0.5 * (e[:-1][same] + e[1:][same]))
        for c in m.cylinders:
            collision = collision + per(seg_len * port._segment_penetration(c, a, b))
        sp = m.space
        outside = per(seg_len * np.maximum(port._outside(sp, a), port._outside(sp, b)))
        length_excess = np.where(length > uav["max_path_m"], (length - uav["max_path_m"]) / uav["max_path_m"], 0.0)
        l0 = m.straight
        depth = l0 * port.REF_DEPTH_M
        z_extent = max(sp["z"][1] - sp["z"][0], 1.0)
        raw_collision = collision / depth
        violation = (
            clearance_def / depth
            + agl_excess / depth
            + ceiling_excess / depth
            + outside / depth
            + pitch_excess / port.REF_DEPTH_M
            + length_excess
        )
        infeasible = (raw_collision > 0.0) | (violation > 0.0)
        w = m.w
        t = {
            "length": w["length"] * (length / l0),
            "collision": w["collision"] * raw_collision,
            "threat": w["threat"] * (threat / l0),
            "elevation": w["elevation"] * (elevation / (l0 * z_extent)),
            "penalty": w["penalty"] * violation + np.where(infeasible, w["infeasible"], 0.0),
        }
        t["total"] = t["length"] + t["collision"] + t["threat"] + t["elevation"] + t["penalty"]
        return t

    def costs(self, X):
        c = self.terms(X)["total"]
        return np.where(np.isfinite(c), c, 1e300)


class SwarmNumba:
    """agripath's cost compiled with Numba, parallel over the particles of a swarm."""

    def __init__(self, model, threads=None):
        import numba

        self.numba = numba
        self.threads = threads
        m = model
        f = m.field
        uav = m.uav
        max_agl = uav.get("max_agl_m")
        self.scalars = np.array(
            [
                f.x0, f.y0, f.inv_dx, f.inv_dy, f.max_fx, f.max_fy, f.curvature, f.error_bound,
                m.spacing, uav["min_agl_m"], math.inf if max_agl is None else max_agl, uav["max_alt_m"],
                m.tan_pitch, uav["max_path_m"], m.straight,
                m.space["x"][0], m.space["x"][1], m.space["y"][0], m.space["y"][1],
                m.space["z"][0], m.space["z"][1],
                m.w["length"], m.w["collision"], m.w["threat"], m.w["elevation"], m.w["penalty"],
                m.w["infeasible"],
            ]
        )
        self.data = np.ascontiguousarray(f.data)
        self.radars = np.array(
            [[r["center"][0], r["center"][1], r["range_m"], r["k_h"]] for r in m.radars] or np.zeros((0, 4))
        ).reshape(-1, 4)
        self.cyl = np.array(
            [
                [c["center"][0], c["center"][1], c["radius_m"], math.nan if c.get("top_m") is None else c["top_m"]]
                for c in m.cylinders
            ]
            or np.zeros((0, 4))
        ).reshape(-1, 4)
        self.start, self.goal = m.start.copy(), m.goal.copy()
        self._kernel = _numba_kernel(numba)

    def terms(self, X):
        X = np.ascontiguousarray(np.atleast_2d(np.asarray(X, dtype=np.float64)))
        if self.threads:
            self.numba.set_num_threads(self.threads)
        out = np.zeros((X.shape[0], 6))
        self._kernel(X, self.start, self.goal, self.scalars, self.data, self.radars, self.cyl, out)
        names = ["total", "length", "collision", "threat", "elevation", "penalty"]
        return {k: out[:, i] for i, k in enumerate(names)}

    def costs(self, X):
        c = self.terms(X)["total"]
        return np.where(np.isfinite(c), c, 1e300)


_KERNELS = {}

# Samples a Numba path may have (the paper's paths have about 500).
BUFFER = 50_000


def _numba_kernel(numba):
    """Compiles (once per process) the Numba kernel: the scalar loops of the hot path."""
    if "k" in _KERNELS:
        return _KERNELS["k"]
    njit, prange = numba.njit, numba.prange

    @njit(cache=False)
    def height(data, s, x, y):
        fx = min(max((x - s[0]) * s[2], 0.0), s[4])
        fy = min(max((y - s[1]) * s[3], 0.0), s[5])
        ix, iy = int(fx), int(fy)
        tx, ty = fx - ix, fy - iy
        a = data[iy, ix] + (data[iy, ix + 1] - data[iy, ix]) * tx
        b = data[iy + 1, ix] + (data[iy + 1, ix + 1] - data[iy + 1, ix]) * tx
        return a + (b - a) * ty

    @njit(cache=False)
    def sample(knots, spacing, out):
        K = knots.shape[0]
        t = np.zeros(K)
        for i in range(1, K):
            d = 0.0
            for c in range(3):
                d += (knots[i, c] - knots[i - 1, c]) ** 2
            t[i] = t[i - 1] + max(math.sqrt(d), 1e-3)
        mm = np.zeros((K, 3))
        if K >= 3:
            cc = np.zeros(K)
            dd = np.zeros((K, 3))
            for i in range(1, K - 1):
                h0 = t[i] - t[i - 1]
                h1 = t[i + 1] - t[i]
                denom = 2.0 * (h0 + h1) - h0 * cc[i - 1]
                cc[i] = h1 / denom
                for c in range(3):
                    rhs = 6.0 * ((knots[i + 1, c] - knots[i, c]) / h1 - (knots[i, c] - knots[i - 1, c]) / h0)
                    dd[i, c] = (rhs - h0 * dd[i - 1, c]) / denom
            for i in range(K - 2, 0, -1):
                for c in range(3):
                    mm[i, c] = dd[i, c] - cc[i] * mm[i + 1, c]
        n_out = 1
        out[0] = knots[0]
        coef = np.zeros((3, 4))
        cum = np.zeros(9)
        slope = np.zeros(9)
        q = np.zeros(3)
        p = np.zeros(3)
        for i in range(K - 1):
            h = t[i + 1] - t[i]
            k = h * h / 6.0
            for c in range(3):
                p0, p1 = knots[i, c], knots[i + 1, c]
                m0, m1 = mm[i, c] * k, mm[i + 1, c] * k
                coef[c, 0], coef[c, 1], coef[c, 2], coef[c, 3] = p0, p1 - p0 - 2.0 * m0 - m1, 3.0 * m0, -m0 + m1
            for c in range(3):
                q[c] = knots[i, c]
            for kk in range(1, 9):
                b = kk / 8.0
                d = 0.0
                for c in range(3):
                    p[c] = coef[c, 0] + b * (coef[c, 1] + b * (coef[c, 2] + b * coef[c, 3]))
                    d += (q[c] - p[c]) ** 2
                ln = math.sqrt(d)
                cum[kk] = cum[kk - 1] + ln
                slope[kk] = 1.0 / (ln * 8.0) if ln > 0.0 else 0.0
                for c in range(3):
                    q[c] = p[c]
            arc = cum[8]
            n = max(int(math.ceil(arc * 1.04 / spacing)), 1)
            while True:
                if n_out + n > out.shape[0]:
                    return -1  # more samples than the buffer holds: scored as unusable
                longest = 0.0
                seg = 1
                step = arc / n
                for j in range(1, n + 1):
                    if j == n:
                        for c in range(3):
                            p[c] = knots[i + 1, c]
                    else:
                        target = step * j
                        while seg < 8 and cum[seg] < target:
                            seg += 1
                        b = (seg - 1) / 8.0 + (target - cum[seg - 1]) * slope[seg]
                        for c in range(3):
                            p[c] = coef[c, 0] + b * (coef[c, 1] + b * (coef[c, 2] + b * coef[c, 3]))
                    d = 0.0
                    for c in range(3):
                        d += (out[n_out + j - 2, c] - p[c]) ** 2
                    longest = max(longest, d)
                    for c in range(3):
                        out[n_out + j - 1, c] = p[c]
                if longest <= spacing * spacing or n > 1_000_000:
                    break
                n = max(int(math.ceil(n * (math.sqrt(longest) / spacing) * 1.01)), n + 1)
            n_out += n
        return n_out

    @njit(cache=False)
    def one(x, start, goal, s, data, radars, cyl, out_row, buf):
        K = x.shape[0] // 3 + 2
        knots = np.empty((K, 3))
        knots[0] = start
        for i in range(K - 2):
            for c in range(3):
                knots[i + 1, c] = x[3 * i + c]
        knots[K - 1] = goal
        n = sample(knots, s[8], buf)
        if n < 0:
            out_row[0] = math.inf
            return
        min_agl, max_agl, ceiling, tanp = s[9], s[10], s[11], s[12]
        length = collision = clear_def = agl_ex = ceil_ex = pitch_ex = elev = threat = outside = 0.0
        prev_agl = 0.0
        prev_e = 0.0
        for k in range(n):
            px, py, pz = buf[k, 0], buf[k, 1], buf[k, 2]
            g = pz - height(data, s, px, py)
            e = 0.0
            for r in range(radars.shape[0]):
                cx, cy, rng, kh = radars[r, 0], radars[r, 1], radars[r, 2], radars[r, 3]
                dx, dy = px - cx, py - cy
                peak = kh * rng * rng
                d2 = dx * dx + dy * dy
                dome = kh * (rng * rng - d2)
                if pz < peak and abs(dx) < rng and abs(dy) < rng and d2 < rng * rng and pz < dome:
                    e += (dome - pz) / peak
            if k > 0:
                ax, ay, az = buf[k - 1, 0], buf[k - 1, 1], buf[k - 1, 2]
                dx, dy, dz = px - ax, py - ay, pz - az
                h2 = dx * dx + dy * dy
                ln = math.sqrt(h2 + dz * dz)
                bend = s[6] * h2 / 8.0 + s[7]
                clr = min(prev_agl, g) - bend
                hi = max(prev_agl, g) + bend
                length += ln
                collision += ln * max(-clr, 0.0)
                clear_def += ln * max(min_agl - max(clr, 0.0), 0.0)
                agl_ex += ln * max(hi - max_agl, 0.0)
                ceil_ex += ln * max(max(az, pz) - ceiling, 0.0)
                if dz * dz > tanp * tanp * h2:
                    pitch_ex += abs(dz) - tanp * math.sqrt(h2)
                elev += ln * 0.5 * (max(prev_agl - min_agl, 0.0) + max(g - min_agl, 0.0))
                threat += ln * 0.5 * (prev_e + e)
                for ci in range(cyl.shape[0]):
                    cx, cy, rr, top = cyl[ci, 0], cyl[ci, 1], cyl[ci, 2], cyl[ci, 3]
                    if min(ax, px) > cx + rr or max(ax, px) < cx - rr or min(ay, py) > cy + rr or max(ay, py) < cy - rr:
                        continue
                    t0, t1 = 0.0, 1.0
                    if not math.isnan(top):
                        if abs(dz) < 1e-12:
                            if az > top:
                                continue
                        else:
                            tt = (top - az) / dz
                            if dz > 0.0:
                                t1 = min(t1, tt)
                            else:
                                t0 = max(t0, tt)
                            if t0 > t1:
                                continue
                    l2 = dx * dx + dy * dy
                    tq = min(max(((cx - ax) * dx + (cy - ay) * dy) / l2, t0), t1) if l2 > 0.0 else t0
                    qx, qy = ax + tq * dx - cx, ay + tq * dy - cy
                    collision += ln * max(rr - math.sqrt(qx * qx + qy * qy), 0.0)
                oa = max(max(max(s[15] - ax, ax - s[16]), 0.0), max(max(s[17] - ay, ay - s[18]), 0.0))
                oa = max(oa, max(max(s[19] - az, az - s[20]), 0.0))
                ob = max(max(max(s[15] - px, px - s[16]), 0.0), max(max(s[17] - py, py - s[18]), 0.0))
                ob = max(ob, max(max(s[19] - pz, pz - s[20]), 0.0))
                outside += ln * max(oa, ob)
            prev_agl, prev_e = g, e
        l0 = s[14]
        depth = l0 * 100.0
        z_extent = max(s[20] - s[19], 1.0)
        length_ex = (length - s[13]) / s[13] if length > s[13] else 0.0
        raw_col = collision / depth
        viol = clear_def / depth + agl_ex / depth + ceil_ex / depth + outside / depth + pitch_ex / 100.0 + length_ex
        infeasible = raw_col > 0.0 or viol > 0.0
        out_row[1] = s[21] * (length / l0)
        out_row[2] = s[22] * raw_col
        out_row[3] = s[23] * (threat / l0)
        out_row[4] = s[24] * (elev / (l0 * z_extent))
        out_row[5] = s[25] * viol + (s[26] if infeasible else 0.0)
        out_row[0] = out_row[1] + out_row[2] + out_row[3] + out_row[4] + out_row[5]

    @njit(parallel=True, cache=False)
    def kernel(X, start, goal, s, data, radars, cyl, out):
        for i in prange(X.shape[0]):
            buf = np.empty((BUFFER, 3))
            one(X[i], start, goal, s, data, radars, cyl, out[i], buf)

    _KERNELS["k"] = kernel
    return kernel


def pso(costs, lo, hi, particles, iterations, c1, c2, w_max, w_min, seed):
    """A global-best PSO over whole-swarm cost calls: agripath's linear inertia schedule,
    positions clamped to the box, velocities to a fifth of it; (particles x (iterations + 1))
    evaluations. Returns the best cost."""
    rng = np.random.default_rng(seed)
    dim = len(lo)
    x = rng.uniform(lo, hi, size=(particles, dim))
    vmax = 0.2 * (hi - lo)
    v = rng.uniform(-vmax, vmax, size=(particles, dim))
    f = costs(x)
    pbest, pcost = x.copy(), f.copy()
    g = int(np.argmin(pcost))
    for it in range(iterations):
        w = w_max - (w_max - w_min) * it / max(iterations - 1, 1)
        r1, r2 = rng.random((particles, dim)), rng.random((particles, dim))
        v = np.clip(w * v + c1 * r1 * (pbest - x) + c2 * r2 * (pbest[g] - x), -vmax, vmax)
        x = np.clip(x + v, lo, hi)
        f = costs(x)
        better = f < pcost
        pbest[better], pcost[better] = x[better], f[better]
        g = int(np.argmin(pcost))
    return float(pcost[g])
