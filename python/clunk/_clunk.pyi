# Stubs of the native module clunk._clunk (python/src/module.cpp), checked by mypy's stubtest against the built
# module (ctest python_stubs; doc/python.md, "Types"). Argument names and defaults are pybind11's: the
# package gives each public function and method the signature of its pybind11 docstring, so stubtest
# compares them too.
from collections.abc import Iterable, Mapping, Sequence
from typing import Callable, NotRequired, TypedDict

import numpy as np
import numpy.typing as npt
import pandas as pd

# One parameter assignment: (path, value); the value is a name (str) for metrics.element / metrics.body.
_Assignment = tuple[str, float | str]

class InputError(ValueError): ...
class NumericalError(RuntimeError): ...

class _Summary(TypedDict):
    solver: str
    termination: str
    segments: int
    events: int
    configurations: int
    cache_hits: int
    cache_evictions: int
    decomposition_bytes: int
    peak_decomposition_bytes: int
    solution_decomposition_bytes: int
    evaluations: int
    root_iterations: int
    scan_intervals: int
    max_condition: float
    wall_time_s: float

class _States(TypedDict):
    t_s: npt.NDArray[np.float64]
    theta_rad: npt.NDArray[np.float64]
    omega_rad_s: npt.NDArray[np.float64]
    alpha_rad_s2: npt.NDArray[np.float64]

class _ElementTorques(TypedDict):
    t_s: npt.NDArray[np.float64]
    torque_N_m: npt.NDArray[np.float64]
    friction_N_m: npt.NDArray[np.float64]
    state: npt.NDArray[np.int8]
    friction_state: npt.NDArray[np.int8]

class _EnergyBalance(TypedDict):
    work_in_J: float
    dissipated_J: float
    friction_J: float
    kinetic_begin_J: float
    kinetic_end_J: float
    potential_begin_J: float
    potential_end_J: float
    residual_J: float

class _Impact(TypedDict):
    t_s: float
    t_entry_s: float
    side: int
    kind: str
    depth_fraction: float
    label: str
    # the metrics, at the labelled impacts only (label not empty)
    Q2_J: NotRequired[float]
    Q3_rad_s2: NotRequired[float]
    Q4_rad_s: NotRequired[float]
    Q5_N_m: NotRequired[float]
    Q6_rad_s2: NotRequired[float]
    Q7_rad2_s4: NotRequired[float]
    Q7star_rad_s2: NotRequired[float]
    t_peak_Q4_s: NotRequired[float]
    t_peak_Q5_s: NotRequired[float]
    interrupted_Q4: NotRequired[bool]
    interrupted_Q5: NotRequired[bool]
    interrupted_Q6: NotRequired[bool]

class _Impacts(TypedDict):
    Q1: str
    primaries: int
    secondaries: int
    single_sided: int
    t_c_s: float | None
    t_f_s: float | None
    impacts: list[_Impact]

_DampedMode = TypedDict(
    "_DampedMode",
    {"f_n_Hz": float, "f_d_Hz": float, "zeta": float, "oscillatory": bool, "lambda": complex,
     "shape": npt.NDArray[np.complex128]},
)

class _Modes(TypedDict):
    configuration: str
    inertias: list[str]
    undamped_f_Hz: npt.NDArray[np.float64]
    undamped_shapes: npt.NDArray[np.float64]
    damped: list[_DampedMode]

class Scene:
    @property
    def source(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def reference(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def assignments(self) -> list[list[_Assignment]]: ...
    @property
    def t_begin(self) -> float: ...
    @property
    def t_end(self) -> float: ...
    @property
    def inertias(self) -> list[str]: ...
    @property
    def elements(self) -> list[str]: ...
    def parameter_paths(self) -> list[str]: ...
    def get(self, path: str) -> float: ...
    def with_parameters(self, values: Mapping[str, float | str] | Iterable[tuple[str, float | str]]) -> Scene: ...
    def __reduce__(self) -> tuple[Callable[[str, str, list[list[_Assignment]]], Scene], tuple[str, str, list[list[_Assignment]]]]: ...

class Solution:
    @property
    def events(self) -> npt.NDArray[np.void]: ...
    @property
    def elements(self) -> list[str]: ...
    @property
    def inertias(self) -> list[str]: ...
    @property
    def t_begin(self) -> float: ...
    @property
    def t_end(self) -> float: ...
    @property
    def summary(self) -> _Summary: ...
    def states(self, times: npt.ArrayLike) -> _States: ...
    def element_torques(self, times: npt.ArrayLike) -> _ElementTorques: ...
    def energy_balance(self) -> _EnergyBalance: ...
    def impacts(self, element: str = "", body: str = "") -> _Impacts: ...
    def events_frame(self) -> pd.DataFrame: ...  # added by the package (clunk/__init__.py)

def paper_scene() -> Scene: ...
def parse_scene(text: str, source: str = "<string>") -> Scene: ...
def load_scene(path: str) -> Scene: ...
def parse_assignment(text: str, source: str = "--set") -> _Assignment: ...
def simulate(
    scene: Scene, *, t_end: float | None = None, max_scan_intervals: int | None = None,
    max_decomposition_bytes: int | None = None
) -> Solution: ...
def modes(scene: Scene, open: Sequence[str] = []) -> _Modes: ...
