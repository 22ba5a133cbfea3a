"""Tables of bench/constraints/run.sh: for each scenario, each optimizer under each
constraint method: feasible runs, mean and median best cost, and the two-sided Wilcoxon
rank-sum verdict of `feasibility` and `epsilon` against `penalty` for the same optimizer
(an infeasible run ranks behind every feasible one, the ties among them shared).

The rank-sum test is the normal approximation with tie and continuity corrections that
`agripath compare` uses (crates/agripath-optim/src/stats.rs). Standard library only.
Usage: python3 bench/constraints/table.py DIR [--out FILE]
"""
import argparse
import csv
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ranksum import rank_sum_p  # noqa: E402

SCENARIOS = ["paper", "spso-christmas", "spso-christmas-metres", "hard-field"]
METHODS = ["penalty", "feasibility", "epsilon"]
ALGOS = ["pso", "cgpso", "spso", "de", "jade", "lshade", "cmaes"]


def load(path):
    runs = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            feasible = row["feasible"] == "true"
            cost = float(row["best_cost"])
            runs.setdefault(row["algorithm"], []).append((feasible, cost))
    return runs


def fmt(v):
    return "-" if v is None else f"{v:,.4f}" if v < 100 else f"{v:,.1f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--out")
    a = ap.parse_args()
    lines = []
    for sc in SCENARIOS:
        data = {m: load(os.path.join(a.dir, f"{sc}-{m}", "runs.csv")) for m in METHODS
                if os.path.exists(os.path.join(a.dir, f"{sc}-{m}", "runs.csv"))}
        if not data:
            continue
        lines.append(f"### {sc}\n")
        lines.append("| optimizer | method | feasible | mean (feasible runs) | median | vs penalty |")
        lines.append("|---|---|---|---|---|---|")
        for algo in ALGOS:
            base = None
            for m in METHODS:
                runs = data.get(m, {}).get(algo)
                if not runs:
                    continue
                keyed = [c if ok else math.inf for ok, c in runs]
                feas = [c for ok, c in runs if ok]
                mean = statistics.mean(feas) if feas else None
                med = statistics.median(keyed)
                if m == "penalty":
                    base = keyed
                    verdict = "baseline"
                elif base is None:
                    verdict = "-"
                else:
                    p, z = rank_sum_p(keyed, base)
                    verdict = ("=" if p >= 0.05 else "+" if z < 0 else "-") + f" (p = {p:.3f})"
                lines.append(
                    f"| {algo} | {m} | {len(feas)}/{len(runs)} | {fmt(mean)} | "
                    f"{'inf' if med == math.inf else fmt(med)} | {verdict} |")
        lines.append("")
    lines.append("`+`: lower best costs than the same optimizer under `penalty` (two-sided "
                 "Wilcoxon rank-sum, p < 0.05; an infeasible run ranks behind every feasible "
                 "one); `-`: higher; `=`: no significant difference.")
    text = "\n".join(lines)
    print(text)
    if a.out:
        tmp = a.out + ".tmp"
        with open(tmp, "w") as f:
            f.write("# Constraint handling (bench/constraints/run.sh)\n\n")
            f.write("Each optimizer under each `planner.constraints` method, 30 seeded runs "
                    "(seeds 1..=30) at the scenario's equal budget. Written by "
                    "bench/constraints/table.py.\n\n")
            f.write(text + "\n")
        os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
