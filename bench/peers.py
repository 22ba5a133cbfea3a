"""agripath side by side with pyswarms and mealpy on the same problem and the same work.

Run through `bash bench/run.sh` (builds agripath, makes the virtual environment). Steps:
1. The NumPy port of agripath's cost (agripath_numpy.py) must agree with `agripath evaluate`
   on fixed decision vectors (straight line, a known detour, random vectors): asserted.
2. agripath's pso and cgpso, pyswarms' GlobalBestPSO and mealpy's OriginalPSO each run the
   scenario with 100 particles for 10,100 evaluations (agripath's 100 iterations plus the
   initial swarm), several seeds each. Times cover the optimisation only: agripath reports
   its run time in the plan JSON; the Python runs are timed around the optimiser call.
3. A Markdown table on standard output (and in --out if given).
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import agripath_numpy  # noqa: E402
import agripath_swarm  # noqa: E402

DETOUR = [9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3]
TERMS = ["total", "length", "collision", "threat", "elevation", "penalty"]


def agripath_json(binary, *args):
    out = subprocess.run([binary, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def fixed_vectors(model, count):
    """The agreement checks' decision vectors: the straight line, the known detour (3 control
    points) and seeded random ones."""
    rng = np.random.default_rng(20261212)
    n = model.planner["control_points"]
    s, g = model.start, model.goal
    vectors = [[float(v) for i in range(1, n + 1) for v in s + (g - s) * i / (n + 1)]]
    if n == 3:
        vectors.append(DETOUR)
    while len(vectors) < count:
        vectors.append([float(v) for v in rng.uniform(model.lo, model.hi)])
    return vectors


def agripath_evaluate(binary, scenario_name, vectors):
    """`agripath evaluate` of the vectors: one result per vector."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(vectors, f)
        path = f.name
    try:
        return agripath_json(binary, "evaluate", scenario_name, "--vectors", path)
    finally:
        os.unlink(path)


def check_terms(name, theirs, term):
    """Asserts that `term(i, k)` equals agripath's term `k` of vector `i`; returns the largest
    relative difference."""
    worst = 0.0
    for i, ref in enumerate(theirs):
        for k in TERMS:
            a, b = float(term(i, k)), ref["cost"][k]
            diff = abs(a - b) / max(1.0, abs(b))
            worst = max(worst, diff)
            assert diff < 1e-9, f"{name}, vector {i}, term {k}: {a!r} vs agripath {b!r}"
    feasible = sum(1 for r in theirs if r["feasible"])
    print(
        f"{name} agrees with `agripath evaluate` on {len(theirs)} vectors ({feasible} feasible): "
        f"largest relative difference {worst:.2e} over {len(TERMS)} terms",
        file=sys.stderr,
    )
    return worst


def check_port(model, vectors, theirs):
    """The per-path NumPy port against agripath."""
    ours = [model.breakdown(x) for x in vectors]
    return check_terms("port", theirs, lambda i, k: ours[i][k])


def check_swarm(peer, name, vectors, theirs):
    """A whole-swarm peer against agripath, all vectors in one call."""
    ours = peer.terms(np.array(vectors))
    return check_terms(name, theirs, lambda i, k: ours[k][i])


def run_swarm_peer(peer, model, seed, particles, iterations, p):
    t0 = time.perf_counter()
    cost = agripath_swarm.pso(
        peer.costs, model.lo, model.hi, particles, iterations, p["c1"], p["c2"], p["w_max"], p["w_min"], seed
    )
    return time.perf_counter() - t0, cost, particles * (iterations + 1)


def fresh_plan_wall(binary, scenario_name, runs):
    """Wall time of a fresh `agripath plan NAME` as a new user runs it: process start,
    scenario, world, optimisation and the JSON on standard output (seconds, sorted)."""
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([binary, "plan", scenario_name, "--format", "json"], check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return sorted(times)


def run_agripath(binary, scenario_name, algo, seed, threads):
    plan = agripath_json(
        binary, "plan", scenario_name, "--algo", algo, "--seed", str(seed),
        "--threads", str(threads), "--format", "json", "--quiet",
    )
    return plan["time_s"], plan["cost"]["total"], plan["evaluations"]


def run_pyswarms(model, seed, particles, evaluations, settings):
    import pyswarms as ps

    np.random.seed(seed)
    iters = evaluations // particles  # pyswarms scores the swarm once per iteration
    opt = ps.single.GlobalBestPSO(
        n_particles=particles,
        dimensions=len(model.lo),
        options={"c1": settings["c1"], "c2": settings["c2"], "w": settings["w"]},
        bounds=(model.lo, model.hi),
        bh_strategy="nearest",
    )
    t0 = time.perf_counter()
    cost, _ = opt.optimize(model.swarm_cost, iters=iters, verbose=False)
    return time.perf_counter() - t0, float(cost), iters * particles


def run_mealpy(model, seed, particles, evaluations, settings):
    from mealpy import FloatVar, PSO

    epochs = evaluations // particles - 1  # the initial population, then one per epoch
    problem = {
        "obj_func": model.cost,
        "bounds": FloatVar(lb=model.lo.tolist(), ub=model.hi.tolist()),
        "minmax": "min",
        "log_to": None,
    }
    opt = PSO.OriginalPSO(
        epoch=epochs, pop_size=particles, c1=settings["c1"], c2=settings["c2"],
        w=settings["w"],
    )
    t0 = time.perf_counter()
    best = opt.solve(problem, seed=seed)
    return time.perf_counter() - t0, float(best.target.fitness), (epochs + 1) * particles


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--agripath", required=True)
    ap.add_argument("--scenario", default="paper")
    ap.add_argument("--runs", type=int, default=10, help="seeds per agripath algorithm")
    ap.add_argument("--python-runs", type=int, default=3, help="seeds per Python tool")
    ap.add_argument("--vectors", type=int, default=50)
    ap.add_argument("--check-only", action="store_true", help="only assert the port agrees")
    ap.add_argument("--out", help="also write the table to this file")
    args = ap.parse_args()

    scenario = agripath_json(args.agripath, "scenario", "show", args.scenario, "--format", "json")
    model = agripath_numpy.CostModel(scenario)
    vectors = fixed_vectors(model, args.vectors)
    theirs = agripath_evaluate(args.agripath, args.scenario, vectors)
    check_port(model, vectors, theirs)
    swarm_np = agripath_swarm.SwarmNumpy(model)
    check_swarm(swarm_np, "NumPy swarm", vectors, theirs)
    swarm_nb = agripath_swarm.SwarmNumba(model)
    check_swarm(swarm_nb, "Numba swarm", vectors, theirs)
    if args.check_only:
        return

    p = scenario["planner"]
    particles = p["particles"]
    evaluations = particles * (p["iterations"] + 1)
    # Python PSOs take one inertia weight: the middle of agripath's linear PSO schedule.
    settings = {"c1": p["c1"], "c2": p["c2"], "w": 0.5 * (p["w_max"] + p["w_min"])}
    rows = []
    for algo in ["pso", "cgpso"]:
        for threads in [1, os.cpu_count() or 1]:
            results = [
                run_agripath(args.agripath, args.scenario, algo, seed, threads)
                for seed in range(1, args.runs + 1)
            ]
            rows.append((f"agripath {algo}", f"{threads} thread{'s' if threads > 1 else ''}", results))
    # The strongest peers: the whole swarm per cost call, in NumPy and in Numba.
    peers = [("NumPy swarm-vectorised PSO", "1 thread (NumPy)", swarm_np)]
    for threads in [1, os.cpu_count() or 1]:
        label = f"{threads} thread{'s' if threads > 1 else ''} (Numba)"
        peers.append(("Numba parallel PSO", label, agripath_swarm.SwarmNumba(model, threads)))
    for name, label, peer in peers:
        results = [
            run_swarm_peer(peer, model, seed, particles, p["iterations"], p)
            for seed in range(1, args.python_runs + 1)
        ]
        print(f"{name} {label}: {statistics.median(r[0] for r in results):.3f} s a run", file=sys.stderr)
        rows.append((name, label, results))
    for name, fn in [("pyswarms GlobalBestPSO", run_pyswarms), ("mealpy OriginalPSO", run_mealpy)]:
        results = []
        for seed in range(1, args.python_runs + 1):
            results.append(fn(model, seed, particles, evaluations, settings))
            print(f"{name} seed {seed}: {results[-1][0]:.1f} s, cost {results[-1][1]:.4f}", file=sys.stderr)
        rows.append((name, "1 thread (NumPy)", results))

    def median_time(name, label=None):
        return statistics.median(
            r[0] for n, l, res in rows if n == name and (label is None or l == label) for r in res
        )

    t_pyswarms = median_time("pyswarms GlobalBestPSO")
    t_mealpy = median_time("mealpy OriginalPSO")
    t_numpy = median_time("NumPy swarm-vectorised PSO")
    lines = [
        f"Scenario `{args.scenario}`, {particles} particles, {p['control_points']} control points, "
        f"sample spacing {p['sample_spacing_m']} m; medians over the seeds. The Numba column "
        "compares with Numba on the same number of threads.",
        "",
        "| tool | threads | runs | evaluations | time per run | time per evaluation | best cost (median) "
        "| best cost (best) | faster than NumPy swarm | faster than Numba | faster than pyswarms "
        "| faster than mealpy |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, threads, results in rows:
        t = statistics.median(r[0] for r in results)
        costs = [r[1] for r in results]
        evals = results[0][2]
        if name.startswith("agripath"):
            n_threads = threads.split()[0]
            t_numba = median_time(
                "Numba parallel PSO", f"{n_threads} thread{'s' if n_threads != '1' else ''} (Numba)"
            )
            ups = f"{t_numpy / t:.0f} x | {t_numba / t:.1f} x | {t_pyswarms / t:.0f} x | {t_mealpy / t:.0f} x"
        else:
            ups = " | | | "
        lines.append(
            f"| {name} | {threads} | {len(results)} | {evals:,} | {t:.3f} s | {t / evals * 1e6:.1f} µs "
            f"| {statistics.median(costs):.4f} | {min(costs):.4f} | {ups} |"
        )
    walls = fresh_plan_wall(args.agripath, args.scenario, 20)
    lines += [
        "",
        f"A fresh `agripath plan {args.scenario} --format json` (process start to the last byte of "
        f"output, all cores), 20 runs: median {statistics.median(walls) * 1e3:.0f} ms, fastest "
        f"{walls[0] * 1e3:.0f} ms, slowest {walls[-1] * 1e3:.0f} ms.",
    ]
    table = "\n".join(lines)
    print(table)
    if args.out:
        with open(args.out + ".partial", "w") as f:
            f.write(table + "\n")
        os.replace(args.out + ".partial", args.out)


if __name__ == "__main__":
    main()
