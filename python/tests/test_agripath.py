"""The Python package against the command line: same plans, same costs, clear errors.

Needs the `agripath` binary of the same checkout: $AGRIPATH_BIN, else target/debug/agripath.
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

import agripath

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("AGRIPATH_BIN", str(ROOT / "target" / "debug" / "agripath"))


def cli(*args):
    out = subprocess.run([BIN, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def timeless(v):
    """The JSON without what depends on the clock."""
    if isinstance(v, dict):
        return {k: timeless(x) for k, x in v.items() if "time" not in k and k != "elapsed_at"}
    if isinstance(v, list):
        return [timeless(x) for x in v]
    return v


def test_plan_equals_the_command_line_json():
    ours = agripath.plan("paper", algo="pso", seed=2, particles=20, iterations=10)
    theirs = cli("plan", "paper", "--algo", "pso", "--seed", "2", "--particles", "20",
                 "--iterations", "10", "--format", "json", "--quiet")
    assert timeless(ours.to_dict()) == timeless(theirs)
    assert ours.path.shape == (len(theirs["path"]), 3)
    assert ours.control_points.shape == (3, 3)
    assert ours.history.ndim == 1 and len(ours.history) == 10
    assert ours.cost["total"] == theirs["cost"]["total"]


def test_auto_and_missions_plan_as_the_command_line():
    ours = agripath.plan("inspection", seed=1, particles=10, iterations=5)
    theirs = cli("plan", "inspection", "--seed", "1", "--particles", "10", "--iterations", "5",
                 "--format", "json", "--quiet")
    assert timeless(ours.to_dict()) == timeless(theirs)


def test_a_dict_scenario_plans_like_its_file():
    text = subprocess.run([BIN, "scenario", "show", "paper"], check=True, capture_output=True,
                          text=True).stdout
    table = tomllib.loads(text)
    a = agripath.plan(table, seed=3, particles=10, iterations=5)
    b = agripath.plan("paper", seed=3, particles=10, iterations=5)
    assert a.cost == b.cost and np.array_equal(a.path, b.path)
    # Resolved by the same request builder as the command line: a dict is an inline source.
    assert a.to_dict()["source"]["kind"] == "inline"
    assert a.to_dict()["source"]["location"] == "<dict>"
    assert b.to_dict()["source"]["kind"] == "builtin"


def test_problem_cost_equals_agripath_evaluate():
    problem = agripath.Problem("paper")
    assert problem.dim == 9
    lo, hi = problem.bounds
    X = np.random.default_rng(7).uniform(lo, hi, size=(40, problem.dim))
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(X.tolist(), f)
    try:
        ref = cli("evaluate", "paper", "--vectors", f.name)
    finally:
        os.unlink(f.name)
    got = problem.cost(X)
    assert got.shape == (40,)
    assert [float(c) for c in got] == [r["cost"]["total"] for r in ref]
    e = problem.evaluate(X[0])
    assert e["cost"]["total"] == ref[0]["cost"]["total"]
    assert e["feasible"] == ref[0]["feasible"] and len(e["violations"]) == ref[0]["violations"]
    assert e["path"].shape[1] == 3


def test_problem_gradient_equals_agripath_evaluate_and_differences():
    problem = agripath.Problem("paper")
    lo, hi = problem.bounds
    X = np.random.default_rng(8).uniform(lo, hi, size=(5, problem.dim))
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(X.tolist(), f)
    try:
        ref = cli("evaluate", "paper", "--vectors", f.name, "--gradient")
    finally:
        os.unlink(f.name)
    G = problem.gradient(X)
    assert G.shape == (5, problem.dim)
    assert [list(map(float, g)) for g in G] == [r["gradient"] for r in ref]
    # Along a direction, the gradient predicts the change of the cost (both moved vectors
    # as feasible as the first, so the fixed cost of an infeasible path cancels).
    d = np.random.default_rng(9).uniform(-1.0, 1.0, problem.dim) * (hi - lo)
    h = 1e-8
    for x, g in zip(X, G):
        a, b = problem.cost(np.stack([x + h * d, x - h * d]))
        fd = (a - b) / (2 * h)
        assert abs(fd - float(g @ d)) <= 1e-3 * max(abs(fd), 1e-3), (fd, float(g @ d))
    assert problem.gradient(X[0]).shape == (1, problem.dim)
    with pytest.raises(ValueError, match="columns"):
        problem.gradient(np.zeros((2, 4)))


def test_a_polyline_scores_like_the_same_path_planned():
    plan = cli("plan", "paper", "--algo", "auto", "--format", "json", "--quiet")
    problem = agripath.Problem("paper")
    e = problem.evaluate_path(np.asarray(plan["path"]))
    assert e["cost"] == plan["cost"] and e["feasible"] is True
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump([plan["path"]], f)
    try:
        ref = cli("evaluate", "paper", "--path", f.name)
    finally:
        os.unlink(f.name)
    assert ref[0]["cost"] == e["cost"]
    with pytest.raises(ValueError, match="polyline: starts at"):
        problem.evaluate_path([[0, 0, 0], [20000, 0, 100]])
    with pytest.raises(ValueError, match="shape"):
        problem.evaluate_path([1, 2, 3])


def test_thread_count_does_not_change_results():
    a = agripath.plan("paper", seed=4, particles=16, iterations=8, threads=1)
    b = agripath.plan("paper", seed=4, particles=16, iterations=8, threads=2)
    assert timeless(a.to_dict()) == timeless(b.to_dict())
    problem = agripath.Problem("paper")
    X = np.random.default_rng(1).uniform(*problem.bounds, size=(64, problem.dim))
    assert np.array_equal(problem.cost(X, threads=1), problem.cost(X, threads=2))


def test_pyswarms_runs_on_problem_cost():
    import pyswarms as ps

    problem = agripath.Problem("paper", set={"planner.control_points": 3})
    np.random.seed(5)
    opt = ps.single.GlobalBestPSO(n_particles=40, dimensions=problem.dim,
                                  options={"c1": 1.5, "c2": 1.5, "w": 0.6}, bounds=problem.bounds)
    best, pos = opt.optimize(problem.cost, iters=60, verbose=False)
    e = problem.evaluate(pos)
    assert e["cost"]["total"] == pytest.approx(best, rel=0, abs=0)
    # Feasible exactly when nothing is broken, and then clear of the terrain along every segment.
    assert e["feasible"] == (len(e["violations"]) == 0)
    if e["feasible"]:
        assert e["min_clearance_bound_m"] >= 50.0


def test_scipy_differential_evolution_runs_on_problem():
    from scipy.optimize import differential_evolution

    problem = agripath.Problem("paper")
    lo, hi = problem.bounds
    r = differential_evolution(lambda x: float(problem.cost(x)[0]), list(zip(lo, hi)),
                               maxiter=3, popsize=5, seed=1, polish=False)
    assert r.fun == problem.evaluate(r.x)["cost"]["total"]


def test_bad_scenarios_raise_with_the_key():
    with pytest.raises(agripath.ScenarioError, match="uav.min_agl_m"):
        agripath.plan("paper", set={"uav.min_agl_m": -5})
    with pytest.raises(agripath.ScenarioError, match="no-such-file.toml"):
        agripath.plan("no-such-file.toml")
    with pytest.raises(agripath.ScenarioError, match="spead_m|spread_m|unknown"):
        agripath.plan({"name": "x", "terrain": {"base_m": 0, "mountains": [{"spead_m": 1}]}})
    with pytest.raises(ValueError):  # ScenarioError is a ValueError
        agripath.Problem("paper", set={"planner.control_points": 0})
    with pytest.raises(TypeError, match="unknown setting"):
        agripath.plan("paper", partciles=5)
    with pytest.raises(ValueError, match="unknown algorithm"):
        agripath.plan("paper", algo="nope")


def test_bad_vectors_are_refused():
    problem = agripath.Problem("paper")
    X = np.zeros((3, problem.dim))
    X[1, 4] = np.nan
    with pytest.raises(ValueError, match="row 1"):
        problem.cost(X)
    with pytest.raises(ValueError, match="columns"):
        problem.cost(np.zeros((2, problem.dim + 1)))
    with pytest.raises(ValueError, match="needs 9 numbers"):
        problem.evaluate([1.0, 2.0])


def test_a_rust_panic_becomes_an_exception():
    with pytest.raises(RuntimeError, match="internal error"):
        agripath._core._panic_for_test()


def test_compare_returns_the_command_line_json():
    ours = agripath.compare("paper", algos=["pso", "cgpso"], runs=2, particles=10, iterations=4,
                            reference=False)
    theirs = cli("compare", "paper", "--algos", "pso,cgpso", "--runs", "2", "--particles", "10",
                 "--iterations", "4", "--no-reference", "--format", "json", "--quiet")
    assert timeless(ours) == timeless(theirs)


@pytest.mark.parametrize(
    "call",
    [
        "agripath.plan('paper', particles=200, iterations=1000000)",
        "agripath.plan('paper', particles=200, iterations=1000000, threads=2)",
        "agripath.compare('paper', runs=50, particles=200, iterations=100000, reference=False)",
    ],
)
def test_ctrl_c_stops_a_long_run(call):
    code = "import agripath; " + call
    p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    time.sleep(3)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != 0
    assert "KeyboardInterrupt" in err
    assert time.monotonic() - t0 < 30


def test_progress_only_when_asked(capfd):
    agripath.plan("paper", particles=8, iterations=3)
    assert capfd.readouterr().err == ""
    agripath.plan("paper", particles=8, iterations=3, progress=True)
    assert "3/3 it" in capfd.readouterr().err


def paper_table():
    text = subprocess.run([BIN, "scenario", "show", "paper"], check=True, capture_output=True,
                          text=True).stdout
    return tomllib.loads(text)


def test_hostile_vectors_raise_and_the_interpreter_lives_on():
    problem = agripath.Problem("paper")
    for v in (1e9, 1e12, 1e200, 1e308):
        with pytest.raises(ValueError, match="a path may be"):
            problem.cost(np.full((1, problem.dim), v))
        with pytest.raises(ValueError, match="a path may be"):
            problem.evaluate(np.full(problem.dim, v))
    with pytest.raises(ValueError, match=r"got shape \(2, 3, 3\)"):
        problem.cost(np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match=r"got shape \(3, 3\)"):
        problem.evaluate(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="threads: must be between 1 and 256"):
        problem.cost(np.zeros((1, problem.dim)), threads=100000)
    with pytest.raises(ValueError, match="threads: must be between 1 and 256"):
        agripath.plan("paper", particles=4, iterations=1, threads=0)
    with pytest.raises(ValueError, match="seed: must be between 0 and"):
        agripath.plan("paper", seed=-1)
    with pytest.raises(ValueError, match="budget: must be between 1 and 1000000000"):
        agripath.compare("paper", runs=2, budget=10**12)
    with pytest.raises(TypeError, match="seed: must be a whole number"):
        agripath.plan("paper", seed=1.5)
    # Still here, and still right.
    lo, hi = problem.bounds
    x = (lo + hi) / 2
    assert problem.cost(x)[0] == problem.evaluate(x)["cost"]["total"]


def threads_now():
    with open("/proc/self/status") as f:
        return int(next(line for line in f if line.startswith("Threads:")).split()[1])


def test_thread_pools_are_bounded():
    problem = agripath.Problem("paper")
    X = np.tile((problem.bounds[0] + problem.bounds[1]) / 2, (4, 1))
    want = problem.cost(X, threads=1)
    for t in range(1, 201):
        assert np.array_equal(problem.cost(X, threads=t), want)
    time.sleep(0.5)  # the replaced pools' threads end on their own
    # One kept pool (at most 200 threads) and the default one: before, one pool per count
    # was kept, 20,100 threads.
    assert threads_now() < 200 + 2 * os.cpu_count() + 50, threads_now()


def test_a_dict_scenario_names_the_key_of_a_bad_value():
    base = paper_table()
    cases = [
        (("uav", "max_pitch_deg"), float("nan"), r"uav.max_pitch_deg: must be a finite number"),
        (("uav", "max_pitch_deg"), None, r"uav.max_pitch_deg: None has no TOML value"),
        (("terrain", "mountains"), [None], r"terrain.mountains\[0\]: None"),
        (("uav", "mass_kg"), object(), r"uav.mass_kg: a value of type object"),
    ]
    for (section, key), value, message in cases:
        table = json.loads(json.dumps(base))
        table[section][key] = value
        with pytest.raises((ValueError, TypeError), match=message):
            agripath.plan(table, particles=4, iterations=1)
    # NumPy scalars and arrays are numbers and lists.
    table = json.loads(json.dumps(base))
    table["uav"]["max_pitch_deg"] = np.float64(30.0)
    table["start"]["position"] = np.array(table["start"]["position"])
    a = agripath.plan(table, seed=3, particles=10, iterations=5)
    b = agripath.plan("paper", seed=3, particles=10, iterations=5)
    assert a.cost == b.cost
    # A list of two million values is refused before it is converted.
    table = json.loads(json.dumps(base))
    table["terrain"]["mountains"] = [0.0] * 2_000_000
    t0 = time.monotonic()
    with pytest.raises(ValueError, match="more than 1000000 values"):
        agripath.plan(table)
    assert time.monotonic() - t0 < 5
    table["terrain"]["mountains"] = np.zeros(2_000_000)
    with pytest.raises(ValueError, match="more than 1000000 values"):
        agripath.plan(table)
