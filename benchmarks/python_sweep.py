#!/usr/bin/env python3
"""Overhead of a Dask LocalCluster sweep against the native threaded sweep, per case.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_sweep.py [CASES] [REPEATS]

Times the same paper-scene design (Tm x dTm grid) with clunk.sweep on native threads (1 and 2) and on a
LocalCluster of 2 worker processes with 1 thread each (start-up timed apart; chunk sizes 1, 10 and the
default), checks that every result equals the threaded one bit for bit, and prints a Markdown table. A
second design of near-empty cases (time.t_end = 0.001 s: no impact, a few microseconds of native work)
isolates the cost that Dask adds per case and per task from the cost of the cases themselves.
Not a unit test: timings on a shared 2-core machine vary by tens of percent."""

import math
import sys
import time

import numpy as np
import pandas as pd

import clunk


def best(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 400
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    side = math.isqrt(n)
    design = clunk.grid({"excitation.0.Tm": np.linspace(40.0, 120.0, side),
                         "excitation.0.dTm": -np.linspace(30.0, 170.0, n // side)})
    n = len(design)
    print(f"{n} cases, best of {repeats}\n")
    print("| design | execution | wall (s) | per case (ms) | vs native 2 threads, per case (ms) |")
    print("|---|---|---|---|---|")
    for label, scene in (("paper scene, 0.5 s", clunk.paper_scene()),
                         ("near-empty, 0.001 s", clunk.paper_scene().with_parameters({"time.t_end": 0.001}))):
        run(label, design, scene, repeats)


def run(label, design, scene, repeats):
    n = len(design)
    rows = []
    t1, ref = best(lambda: clunk.sweep(design, scene, threads=1), repeats)
    rows.append(("native, 1 thread", t1))
    t2, out = best(lambda: clunk.sweep(design, scene, threads=2), repeats)
    pd.testing.assert_frame_equal(out, ref, check_exact=True)
    rows.append(("native, 2 threads", t2))

    import distributed

    t0 = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=":0")
    client = distributed.Client(cluster)
    client.wait_for_workers(2)
    startup = time.perf_counter() - t0
    for chunk in (1, 10, None):
        td, out = best(lambda: clunk.sweep(design, scene, client=client, chunk_size=chunk), repeats)
        pd.testing.assert_frame_equal(out, ref, check_exact=True)
        rows.append((f"LocalCluster 2 x 1, chunk {chunk or 'default (' + str(math.ceil(n / 8)) + ')'}", td))
    client.close()
    cluster.close()

    for name, t in rows:
        print(f"| {label} | {name} | {t:.3f} | {1e3 * t / n:.3f} | {1e3 * (t - t2) / n:+.3f} |")
    print(f"| {label} | LocalCluster start-up (2 workers), once | {startup:.2f} | | |")


if __name__ == "__main__":
    main()
