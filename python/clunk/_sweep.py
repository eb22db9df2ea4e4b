"""Designs, sweeps (local threads or a Dask cluster) and the excitation map as pandas DataFrames.

A sweep is the C++ sweep of `clunk sweep` (lib/clunk/sweeps/sweep.hpp, doc/sweeps.md): one exact
simulation per case of a design, reduced to one row of its table. The per-case work is native:
clunk._clunk._run_sweep runs a block of cases with run_sweep (run_sweep_case per case) on C++ threads with
the GIL released and returns the table's columns with their types. Locally that is one call over all the
cases; with Dask the cases are cut into chunks in case order, each chunk runs as one task (_run_chunk) on a
worker, and the chunks are put back in case order. Both give the DataFrame that reading the CLI's table
gives (read_table), bit for bit.
"""

import json
import math
import os
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import _clunk

#: pandas dtypes of the table's column types: missing cells are NaN (real) and pandas NA (integer, text).
DTYPES = {"integer": "Int64", "real": "float64", "text": "string"}

#: The output columns of a sweep's table, in order, after `case`, the parameter paths and `error`
#: (the C++ sweep_columns; doc/sweeps.md, "The table").
OUTPUT_COLUMNS = tuple(name for name, _ in _clunk._sweep_columns([]) if name not in ("case", "error"))


def grid(axes):
    """The full-factorial design of {path: values} (the C++ grid_design of `clunk sweep --grid`): one case
    per combination, the first path varying slowest. A value may be a list of numbers or a --grid spec
    string, 'a:b:n' (n values from a to b) or 'v1,v2,...'. Returns a DataFrame, one float column per path,
    index 'case'."""
    pairs = []
    for path, v in dict(axes).items():
        pairs.append((path, v if isinstance(v, str) else [float(x) for x in np.asarray(v, dtype=float).ravel()]))
    paths, rows = _clunk._grid_design(pairs)
    return _design_frame(pd.DataFrame(np.asarray(rows, dtype=float).reshape(len(rows), len(paths)), columns=paths))


def cases(rows):
    """A design from a list of {path: value} dicts (every dict with the same paths)."""
    rows = list(rows)
    if not rows:
        raise _clunk.InputError("design: cases: needs at least one case")
    paths = list(rows[0])
    for i, r in enumerate(rows):
        if list(r) != paths:
            raise _clunk.InputError(f"design: case {i}: sets {sorted(r)}, case 0 sets {sorted(paths)}")
    return _design_frame(pd.DataFrame(rows, columns=paths))


def _design_frame(df):
    df = df.astype(float).reset_index(drop=True)
    df.index.name = "case"
    return df


def _as_design(design):
    if isinstance(design, pd.DataFrame):
        return _design_frame(design.copy())
    if isinstance(design, dict):
        return grid(design)
    return cases(design)


def _series(kind, values, missing):
    if kind == "integer":
        return pd.arrays.IntegerArray(np.asarray(values, dtype=np.int64), np.asarray(missing, dtype=bool))
    if kind == "text":
        return pd.array(values, dtype=DTYPES["text"])
    return np.asarray(values, dtype=np.float64)


def _frame(columns):
    """The DataFrame of the native table's columns: index 'case', then the columns in table order."""
    (name, _, case, _), rest = columns[0], columns[1:]
    assert name == "case"
    data = {n: _series(kind, v, m) for n, kind, v, m in rest}
    return pd.DataFrame(data, index=pd.Index(np.asarray(case, dtype=np.int64), name="case"), columns=[c[0] for c in rest])


def _run_chunk(scene, paths, values, start):
    """One Dask task: cases start .. start + len(values) on one thread of the worker."""
    return start, _clunk._run_sweep(scene, paths, values, start, 1)


def _concat(parts):
    """Chunks' columns (in case order) joined column by column."""
    out = []
    for c, (name, kind, _, _) in enumerate(parts[0]):
        values = [p[c][2] for p in parts]
        missing = np.concatenate([np.asarray(p[c][3], dtype=bool) for p in parts])
        joined = [x for v in values for x in v] if kind == "text" else np.concatenate(values)
        out.append((name, kind, joined, missing))
    return out


def _dask_columns(scene, paths, values, client, chunk_size, n_workers):
    import distributed

    own = None
    if client is None or client == "local":
        cluster = distributed.LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=":0"
        )
        own = (distributed.Client(cluster), cluster)
        client = own[0]
    elif isinstance(client, str):
        own = (distributed.Client(client), None)
        client = own[0]
    try:
        n = len(values)
        if chunk_size is None:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            chunk_size = max(1, math.ceil(n / (4 * workers)))
        if chunk_size < 1:
            raise _clunk.InputError(f"sweep: chunk_size: must be >= 1, got {chunk_size}")
        scene_future = client.scatter(scene, broadcast=True)
        futures = [
            client.submit(_run_chunk, scene_future, paths, values[s : s + chunk_size], s, pure=False)
            for s in range(0, n, chunk_size)
        ]
        distributed.wait(futures)
        for f in futures:
            if f.status == "error":
                raise f.exception()
        parts = sorted(client.gather(futures), key=lambda p: p[0])
        return _concat([p[1] for p in parts])
    finally:
        if own is not None:
            own[0].close()
            if own[1] is not None:
                own[1].close()


def sweep(design, scene=None, *, threads=None, backend="threads", client=None, chunk_size=None, n_workers=2):
    """Runs every case of a design on a scene with the C++ sweep and returns its table as a DataFrame: the
    columns of `clunk sweep`'s table (doc/sweeps.md) but `case`, which is the index, in design order.

    design: a dict {path: values} (a full grid, see grid()), a list of {path: value} dicts, or a DataFrame
            whose columns are parameter paths.
    scene:  a clunk.Scene (default: the embedded paper scene).
    backend "threads" (default): the cases run on `threads` native threads (default: os.cpu_count()).
    backend "dask", or any client: chunks of `chunk_size` cases run as tasks on a dask.distributed cluster.
            client None or "local" starts a LocalCluster of `n_workers` processes (one thread each) on this
            machine and closes it afterwards; a str is a scheduler address ("tcp://host:8786"); a
            distributed.Client is used as it is.
    dtypes: integer columns Int64, real float64, text string; missing cells NaN / pandas NA, as read_table
    reads the CLI's table. The result does not depend on the backend, the thread count or the chunking. A
    design the scene refuses (an unknown path, a value refused alone) raises InputError before anything
    runs; a case that fails otherwise has its message in the `error` column and its outputs missing.
    """
    if scene is None:
        scene = _clunk.paper_scene()
    d = _as_design(design)
    paths = list(d.columns)
    values = np.ascontiguousarray(d.to_numpy(dtype=float))
    if values.ndim != 2 or values.shape[0] == 0:
        raise _clunk.InputError("sweep: design: needs at least one case")
    if backend not in ("threads", "dask"):
        raise _clunk.InputError(f"sweep: backend: must be 'threads' or 'dask', got {backend!r}")
    if client is not None or backend == "dask":
        _clunk._validate_design(scene, paths, values)
        columns = _dask_columns(scene, paths, values, client, chunk_size, n_workers)
    else:
        columns = _clunk._run_sweep(scene, paths, values, 0, threads or os.cpu_count() or 1)
    return _frame(columns)


def read_table(path):
    """Reads a table written by `clunk sweep --out` (.csv, .jsonl or .h5) into the DataFrame clunk.sweep gives
    for the same design and scene, bit for bit: index 'case', dtypes by column (integer Int64, real float64,
    text string; an empty CSV cell or a JSON null is missing). The reader is the one of `clunk sweep merge`
    (reals read back exactly; the table's identity checked, so an edited row is refused with InputError).
    The provenance (doc/outputs.md) is in df.attrs["provenance"] as a dict, empty when the table has none."""
    columns, provenance = _clunk._read_table(os.fspath(path))
    df = _frame(columns)
    df.attrs["provenance"] = json.loads(provenance) if provenance else {}
    return df


# Q2-Q7 and Q7* with their units in the names (doc/outputs.md, "Names"): the JSON keys, metrics.csv, the sweep.
_METRIC_COLUMNS = ("Q2_J", "Q3_rad_s2", "Q4_rad_s", "Q5_N_m", "Q6_rad_s2", "Q7_rad2_s4", "Q7star_rad_s2")


@dataclass
class MapResult:
    """The excitation map (paper eq 8) as `clunk map --json` has it.

    cases: one row per case (j, k, Tm_N_m, dTm_N_m, Q1, primaries, secondaries, single_sided, events).
    points: one row per labelled impact (j, k, point, t_s, side, kind, depth_fraction, Q2_J, Q3_rad_s2,
    Q4_rad_s, Q5_N_m, Q6_rad_s2, Q7_rad2_s4, Q7star_rad_s2: the names of `clunk map`'s metrics.csv).
    deviations: Table 4, {point: {"cases": n, "Q5/Q4": value, ...}} (None where undefined).
    raw: the native result (cases with every impact)."""

    cases: pd.DataFrame
    points: pd.DataFrame
    deviations: dict
    element: str
    body: str
    raw: dict = field(repr=False)


def excitation_map(scene=None, Tm=None, ratios=None, threads=1):
    """The excitation map M of eq 8 on a ramp scene: the scene's [map] grid (else the paper's), or the given
    Tm (N m) and ratios (dTm = -ratio Tm). Same cases, order and values as `clunk map --json`."""
    if scene is None:
        scene = _clunk.paper_scene()
    raw = _clunk._run_map(scene, Tm, ratios, threads)
    rows, points = [], []
    for c in raw["cases"]:
        rows.append(
            {
                "j": c["j"],
                "k": c["k"],
                "Tm_N_m": c["Tm_N_m"],
                "dTm_N_m": c["dTm_N_m"],
                "Q1": c["Q1"],
                "primaries": c["primaries"],
                "secondaries": c["secondaries"],
                "single_sided": c["single_sided"],
                "events": c["events"],
            }
        )
        for im in c["impacts"]:
            if im["label"]:
                points.append(
                    {"j": c["j"], "k": c["k"], "point": im["label"], "t_s": im["t_s"], "side": im["side"],
                     "kind": im["kind"], "depth_fraction": im["depth_fraction"]}
                    | {col: im[col] for col in _METRIC_COLUMNS}
                )
    return MapResult(pd.DataFrame(rows), pd.DataFrame(points), raw["deviations"], raw["element"], raw["body"], raw)
