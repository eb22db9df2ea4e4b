import threading
import time

import numpy as np
import pandas as pd
import pytest

import clunk

GRID = {"excitation.0.Tm": [40.0, 80.0, 120.0], "excitation.0.dTm": [-40.0, -112.0]}


def test_grid_order_and_columns():
    d = clunk.grid(GRID)
    assert d.index.name == "case" and list(d.columns) == list(GRID)
    assert d.to_numpy().tolist() == [[40, -40], [40, -112], [80, -40], [80, -112], [120, -40], [120, -112]]
    df = clunk.sweep(d, threads=2)
    assert list(df.columns) == list(GRID) + list(clunk.OUTPUT_COLUMNS)
    assert df.index.name == "case" and len(df) == 6


def test_sweep_case_equals_single_simulation():
    df = clunk.sweep(GRID, threads=2)
    for row in df.itertuples():
        sc = clunk.paper_scene().with_parameters({"excitation.0.Tm": row[1], "excitation.0.dTm": row[2]})
        sol = clunk.simulate(sc)
        im = sol.impacts()
        assert row.events == len(sol.events) == sol.summary["events"]
        assert row.Q1 == im["Q1"] and row.primaries == im["primaries"]
        d = [i for i in im["impacts"] if i["label"] == "d"]
        if d:
            assert row.t_d_s == d[0]["t"]
            assert (row.Q2_d_J, row.Q3_d_rad_s2, row.Q4_d_rad_s, row.Q5_d_N_m, row.Q6_d_rad_s2, row.Q7_d_rad2_s4,
                    row.Q7star_d_rad_s2) == tuple(d[0][q] for q in ("Q2", "Q3", "Q4", "Q5", "Q6", "Q7", "Q7star"))
        else:
            assert np.isnan(row.t_d_s) and np.isnan(row.Q7star_d_rad_s2)
        assert row.dissipated_J == sol.energy_balance()["dissipated_J"]
        for k in ("segments", "configurations", "evaluations", "root_iterations", "scan_intervals", "max_condition",
                  "termination"):
            assert getattr(row, k) == sol.summary[k], k


def test_sweep_matches_the_map():
    m = clunk.excitation_map(Tm=[80.0, 120.0], ratios=[1.0, 1.4])
    design = clunk.cases([{"excitation.0.Tm": c.Tm_N_m, "excitation.0.dTm": c.dTm_N_m} for c in m.cases.itertuples()])
    df = clunk.sweep(design)
    assert df["Q1"].tolist() == m.cases["Q1"].tolist()
    assert df["events"].tolist() == m.cases["events"].tolist()
    d = m.points[m.points.point == "d"]
    assert df["t_d_s"].tolist() == d["t_s"].tolist()
    assert df["Q7star_d_rad_s2"].tolist() == d["Q7star"].tolist()


def test_thread_count_does_not_change_the_result():
    d = clunk.grid({"excitation.0.Tm": [60.0, 100.0], "element.k23.clearance": [0.0005, 0.001, 0.002]})
    pd.testing.assert_frame_equal(clunk.sweep(d, threads=1), clunk.sweep(d, threads=3), check_exact=True)


def test_failing_case_raises_the_lowest_one():
    d = clunk.cases([{"element.k23.clearance": v} for v in (0.001, -1.0, 0.002, -2.0)])
    for threads in (1, 4):
        with pytest.raises(clunk.InputError) as e:
            clunk.sweep(d, threads=threads)
        assert str(e.value).startswith("<paper scene> (--set): element.k23.clearance: ")
        assert "-1" in str(e.value) and "-2" not in str(e.value)
    with pytest.raises(clunk.InputError):
        clunk.sweep({"no.such.path": [1.0]})


def test_gil_is_released_during_native_work():
    d = clunk.grid({"excitation.0.Tm": np.linspace(40.0, 120.0, 60)})
    done = threading.Event()
    ticks = []

    def run():
        clunk.sweep(d, threads=1)
        done.set()

    t = threading.Thread(target=run)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    # 60 cases of 1-3 ms on one native thread: the main thread kept running Python code meanwhile (holding
    # the GIL, the sweep would let it tick once or twice)
    assert time.perf_counter() - start > 0.05
    assert len(ticks) >= 20
