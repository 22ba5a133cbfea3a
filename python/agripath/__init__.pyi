from os import PathLike
from typing import Any, Dict, Iterable, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Scenario = Union[str, PathLike[str], Mapping[str, Any]]

class ScenarioError(ValueError): ...

def builtin_names() -> list[str]: ...

class Plan:
    algorithm: str
    seed: int
    feasible: bool
    cost: Dict[str, float]
    cost_terms: Dict[str, Any]
    length_m: float
    straight_line_m: float
    min_clearance_m: float
    min_clearance_bound_m: float
    max_agl_m: float
    max_pitch_deg: float
    max_altitude_m: float
    violations: list[Dict[str, Any]]
    path: npt.NDArray[np.float64]
    control_points: npt.NDArray[np.float64]
    history: npt.NDArray[np.float64]
    evaluations: int
    iterations: int
    time_s: float
    termination: str
    converged_iteration: int
    converge_evaluations: int
    converge_time_s: float
    convergence_tol: float
    particles: int
    sample_spacing_m: float
    terrain_error_bound_m: float
    scenario: str
    source: Dict[str, Any]
    def __init__(self, data: Dict[str, Any]) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __getattr__(self, name: str) -> Any: ...

def plan(
    scenario: Scenario = ...,
    algo: Optional[str] = ...,
    seed: Optional[int] = ...,
    *,
    set: Optional[Mapping[str, Any]] = ...,
    threads: Optional[int] = ...,
    progress: bool = ...,
    **settings: Any,
) -> Plan: ...
def compare(
    scenario: Scenario = ...,
    algos: Iterable[str] = ...,
    runs: int = ...,
    seed: Optional[int] = ...,
    *,
    baseline: str = ...,
    budget: Optional[int] = ...,
    reference: bool = ...,
    set: Optional[Mapping[str, Any]] = ...,
    threads: Optional[int] = ...,
    progress: bool = ...,
    **settings: Any,
) -> Dict[str, Any]: ...

class Problem:
    dim: int
    bounds: Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
    start: npt.NDArray[np.float64]
    goal: npt.NDArray[np.float64]
    def __init__(
        self, scenario: Scenario = ..., *, set: Optional[Mapping[str, Any]] = ..., **settings: Any
    ) -> None: ...
    def cost(self, X: npt.ArrayLike, threads: Optional[int] = ...) -> npt.NDArray[np.float64]: ...
    def __call__(self, X: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def gradient(self, X: npt.ArrayLike, threads: Optional[int] = ...) -> npt.NDArray[np.float64]: ...
    def evaluate(self, x: npt.ArrayLike) -> Dict[str, Any]: ...
    def evaluate_path(self, polyline: npt.ArrayLike) -> Dict[str, Any]: ...
