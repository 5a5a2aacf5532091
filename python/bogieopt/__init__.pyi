# Type stubs of the bogieopt package (issue 20): what editors complete. SI units: dampers
# N s/m, speeds m/s, lengths m, Γw N, Γc m/s², Γs N. The docstrings are in __init__.py.
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
BATCH_OUTPUTS: tuple
BOGIE_OUTPUTS: tuple

Config = Union[None, str, os.PathLike, Mapping[str, Any]]
Progress = Union[bool, Callable[[int, int], Any]]

def evaluate(
    candidates: Any,
    *,
    length: Optional[float] = ...,
    backend: str = ...,
    threads: Optional[int] = ...,
    config: Config = ...,
    progress: Progress = ...,
    block: Optional[int] = ...,
    irregularity: Optional[str] = ...,
    lateral_amplitude: Optional[float] = ...,
    rails: Optional[str] = ...,
    geometry: Optional[str] = ...,
    dt: Optional[float] = ...,
    grid: Optional[str] = ...,
    bound: Optional[str] = ...,
    run_in: Optional[float] = ...,
    precision: Optional[str] = ...,
    adapter: Optional[str] = ...,
) -> Any: ...
def simulate(
    scenario: str = ...,
    damping: Optional[Sequence[float]] = ...,
    speed: Optional[float] = ...,
    seed: Optional[int] = ...,
    *,
    trace: bool = ...,
    config: Config = ...,
    **options: Any,
) -> Dict[str, Any]: ...
def map(*, config: Config = ..., **options: Any) -> Dict[str, Any]: ...
def montecarlo(*, config: Config = ..., **options: Any) -> Dict[str, Any]: ...
def critical_speed(*, config: Config = ..., **options: Any) -> Dict[str, Any]: ...
def stability(
    scenario: str = ...,
    *,
    model: str = ...,
    geometry: str = ...,
    speeds: Union[str, Sequence[float]] = ...,
    damping: Optional[Sequence[float]] = ...,
    creep: str = ...,
    config: Config = ...,
) -> Dict[str, Any]: ...
def geometry(
    shift: float = ...,
    *,
    conicity: bool = ...,
    amplitudes: Optional[Sequence[float]] = ...,
    **options: Any,
) -> Dict[str, Any]: ...

class Population:
    X: npt.NDArray[np.float64]
    F: npt.NDArray[np.float64]
    G: npt.NDArray[np.float64]
    F_names: List[str]
    G_names: List[str]
    rank: npt.NDArray[np.int64]
    failed: List[str]
    def __len__(self) -> int: ...

class OptimizeResult:
    scenario: str
    X: npt.NDArray[np.float64]
    F: npt.NDArray[np.float64]
    G: Optional[npt.NDArray[np.float64]]
    pop: Population
    feasible: npt.NDArray[np.bool_]
    d_star: Optional[npt.NDArray[np.float64]]
    v_star: Optional[float]
    table4: Dict[str, Any]
    table4_markdown: str
    summary: Dict[str, Any]
    history: Dict[str, npt.NDArray[Any]]

def optimize(
    scenario: str = ...,
    pop: int = ...,
    generations: int = ...,
    *,
    config: Config = ...,
    out: Optional[str] = ...,
    **options: Any,
) -> OptimizeResult: ...
def defaults() -> Dict[str, Any]: ...
