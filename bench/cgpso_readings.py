#!/usr/bin/env python3
"""The two readings of CGPSO's Step 3 (planner.mutation_target) against each other and
against PSO, over 30 seeds at equal budgets, at three mutation scales, on three scenarios.

Standard library only. Usage (from the repository root, after `cargo build --release`):

    python3 bench/cgpso_readings.py [--agripath target/release/agripath] [--runs 30]

Prints a Markdown table. The rank-sum test is the one `agripath compare` uses
(two-sided Wilcoxon rank-sum, normal approximation with tie and continuity corrections).
"""

import argparse
import csv
import json
import math
import os
import subprocess
import tempfile

from ranksum import rank_sum_p

SCENARIOS = ["paper", "scenarios/spso-christmas-metres.toml", "scenarios/hard-field.toml"]
TARGETS = ["global-best", "each-particle"]
SIGMAS = ["0.01", "0.1", "0.3"]


def costs(binary, scenario, target, sigma, runs, out):
    subprocess.run(
        [binary, "compare", scenario, "--algos", "pso,cgpso", "--runs", str(runs),
         "--no-reference", "--quiet", "--out", out,
         "--set", f"planner.mutation_target={target}",
         "--set", f"planner.mutation_sigma={sigma}"],
        check=True, stdout=subprocess.DEVNULL)
    by = {"pso": [], "cgpso": []}
    feasible = {"pso": 0, "cgpso": 0}
    with open(os.path.join(out, "runs.csv")) as f:
        for row in csv.DictReader(f):
            # The model's cost (an infeasible path's includes its penalties), as `compare`
            # ranks runs.
            by[row["algorithm"]].append(float(row["best_cost"]))
            feasible[row["algorithm"]] += row["feasible"] == "true"
    with open(os.path.join(out, "summary.json")) as f:
        vs = json.load(f)["algorithms"]["cgpso"]["versus_baseline"]
    return by, feasible, vs


def fmt(v):
    m = sum(v) / len(v)
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return f"{m:.4f} ± {s:.4f}"


def median(v):
    s = sorted(v)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--agripath", default="target/release/agripath")
    ap.add_argument("--runs", type=int, default=30)
    args = ap.parse_args()
    print("| scenario | mutation_sigma | reading | best cost, mean ± std | median | feasible | vs PSO | each-particle vs global-best |")
    print("|---|---|---|---|---|---|---|---|")
    for sc in SCENARIOS:
        pso_shown = False
        for sigma in SIGMAS:
            got = {}
            for t in TARGETS:
                with tempfile.TemporaryDirectory() as out:
                    got[t] = costs(args.agripath, sc, t, sigma, args.runs, out)
            if not pso_shown:
                by, feas, _ = got["global-best"]
                print(f"| {os.path.basename(sc)} | - | PSO | {fmt(by['pso'])} | {median(by['pso']):.4f} | {feas['pso']}/{args.runs} | baseline | |")
                pso_shown = True
            p, z = rank_sum_p(got["each-particle"][0]["cgpso"], got["global-best"][0]["cgpso"])
            verdict = "=" if p >= 0.05 else ("+ (lower)" if z < 0 else "- (higher)")
            for t in TARGETS:
                by, feas, vs = got[t]
                cell = f"{verdict} (p = {p:.3f})" if t == "each-particle" else ""
                print(f"| {os.path.basename(sc)} | {sigma} | {t} | {fmt(by['cgpso'])} | {median(by['cgpso']):.4f} | {feas['cgpso']}/{args.runs} | {vs['verdict']} (p = {vs['p']:.3f}) | {cell} |")


if __name__ == "__main__":
    main()
