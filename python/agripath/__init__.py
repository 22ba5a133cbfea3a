"""agripath from Python: plan, compare and score UAV inspection paths.

    import agripath
    plan = agripath.plan("paper", algo="cgpso", seed=1, particles=50)
    plan.feasible, plan.cost["total"], plan.path.shape
    problem = agripath.Problem("paper")
    problem.cost(X)            # X: (n, problem.dim) -> (n,), in parallel

A scenario is a built-in name ("paper", "inspection", ...), a path to a TOML file, or a
dict with the keys of such a file. Results are the JSON of the command line's contract
(docs/contract.md); `Plan.to_dict()` gives exactly `agripath plan --format json`.
"""

from __future__ import annotations

import copy
import json
import math
import os
from typing import TYPE_CHECKING, Any, Dict, Iterable, Mapping, Optional, Tuple, Union

from . import _core
from ._core import ScenarioError

__all__ = ["Plan", "Problem", "ScenarioError", "builtin_names", "compare", "plan", "__version__"]
__version__: str = _core.__version__

if TYPE_CHECKING:
    import numpy as np


def _np():
    """NumPy, imported on first use: `import agripath` stays fast (NumPy alone takes
    longer to import than the whole package)."""
    import numpy

    return numpy

Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]

# Planner-table keys that `plan(..., key=value)` may set, as `--set planner.key=value`.
_PLANNER_KEYS = (
    "particles",
    "iterations",
    "control_points",
    "sample_spacing_m",
    "time_limit_s",
)


def builtin_names() -> list:
    """The built-in scenario names."""
    return list(_core.builtin_names())


def _literal(value: Any) -> str:
    """A Python value as the TOML literal `--set` parses."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r} is not a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    raise TypeError(f"cannot set a value of type {type(value).__name__}")


# Most values (numbers, strings, list entries, keys) a dict scenario may hold, counted
# before anything is converted: a scenario file holds at most 16 MB, which is of this order.
MAX_SCENARIO_VALUES = 1_000_000


def _plain(value: Any, key: str, budget: list) -> Any:
    """`value` as plain JSON data (NumPy scalars and arrays become numbers and lists), or an
    error naming the key: NaN and infinities, None, and types TOML has no value for are
    refused, and so is a scenario of more than MAX_SCENARIO_VALUES values."""
    budget[0] -= 1
    if budget[0] < 0:
        raise ValueError(
            f"scenario: more than {MAX_SCENARIO_VALUES} values (at {key or 'the top'}); "
            "a scenario holds at most a few hundred thousand"
        )
    where = key or "scenario"
    if value is None:
        raise ValueError(f"{where}: None has no TOML value; leave the key out")
    # NumPy scalars and arrays, without importing NumPy.
    if hasattr(value, "dtype") and hasattr(value, "tolist"):
        if getattr(value, "ndim", 0) > 0 and getattr(value, "size", 0) > budget[0]:
            raise ValueError(
                f"scenario: more than {MAX_SCENARIO_VALUES} values (at {where}); "
                "a scenario holds at most a few hundred thousand"
            )
        value = value.tolist()
    if isinstance(value, bool) or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: must be a finite number, got {value!r}")
        return value
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"{where}: keys are strings, got {k!r}")
            out[k] = _plain(v, f"{key}.{k}" if key else k, budget)
        return out
    if isinstance(value, (list, tuple)):
        if len(value) > budget[0]:
            raise ValueError(
                f"scenario: more than {MAX_SCENARIO_VALUES} values (at {where}, a list of "
                f"{len(value)}); a scenario holds at most a few hundred thousand"
            )
        return [_plain(v, f"{where}[{i}]", budget) for i, v in enumerate(value)]
    raise TypeError(f"{where}: a value of type {type(value).__name__} has no TOML form")


def _whole(name: str, value: Optional[int], lo: int, hi: int) -> Optional[int]:
    """`value` (None allowed) as a whole number in [lo, hi], or a ValueError naming it."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        if hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0:
            value = value.item()
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"{name}: must be a whole number, got {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{name}: must be between {lo} and {hi}, got {value}")
    return value


def _source(scenario: Scenario) -> Tuple[str, str, Optional[str]]:
    if isinstance(scenario, Mapping):
        plain = _plain(scenario, "", [MAX_SCENARIO_VALUES])
        return json.dumps(plain, allow_nan=False), "json", os.getcwd()
    return os.fspath(scenario), "ref", None


def _overrides(settings: Mapping[str, Any], set: Optional[Mapping[str, Any]]) -> list:
    """`--set` lines: `set`'s first, then the planner settings in the command line's order,
    so that a plan records the same overrides as the same command."""
    out = [f"{key}={_literal(value)}" for key, value in (set or {}).items()]
    for key in settings:
        if key not in _PLANNER_KEYS:
            raise TypeError(
                f"unknown setting {key!r} (planner settings: {', '.join(_PLANNER_KEYS)}; "
                "any other scenario key goes in set={...})"
            )
    for key in _PLANNER_KEYS:
        if key in settings:
            out.append(f"planner.{key}={_literal(settings[key])}")
    return out


class Plan:
    """A plan: the keys of `agripath plan --format json` as attributes.

    `path` and `control_points` are NumPy arrays of shape (n, 3), `history` a 1-D array;
    `cost` and `cost_terms` are dicts. `to_dict()` returns the JSON object itself.
    """

    def __init__(self, data: Dict[str, Any]):
        self._data = data
        np = _np()
        for key, value in data.items():
            if key in ("path", "control_points"):
                value = np.asarray(value, dtype=np.float64).reshape(-1, 3)
            elif key == "history":
                value = np.asarray(value, dtype=np.float64)
            setattr(self, key, value)

    def to_dict(self) -> Dict[str, Any]:
        """The plan as the JSON object of `agripath plan --format json`."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        d = self._data
        return (
            f"Plan(algorithm={d.get('algorithm')!r}, feasible={d.get('feasible')}, "
            f"cost={d.get('cost', {}).get('total')}, length_m={d.get('length_m')})"
        )


def plan(
    scenario: Scenario = "paper",
    algo: Optional[str] = None,
    seed: Optional[int] = None,
    *,
    set: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    **settings: Any,
) -> Plan:
    """Plans `scenario` (a mission too, for a scenario with inspection points).

    `algo` and `seed` override the scenario's; `settings` are planner keys
    (`particles=50`, `iterations=200`, ...); `set={"uav.min_agl_m": 60}` changes any key,
    checked like `--set`. Raises `ScenarioError` for a bad scenario, `KeyboardInterrupt` on
    Ctrl-C (checked between iterations).
    """
    seed = _whole("seed", seed, 0, 2**64 - 1)
    threads = _whole("threads", threads, 1, 256)
    source, kind, base = _source(scenario)
    text = _core.plan_json(
        source, kind, base, _overrides(settings, set), algo, seed, threads, progress
    )
    return Plan(json.loads(text))


def compare(
    scenario: Scenario = "paper",
    algos: Iterable[str] = ("pso", "cgpso"),
    runs: int = 30,
    seed: Optional[int] = None,
    *,
    baseline: str = "pso",
    budget: Optional[int] = None,
    reference: bool = True,
    set: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    **settings: Any,
) -> Dict[str, Any]:
    """`agripath compare`: `runs` seeded runs of each algorithm at equal evaluation budgets,
    with statistics and the rank-sum verdict; returns the JSON of `agripath compare
    --format json` as a dict."""
    seed = _whole("seed", seed, 0, 2**64 - 1)
    threads = _whole("threads", threads, 1, 256)
    runs = _whole("runs", runs, 1, 100_000)
    budget = _whole("budget", budget, 1, 1_000_000_000)
    source, kind, base = _source(scenario)
    text = _core.compare_json(
        source,
        kind,
        base,
        _overrides(settings, set),
        list(algos),
        runs,
        baseline,
        seed,
        budget,
        reference,
        threads,
        progress,
    )
    return json.loads(text)


class Problem:
    """A scenario's objective for any optimiser: decision vectors of `dim` numbers (x, y, z
    of each control point), within `bounds`.

    `cost(X)` scores the rows of `X` (shape (n, dim)) in parallel with the GIL released and
    returns shape (n,): exactly `agripath evaluate`'s totals. `gradient(X)` gives the cost's
    gradient at each row, shape (n, dim). `evaluate(x)` gives every cost term, the
    violations and the path of one vector.
    """

    def __init__(self, scenario: Scenario = "paper", *, set: Optional[Mapping[str, Any]] = None, **settings: Any):
        source, kind, base = _source(scenario)
        self._inner = _core.Problem(source, kind, base, _overrides(settings, set))
        self.dim: int = self._inner.dim
        lo, hi = self._inner.bounds
        self.bounds: Tuple[np.ndarray, np.ndarray] = (lo, hi)
        # The start and goal positions, [x, y, z] in local metres: the ends of the path
        # that `evaluate_path` scores.
        self.start: np.ndarray = self._inner.start
        self.goal: np.ndarray = self._inner.goal

    def cost(self, X: Any, threads: Optional[int] = None) -> np.ndarray:
        """Total cost of each row of `X`; a single vector gives an array of one."""
        return self._inner.cost(self._rows(X), _whole("threads", threads, 1, 256))

    def __call__(self, X: Any) -> np.ndarray:
        return self.cost(X)

    def gradient(self, X: Any, threads: Optional[int] = None) -> np.ndarray:
        """The gradient of the total cost (less the fixed cost of an infeasible path, a
        step) at each row of `X`, shape (n, dim); a single vector gives shape (1, dim).
        Analytic, through the spline and its samples (`agripath evaluate --gradient`)."""
        return self._inner.gradient(self._rows(X), _whole("threads", threads, 1, 256))

    def _rows(self, X: Any) -> np.ndarray:
        """`X` as a C-contiguous (n, dim) array of floats; a single vector as one row."""
        np = _np()
        X = np.asarray(X, dtype=np.float64)
        if X.ndim > 2 or X.ndim == 0:
            raise ValueError(
                f"X: needs shape (n, {self.dim}) or ({self.dim},), got shape {X.shape}"
            )
        return np.ascontiguousarray(np.atleast_2d(X))

    def evaluate(self, x: Any) -> Dict[str, Any]:
        """Every cost term, the violations and the path of one decision vector (the shape of
        a plan's measurements: `cost`, `cost_terms`, `feasible`, `violations`, `path`, ...)."""
        np = _np()
        a = np.asarray(x, dtype=np.float64)
        if a.ndim != 1:
            raise ValueError(f"x: needs shape ({self.dim},), got shape {a.shape}")
        out = json.loads(self._inner.evaluate_json([float(v) for v in a]))
        out["path"] = np.asarray(out["path"], dtype=np.float64).reshape(-1, 3)
        out["control_points"] = np.asarray(out["control_points"], dtype=np.float64).reshape(-1, 3)
        return out

    def evaluate_path(self, polyline: Any) -> Dict[str, Any]:
        """Every cost term, the violations and the sampled path of a given 3D polyline (an
        (n, 3) array of points in the scenario's local frame, metres, from the start to the
        goal): another planner's path scored as agripath scores its own
        (`agripath evaluate --path`)."""
        np = _np()
        a = np.asarray(polyline, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 3:
            raise ValueError(f"polyline: needs shape (n, 3), got shape {a.shape}")
        if a.shape[0] > 1_000_000:
            raise ValueError(f"polyline: at most 1000000 points, got {a.shape[0]}")
        pts = [[float(v) for v in row] for row in a]
        out = json.loads(self._inner.evaluate_path_json(pts))
        out["path"] = np.asarray(out["path"], dtype=np.float64).reshape(-1, 3)
        out["control_points"] = np.asarray(out["control_points"], dtype=np.float64).reshape(-1, 3)
        return out
