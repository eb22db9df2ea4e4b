"""Designs, sweeps (local threads or a Dask cluster) and the excitation map as pandas DataFrames.

A sweep runs one exact simulation per case of a design (a table of parameter-path values) and reports the
per-case outputs of OUTPUT_COLUMNS. The per-case work is native: clunk._clunk._run_cases runs a block of
cases on C++ threads with the GIL released. Locally that is one call; with Dask the cases are cut into
chunks in case order, each chunk runs as one task (_run_chunk) on a worker, and the chunks are put back in
case order, so both paths give the same DataFrame bit for bit.

Plugging in the C++ sweep (lib/clunk/sweeps/): _run_cases is the only native entry point used here; bind
the C++ sweep's run-a-block-of-cases function under that name (same arguments, same columns) and both paths
use it unchanged.
"""

import itertools
import math
import os
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import _clunk

#: Per-case output columns of a sweep, in order (units in the names; doc/python.md, "Sweeps").
OUTPUT_COLUMNS = (
    "events",
    "Q1",
    "primaries",
    "secondaries",
    "single_sided",
    "t_c_s",
    "t_d_s",
    "Q2_d_J",
    "Q3_d_rad_s2",
    "Q4_d_rad_s",
    "Q5_d_N_m",
    "Q6_d_rad_s2",
    "Q7_d_rad2_s4",
    "Q7star_d_rad_s2",
    "work_in_J",
    "dissipated_J",
    "energy_residual_J",
    "segments",
    "configurations",
    "evaluations",
    "root_iterations",
    "scan_intervals",
    "max_condition",
    "termination",
)


def grid(axes):
    """The full-factorial design of {path: values}: one case per combination, the first path varying slowest
    (row-major, as `clunk map` orders its cases). Returns a DataFrame, one float column per path, index 'case'."""
    if not axes:
        raise _clunk.InputError("sweep: design: a grid needs at least one path")
    paths = list(axes)
    values = [np.asarray(axes[p], dtype=float).ravel() for p in paths]
    for p, v in zip(paths, values):
        if v.size == 0:
            raise _clunk.InputError(f"sweep: design: {p}: needs at least one value")
    rows = list(itertools.product(*values))
    return _design_frame(pd.DataFrame(rows, columns=paths))


def cases(rows):
    """A design from a list of {path: value} dicts (every dict with the same paths)."""
    rows = list(rows)
    if not rows:
        raise _clunk.InputError("sweep: design: needs at least one case")
    paths = list(rows[0])
    for i, r in enumerate(rows):
        if list(r) != paths:
            raise _clunk.InputError(f"sweep: design: case {i}: sets {sorted(r)}, case 0 sets {sorted(paths)}")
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


def _frame(design, columns):
    out = design.copy()
    for name in OUTPUT_COLUMNS:
        col = columns[name]
        out[name] = np.asarray(col, dtype=object) if isinstance(col, list) else np.asarray(col)
    return out


def _run_chunk(scene, paths, values, start):
    """One Dask task: cases start .. start + len(values) on one thread of the worker."""
    return start, _clunk._run_cases(scene, paths, values, 1)


def _concat(parts, n):
    columns = {}
    for name in OUTPUT_COLUMNS:
        pieces = [p[name] for _, p in parts]
        if isinstance(pieces[0], list):
            columns[name] = [x for piece in pieces for x in piece]
        else:
            columns[name] = np.concatenate(pieces) if pieces else np.empty(0)
    assert all(len(columns[c]) == n for c in OUTPUT_COLUMNS)
    return columns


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
        for f in futures:  # chunks in case order: the first failed one holds the lowest failing case
            if f.status == "error":
                raise f.exception()
        parts = sorted(client.gather(futures), key=lambda p: p[0])
        return _concat(parts, n)
    finally:
        if own is not None:
            own[0].close()
            if own[1] is not None:
                own[1].close()


def sweep(design, scene=None, *, threads=None, backend="threads", client=None, chunk_size=None, n_workers=2):
    """Runs every case of a design on a scene and returns a DataFrame: the design's path columns, then
    OUTPUT_COLUMNS, one row per case (index 'case', in design order).

    design: a dict {path: values} (a full grid, see grid()), a list of {path: value} dicts, or a DataFrame
            whose columns are parameter paths.
    scene:  a clunk.Scene (default: the embedded paper scene).
    backend "threads" (default): the cases run on `threads` native threads (default: os.cpu_count()).
    backend "dask", or any client: chunks of `chunk_size` cases run as tasks on a dask.distributed cluster.
            client None or "local" starts a LocalCluster of `n_workers` processes (one thread each) on this
            machine and closes it afterwards; a str is a scheduler address ("tcp://host:8786"); a
            distributed.Client is used as it is.
    The result does not depend on the backend, the thread count or the chunking. A case that fails raises
    its InputError / NumericalError (the lowest failing case, whatever the execution).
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
        columns = _dask_columns(scene, paths, values, client, chunk_size, n_workers)
    else:
        columns = _clunk._run_cases(scene, paths, values, threads or os.cpu_count() or 1)
    return _frame(d, columns)


@dataclass
class MapResult:
    """The excitation map (paper eq 8) as `clunk map --json` has it.

    cases: one row per case (j, k, Tm_N_m, dTm_N_m, Q1, primaries, secondaries, single_sided, events).
    points: one row per labelled impact (j, k, point, t_s, side, kind, depth, Q2 ... Q7star).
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
                "Tm_N_m": c["Tm"],
                "dTm_N_m": c["dTm"],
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
                    {"j": c["j"], "k": c["k"], "point": im["label"], "t_s": im["t"], "side": im["side"],
                     "kind": im["kind"], "depth": im["depth"]}
                    | {q: im[q] for q in ("Q2", "Q3", "Q4", "Q5", "Q6", "Q7", "Q7star")}
                )
    return MapResult(pd.DataFrame(rows), pd.DataFrame(points), raw["deviations"], raw["element"], raw["body"], raw)
