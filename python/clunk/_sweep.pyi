# Stubs of clunk._sweep (designs, sweeps, tables and the excitation map as pandas DataFrames).
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from os import PathLike
from typing import Any, Literal

import numpy.typing as npt
import pandas as pd

from ._clunk import Scene

DTYPES: dict[str, str]
OUTPUT_COLUMNS: tuple[str, ...]

# A design: {path: values} (a full grid), a list of {path: value} dicts, or a DataFrame of parameter paths.
_Design = Mapping[str, npt.ArrayLike | str] | Iterable[Mapping[str, float]] | pd.DataFrame

def grid(axes: Mapping[str, npt.ArrayLike | str]) -> pd.DataFrame: ...
def cases(rows: Iterable[Mapping[str, float]]) -> pd.DataFrame: ...
def sweep(
    design: _Design,
    scene: Scene | None = None,
    *,
    threads: int | None = None,
    backend: Literal["threads", "dask"] = "threads",
    client: Any = None,
    chunk_size: int | None = None,
    n_workers: int = 2,
) -> pd.DataFrame: ...
def read_table(path: str | PathLike[str]) -> pd.DataFrame: ...
@dataclass
class MapResult:
    cases: pd.DataFrame
    points: pd.DataFrame
    deviations: dict[str, dict[str, float | int | None]]
    element: str
    body: str
    raw: dict[str, Any]

def excitation_map(
    scene: Scene | None = None,
    Tm: Sequence[float] | None = None,
    ratios: Sequence[float] | None = None,
    threads: int = 1,
) -> MapResult: ...
