"""agripath's `auto` against OMPL's planners on the same worlds, in the same run.

    python3 compare.py --agripath BIN --peer PEER [--seeds N] [--out FILE]

For `paper` and the hard field: writes the peer's world (world.py), checks the peer's
compiled constraints against agripath (random polylines: none the peer calls valid may be
infeasible under agripath's model), then for each seed plans with `agripath plan --algo
auto` and gives OMPL's RRT-Connect (first solution, then the simplifier), Informed RRT* and
BIT* the same wall time; every OMPL path is scored by `agripath evaluate --path`. Then the
anytime table: at each of --budgets (ms), `auto --time-limit` against BIT* and Informed
RRT* given the same time. Prints the tables (also written to --out).
"""

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENARIOS = [("paper", "paper"), ("hard field", os.path.join(ROOT, "scenarios", "hard-field.toml"))]


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def score(agripath, scenario, paths):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(paths, f)
    try:
        return json.loads(run(agripath, "evaluate", scenario, "--path", f.name))
    finally:
        os.unlink(f.name)


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--agripath", required=True)
    ap.add_argument("--peer", required=True)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--checks", type=int, default=2000)
    ap.add_argument("--budgets", default="5,10,20,50,100,200",
                    help="time budgets in ms for the anytime table ('' for none)")
    ap.add_argument("--out")
    a = ap.parse_args()
    budgets = [float(b) / 1000 for b in a.budgets.split(",") if b.strip()]
    lines = []
    work = tempfile.mkdtemp()
    for name, scenario in SCENARIOS:
        resolved = os.path.join(work, "scenario.json")
        with open(resolved, "w") as f:
            f.write(run(a.agripath, "scenario", "show", scenario, "--format", "json"))
        plans = []
        for seed in range(1, a.seeds + 1):
            p = json.loads(run(a.agripath, "plan", scenario, "--algo", "auto", "--seed", str(seed),
                               "--threads", "2", "--format", "json", "--quiet"))
            plans.append(p)
        world = os.path.join(work, "world")
        with open(world, "w") as f:
            f.write(run(sys.executable, os.path.join(HERE, "world.py"), resolved,
                        repr(plans[0]["terrain_error_bound_m"])))
        # The peer's checks against agripath's model on random polylines.
        checks = json.loads(run(a.peer, world, "check", str(a.checks), "1"))
        scored = score(a.agripath, scenario, [c["path"] for c in checks])
        valid = [c["valid"] for c in checks]
        feasible = [s["feasible"] for s in scored]
        wrong = sum(1 for v, f in zip(valid, feasible) if v and not f)
        agree = sum(1 for v, f in zip(valid, feasible) if v == f)
        if wrong:
            sys.exit(f"{name}: {wrong} polylines valid for the peer are infeasible under agripath")
        # Near the boundary: RRT-Connect's simplified paths with every inner corner moved by
        # Gaussian noise (sigma 150 m), a mix of valid and invalid polylines.
        rng = random.Random(5)
        near = []
        for seed in range(1, 21):
            out = json.loads(run(a.peer, world, "rrtconnect", "1.0", str(seed)))
            if not out["solved"]:
                continue
            for _ in range(25):
                path = [out["path"][0]] + [[v + rng.gauss(0, 150) for v in q]
                                           for q in out["path"][1:-1]] + [out["path"][-1]]
                near.append(path)
        listing = os.path.join(work, "near.txt")
        with open(listing, "w") as f:
            for path in near:
                f.write(" ".join([str(len(path))] + [repr(v) for q in path for v in q]) + "\n")
        near_valid = json.loads(run(a.peer, world, "verify", listing, "0"))
        near_feasible = [s["feasible"] for s in score(a.agripath, scenario, near)]
        near_wrong = sum(1 for v, f in zip(near_valid, near_feasible) if v and not f)
        if near_wrong:
            sys.exit(f"{name}: {near_wrong} perturbed polylines valid for the peer are infeasible under agripath")
        lines.append(f"### {name}\n")
        lines.append(f"Constraint check: {len(checks)} random polylines start -> p -> goal: the peer "
                     f"calls {sum(valid)} valid, agripath {sum(feasible)} feasible; they agree on "
                     f"{agree}. {len(near)} perturbed RRT-Connect paths (corners moved by 150 m): "
                     f"the peer calls {sum(near_valid)} valid, agripath {sum(near_feasible)} feasible; "
                     f"they agree on {sum(1 for v, f in zip(near_valid, near_feasible) if v == f)}. "
                     f"No polyline the peer calls valid is infeasible under agripath "
                     f"(its checks are the stricter).\n")
        rows = {"auto": {"first": [], "time": [], "length": [], "cost": [], "feasible": 0}}
        for p in plans:
            r = rows["auto"]
            r["first"].append(p["auto"]["first_feasible_time_s"])
            r["time"].append(p["time_s"])
            r["length"].append(p["length_m"])
            r["cost"].append(p["cost"]["total"])
            r["feasible"] += p["feasible"]
        for planner in ["rrtconnect", "informedrrtstar", "bitstar"]:
            r = rows.setdefault(planner, {"first": [], "time": [], "length": [], "cost": [],
                                          "feasible": 0, "solved": 0})
            paths = []
            for seed, p in enumerate(plans, start=1):
                budget = 1.0 if planner == "rrtconnect" else p["time_s"]
                out = json.loads(run(a.peer, world, planner, repr(budget), str(seed)))
                if not out["solved"]:
                    continue
                r["solved"] += 1
                r["first"].append(out["first_s"])
                r["time"].append(out["total_s"])
                r["length"].append(out["length_m"])
                paths.append(out["path"])
            for s in score(a.agripath, scenario, paths) if paths else []:
                r["cost"].append(s["cost"]["total"])
                r["feasible"] += s["feasible"]
        n = len(plans)
        lines.append("| planner | solved | feasible under agripath | first feasible path (median) "
                     "| time (median) | length km (mean) | agripath cost (mean) |")
        lines.append("|---|---|---|---|---|---|---|")
        label = {"auto": "agripath auto", "rrtconnect": "OMPL RRT-Connect + simplifier",
                 "informedrrtstar": "OMPL Informed RRT* (auto's time)",
                 "bitstar": "OMPL BIT* (auto's time)"}
        for k, r in rows.items():
            solved = r.get("solved", n)
            mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
            lines.append(f"| {label[k]} | {solved}/{n} | {r['feasible']}/{solved} | "
                         f"{1000 * median(r['first']):.2f} ms | {1000 * median(r['time']):.1f} ms | "
                         f"{mean(r['length']) / 1000:.2f} | {mean(r['cost']):.4f} |")
        lines.append("")
        if budgets:
            lines.extend(anytime(a, scenario, world, budgets))
    text = "\n".join(lines)
    print(text)
    if a.out:
        tmp = a.out + ".tmp"
        with open(tmp, "w") as f:
            f.write("# agripath auto against OMPL (bench/ompl/run.sh)\n\n")
            f.write(f"{a.seeds} seeds per planner, 2 threads for agripath (OMPL's planners use one). "
                    "Written by bench/ompl/compare.py.\n\n")
            f.write(text + "\n")
        os.replace(tmp, a.out)


def anytime(a, scenario, world, budgets):
    """The anytime table of one scenario: at each budget, `auto --time-limit` against BIT*
    and Informed RRT* given the same seconds, median agripath cost over the seeds (a run
    without a feasible path counts as infinitely dear), and how far past its limit `auto`
    came back (its own `time_s`, which starts after the world is built)."""
    out = [f"Anytime, {a.seeds} seeds per budget (median agripath cost; inf: fewer than half "
           "of the runs feasible):\n",
           "| budget | auto --time-limit | auto: most over the limit | BIT* | Informed RRT* "
           "| auto no dearer than the better |",
           "|---|---|---|---|---|---|"]
    for b in budgets:
        costs, over = [], []
        for seed in range(1, a.seeds + 1):
            p = json.loads(run(a.agripath, "plan", scenario, "--algo", "auto", "--seed", str(seed),
                               "--threads", "2", "--time-limit", repr(b), "--format", "json",
                               "--quiet"))
            costs.append(p["cost"]["total"] if p["feasible"] else float("inf"))
            over.append(p["time_s"] - b)
        peers = {}
        for planner in ["bitstar", "informedrrtstar"]:
            found, paths = [], []
            for seed in range(1, a.seeds + 1):
                o = json.loads(run(a.peer, world, planner, repr(b), str(seed)))
                if o["solved"]:
                    paths.append(o["path"])
            scored = score(a.agripath, scenario, paths) if paths else []
            found = [s["cost"]["total"] if s["feasible"] else float("inf") for s in scored]
            found += [float("inf")] * (a.seeds - len(found))
            peers[planner] = median(found)
        auto = median(costs)
        better = min(peers.values())
        out.append(f"| {1000 * b:g} ms | {auto:.4f} | {1000 * max(over):+.2f} ms | "
                   f"{peers['bitstar']:.4f} | {peers['informedrrtstar']:.4f} | "
                   f"{'yes' if auto <= better else 'no'} |")
    out.append("")
    return out


if __name__ == "__main__":
    main()
